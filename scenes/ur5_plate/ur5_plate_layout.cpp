/// \file
/// Desired motion and arm placement of the ur5_plate scene (see ur5_plate_layout.hpp).

#include "scenes/ur5_plate/ur5_plate_layout.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace wb::ur5plate {
namespace {

Matrix3d DesiredRotation(double t) {
  const double phi = 0.1 * std::sin(t), theta = 0.1 * std::sin(0.5 * t), psi = 0.1 * std::sin(t);
  return (Eigen::AngleAxisd(psi, Vector3d::UnitZ()) * Eigen::AngleAxisd(theta, Vector3d::UnitY()) *
          Eigen::AngleAxisd(phi, Vector3d::UnitX()))
      .toRotationMatrix();
}

Vector3d DesiredOmega(double t) {
  const double h = 1e-5;
  const Matrix3d dR = (DesiredRotation(t + h) - DesiredRotation(t - h)) / (2 * h);
  const Matrix3d S = dR * DesiredRotation(t).transpose();
  return {S(2, 1), S(0, 2), S(1, 0)};
}

const Vector3d kCentre(-0.225, -0.712, 0.16);

}  // namespace

Desired DesiredMotion(double t) {
  Desired d;
  d.p = Vector3d(-0.225 + 0.1 * std::sin(t), -0.712 + 0.1 * std::cos(t), 0.16 + 0.1 * std::sin(t));
  d.v = Vector3d(0.1 * std::cos(t), -0.1 * std::sin(t), 0.1 * std::cos(t));
  d.a = Vector3d(-0.1 * std::sin(t), -0.1 * std::cos(t), -0.1 * std::sin(t));
  d.R = DesiredRotation(t);
  d.w = DesiredOmega(t);
  d.w_dot = (DesiredOmega(t + 1e-4) - DesiredOmega(t - 1e-4)) / 2e-4;
  return d;
}

Vector3d InitialPosition() { return {-0.225, -0.612, 0.161}; }

bool PlateIk(const ur5::Model& model, const Layout& layout, int i, const Matrix3d& R,
             const Vector3d& p, const ur5::JointVector& seed, ur5::JointVector* q) {
  const auto ui = static_cast<std::size_t>(i);
  const Matrix3d& Rb = layout.R_base[ui];
  const Vector3d flange = p + R * layout.r_o.col(i);
  return model.InverseKinematics(seed, Rb.transpose() * R * layout.R_flange_o[ui],
                                 Rb.transpose() * (flange - layout.p_base[ui]), q);
}

Layout MakeLayout(const ur5::Model& model, double distance, double height) {
  Layout l;
  l.r_o.resize(3, 4);
  l.r_o << 0.15, -0.15, 0, 0, 0, 0, 0.15, -0.15, 0, 0, 0, 0;
  ur5::JointVector seed;
  seed << 0, -1.2, 1.5, -0.3, std::numbers::pi / 2, 0;
  for (int i = 0; i < 4; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const Vector3d d = l.r_o.col(i).normalized();
    l.R_base[ui] =
        Eigen::AngleAxisd(std::atan2(d.y(), d.x()), Vector3d::UnitZ()).toRotationMatrix();
    l.p_base[ui] = kCentre + l.r_o.col(i) + distance * d + Vector3d(0, 0, height);
    Matrix3d Rf;
    Rf.col(0) = Vector3d::UnitZ();
    Rf.col(2) = -d;
    Rf.col(1) = Rf.col(2).cross(Rf.col(0));
    l.R_flange_o[ui] = Rf;
    if (!PlateIk(model, l, i, Matrix3d::Identity(), InitialPosition(), seed, &l.q0[ui])) {
      throw std::runtime_error("ur5_plate: the plate's start pose is out of reach of arm " +
                               std::to_string(i + 1) + " (base_distance_m, base_height_m)");
    }
  }
  return l;
}

}  // namespace wb::ur5plate
