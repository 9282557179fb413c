#pragma once
/// \file
/// `grasp`: a rigid object held by n ≥ 3 frictional point-contact fingers, lifted and turned
/// under gravity; the commanded grip is the truth (SPEC §5).
///
/// Physics (Bullet, double precision, fixed step dt_s, gravity −9.81 m/s² along world z): a
/// cylinder (`object_radius_m` 0.04 m, `object_half_height_m` 0.05 m, `object_mass_kg` 0.3 kg,
/// axis vertical) touched on its side near its CoM height by `fingers` (n, 3) spherical fingers
/// (`finger_radius_m` 0.01 m, `finger_mass_kg` 0.02 kg, no rotation: point contacts apply
/// forces only) with Coulomb friction `friction` (1.0). The object is a cylinder, not a box, so
/// that three contact normals meet at the axis. Deviation from the "box": on a box three
/// inward normals cannot all pass through the CoM. The sensor of finger i is its contact: the
/// manifold's normal and both friction impulses ÷ dt_s, at the mean contact point.
///
/// Scenarios: `symmetric`: n fingers at 360° i/n; `asymmetric`: 3 at 0°, 100°, 230°. Trajectory
/// (T = duration_s): lift by `lift_m` (0.05 m) over [0.1 T, 0.5 T]; `symmetric` also turns about
/// the vertical axis by `turn_rad` (0.5 rad) over [0.4 T, 0.9 T].
///
/// Control: the object wrench h_o (PD on pose plus feedforward of m_o (p̈_d + g) and J ω̇_d)
/// is distributed over the fingers by the forces-only minimum-norm split
/// f_M = G_fᵀ (G_f G_fᵀ)⁻¹ h_o, plus the grip f_G,i = g_i n_i along the inward normals with
/// Σ g_i n_i = 0 (g_i = `grip_N` on the regular polygon of `symmetric`; in `asymmetric` the
/// barycentric weights of the axis in the contact triangle, scaled so that Σ g_i = 3 `grip_N`);
/// each finger adds its own m_f (p̈_d + g) feedforward.
///
/// Contacts: at height z_c = `contact_height_m` (0.01 m) above the CoM plane, r_i = R m_i + z_c e_z
/// with m_i the outward radial unit vector, n_i = −m_i.
///
/// Truth (`symmetric`): h_I,i = [g_i n_i; 0], F_I = ½ Σ g_i = n `grip_N`/2 [Donner2018 eq. 28].
/// Proof (commanded wrench): for vertical F and T about the axis, the minimum-norm solution of
/// Σ f_M,i = F, Σ r_i × f_M,i = T is f_M,i = F/n + τ t_i (t_i = e_z × m_i; Σ m_i = Σ t_i = 0 on
/// the regular polygon, so Σ f_M,i = F and Σ r_i × f_M,i = n R τ e_z): it lies in the row
/// space of G_f (λ_f + r_i × μ e_z with μ ∥ e_z). It is plausible: (19) f_M,i·(f_M,i − f_i)
/// = −g_i f_M,i·n_i = 0; (20) t_fM,i·(t_fM,i − t_f,i) = −(r_i × f_M,i)·(r_i × g_i n_i)
/// = −g_i c R z_c < 0 (c = F_z/n > 0 under gravity), strictly inside the ball. Being the
/// unconstrained minimum it is the minimum-norm plausible split [Donner2018 Problem 1], so the
/// internal part is exactly the grip. Contacts exactly in the CoM plane (z_c = 0) would put the
/// split on the boundary of (20), where a sub-millimetre offset below the plane (z < 0) makes the
/// grip implausible and the answer jump; z_c > 0 keeps a margin. `asymmetric`: unequal vertical
/// shares need x/y torques that z_c turns into horizontal manipulation forces, so the grip is not
/// exactly internal: truth undefined (NaN); the scenario is for comparing methods. Deviation: the
/// issue asks for Donner2018 Fig. 6's three-fingered case; its geometry is not printed and an
/// asymmetric layout has no exact truth here. The readings deviate from the command by the
/// fingers' inertia residuals and the contact solver; the tests bound that deviation.

#include <Eigen/Core>
#include <string>

#include "framework/scene.hpp"

namespace wb {

/// The grasp scene (id "grasp", scenarios "symmetric", "asymmetric").
class GraspScene final : public Scene {
 public:
  /// Parameters (units in the names).
  struct Params {
    std::string scenario = "symmetric";  ///< finger layout
    int fingers = 3;                     ///< number of fingers n (symmetric; asymmetric: 3)
    double duration_s = 2.0;             ///< simulated time T [s]
    double dt_s = 0.001;                 ///< physics step [s]
    double sample_period_s = 0.01;       ///< time between samples [s]
    double object_mass_kg = 0.3;         ///< m_o [kg]
    double object_radius_m = 0.04;       ///< cylinder radius [m]
    double object_half_height_m = 0.05;  ///< cylinder half height [m]
    double finger_mass_kg = 0.02;        ///< finger mass [kg]
    double finger_radius_m = 0.01;       ///< finger sphere radius [m]
    double friction = 1.0;               ///< Coulomb friction coefficient
    double grip_N = 5.0;                 ///< mean grip per finger (Σ g_i = 3 grip_N) [N]
    double contact_height_m = 0.01;      ///< contacts above the CoM plane [m]
    double lift_m = 0.05;                ///< lift height [m]
    double turn_rad = 0.5;               ///< turn about the vertical axis (symmetric) [rad]
    std::string load_rule = "min_norm";  ///< load distribution: min_norm, weighted, leader
    double weight_contrast = 0.5;        ///< weighted: κ of the shares (1 + κ cos 2θ_i)/n
    double leader_share = 0.35;          ///< leader: share β of finger 0
    std::string sensor = "contact";      ///< readings: contact impulses or commanded forces

    /// Lists the fields.
    void Visit(ParamVisitor& v);
  };

  /// Static info for the catalogue.
  static SceneInfo StaticInfo();
  /// The rule's nominal load weights w_i (Σ w_i = 1; symmetric: Σ w_i m_i = 0), one per
  /// finger, for valid parameters.
  static Eigen::VectorXd NominalWeights(const Params& params);
  /// Validates the parameters (throws InputError).
  explicit GraspScene(const Params& params);

  std::string scenario() const override { return params_.scenario; }
  void VisitParams(ParamVisitor& visitor) override { params_.Visit(visitor); }
  std::int64_t Record(std::uint64_t seed, const SampleSink& sink) override;

 private:
  Params params_;
};

}  // namespace wb
