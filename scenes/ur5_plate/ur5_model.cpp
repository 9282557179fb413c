/// \file
/// The UR5 parameters and KDL model (see ur5_model.hpp).

#include "scenes/ur5_plate/ur5_model.hpp"

#include <cmath>
#include <numbers>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Woverloaded-virtual"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wdeprecated-copy"
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#pragma GCC diagnostic pop

namespace wb::ur5 {

Vector3d LinkParams::PrincipalInertia() const {
  const double axial = mass_kg * radius_m * radius_m / 2;
  const double transverse = mass_kg * (3 * radius_m * radius_m + length_m * length_m) / 12;
  Vector3d out = Vector3d::Constant(transverse);
  out(cylinder_axis) = axial;
  return out;
}

const std::array<LinkParams, kJoints>& Links() {
  constexpr double kHalfPi = std::numbers::pi / 2;
  static const std::array<LinkParams, kJoints> links = {{
      {0.0, 0.089159, kHalfPi, 3.7, Vector3d(0, -0.02561, 0.00193), 1, 0.06, 0.15},
      {-0.425, 0.0, 0.0, 8.393, Vector3d(0.2125, 0, 0.111649), 0, 0.06, 0.56},
      {-0.39225, 0.0, 0.0, 2.275, Vector3d(0.27232, 0, 0.04265), 0, 0.06, 0.39225},
      {0.0, 0.10915, kHalfPi, 1.219, Vector3d(0, 0.017949, 0.01634), 2, 0.06, 0.12},
      {0.0, 0.09465, -kHalfPi, 1.219, Vector3d(0, -0.01634, 0.0018), 1, 0.06, 0.12},
      {0.0, 0.0823, 0.0, 0.1879, Vector3d(0, 0, -0.081141), 1, 0.0375, 0.0345},
  }};
  return links;
}

const JointVector& TorqueLimits() {
  static const JointVector limits = (JointVector() << 150, 150, 150, 28, 28, 28).finished();
  return limits;
}

namespace {

KDL::Chain BuildChain() {
  KDL::Chain chain;
  for (const LinkParams& l : Links()) {
    const Vector3d I = l.PrincipalInertia();
    // KDL's segment inertia is expressed in the segment's tip frame (DH frame i) with the
    // rotational part about the CoM.
    const KDL::RigidBodyInertia inertia(l.mass_kg,
                                        KDL::Vector(l.com_m.x(), l.com_m.y(), l.com_m.z()),
                                        KDL::RotationalInertia(I.x(), I.y(), I.z(), 0, 0, 0));
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ),
                                  KDL::Frame::DH(l.a_m, l.alpha_rad, l.d_m, 0.0), inertia));
  }
  return chain;
}

KDL::JntArray ToKdl(const JointVector& q) {
  KDL::JntArray out(kJoints);
  out.data = q;
  return out;
}

void FromKdl(const KDL::Frame& f, Matrix3d* R, Vector3d* p) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) (*R)(r, c) = f.M(r, c);
    (*p)(r) = f.p(r);
  }
}

}  // namespace

struct Model::Impl {
  explicit Impl(const Vector3d& g)
      : chain(BuildChain()),
        fk(chain),
        jac(chain),
        jac_dot(chain),
        dyn(chain, KDL::Vector(g.x(), g.y(), g.z())),
        ik(chain, (Eigen::Matrix<double, 6, 1>() << 1, 1, 1, 1, 1, 1).finished(), 1e-12, 1000) {}
  KDL::Chain chain;
  mutable KDL::ChainFkSolverPos_recursive fk;
  mutable KDL::ChainJntToJacSolver jac;
  mutable KDL::ChainJntToJacDotSolver jac_dot;
  mutable KDL::ChainDynParam dyn;
  mutable KDL::ChainIkSolverPos_LMA ik;
};

Model::Model(const Vector3d& gravity_base) : impl_(std::make_unique<Impl>(gravity_base)) {}
Model::~Model() = default;

void Model::Compute(const JointVector& q, const JointVector& qd, Kinematics* out) const {
  const KDL::JntArray kq = ToKdl(q);
  KDL::Frame f;
  impl_->fk.JntToCart(kq, f);
  FromKdl(f, &out->R, &out->p);
  KDL::Jacobian J(kJoints);
  impl_->jac.JntToJac(kq, J);
  out->J = J.data;
  KDL::JntArrayVel qv(kq, ToKdl(qd));
  KDL::Twist jdqd;
  impl_->jac_dot.JntToJacDot(qv, jdqd);
  for (int i = 0; i < 3; ++i) {
    out->jdot_qdot(i) = jdqd.vel(i);
    out->jdot_qdot(3 + i) = jdqd.rot(i);
  }
  KDL::JntSpaceInertiaMatrix M(kJoints);
  impl_->dyn.JntToMass(kq, M);
  out->M_q = M.data;
  KDL::JntArray c(kJoints), g(kJoints);
  impl_->dyn.JntToCoriolis(kq, ToKdl(qd), c);
  impl_->dyn.JntToGravity(kq, g);
  out->coriolis = c.data;
  out->gravity = g.data;
}

void Model::Flange(const JointVector& q, Matrix3d* R, Vector3d* p) const {
  Frame(q, kJoints, R, p);
}

void Model::Frame(const JointVector& q, int i, Matrix3d* R, Vector3d* p) const {
  KDL::Frame f;
  impl_->fk.JntToCart(ToKdl(q), f, i);
  FromKdl(f, R, p);
}

bool Model::InverseKinematics(const JointVector& seed, const Matrix3d& R, const Vector3d& p,
                              JointVector* q) const {
  KDL::Frame goal;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) goal.M(r, c) = R(r, c);
    goal.p(r) = p(r);
  }
  KDL::JntArray out(kJoints);
  impl_->ik.CartToJnt(ToKdl(seed), goal, out);
  *q = out.data;
  // Newton polish with the geometric Jacobian: the LMA stops at ~1e-8 rad.
  Kinematics k;
  double p_err = 0.0, R_err = 0.0;
  for (int it = 0; it < 8; ++it) {
    Compute(*q, JointVector::Zero(), &k);
    const Eigen::AngleAxisd err(R * k.R.transpose());
    Vector6d e;
    e << p - k.p, err.angle() * err.axis();
    p_err = e.head<3>().norm();
    R_err = e.tail<3>().norm();
    if (p_err < 1e-13 && R_err < 1e-13) break;
    *q += k.J.fullPivLu().solve(e);
  }
  return p_err < 1e-10 && R_err < 1e-10;
}

Matrix6d TaskSpaceInertia(const Kinematics& k) {
  const Matrix6d Minv_Jt = k.M_q.ldlt().solve(k.J.transpose());
  const Matrix6d lambda_inv = k.J * Minv_Jt;
  Matrix6d out = lambda_inv.inverse();
  return 0.5 * (out + out.transpose());
}

double Manipulability(const Matrix6d& J) {
  return std::sqrt(std::abs((J * J.transpose()).determinant()));
}

}  // namespace wb::ur5
