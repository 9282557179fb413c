#include "tests/support/canonical_problems.hpp"

#include <cmath>

#include <Eigen/Geometry>

namespace wb::testing {

Problem MakeProblem(const std::vector<Vector3d>& r, const std::vector<Vector3d>& f,
                    const std::vector<Vector3d>& t) {
  Problem p;
  p.Resize(static_cast<Eigen::Index>(r.size()));
  for (size_t i = 0; i < r.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    p.r.col(k) = r[i];
    p.h.col(k).head<3>() = f[i];
    p.h.col(k).tail<3>() = t.empty() ? Vector3d::Zero() : t[i];
  }
  return p;
}

Problem DonnerFig2(double f1, double f2) {
  return MakeProblem({Vector3d(-0.5, 0, 0), Vector3d(0.5, 0, 0)},
                     {Vector3d(f1, 0, 0), Vector3d(f2, 0, 0)}, {});
}

Problem ErhartFig4(double L, const Vector3d& f1, const Vector3d& t1, const Vector3d& f2,
                   const Vector3d& t2) {
  return MakeProblem({Vector3d(-L, 0, 0), Vector3d(L, 0, 0)}, {f1, f2}, {t1, t2});
}

std::vector<Problem> PlanarTwoEffectorProblems(std::uint64_t seed, int count) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::vector<Problem> out;
  for (int k = 0; k < count; ++k) {
    Problem p;
    p.Resize(2);
    for (int i = 0; i < 2; ++i) {
      p.r(0, i) = uni(rng);
      p.r(1, i) = uni(rng);
      p.h(0, i) = 3.0 * unit(rng);
      p.h(1, i) = 3.0 * unit(rng);
      p.h(5, i) = unit(rng);
    }
    out.push_back(p);
  }
  return out;
}

Problem RandomProblem(std::mt19937_64& rng, int n, bool centroid_at_com) {
  std::uniform_real_distribution<double> pos(-0.5, 0.5);
  std::normal_distribution<double> force(0.0, 10.0);
  std::normal_distribution<double> torque(0.0, 1.0);
  Problem p;
  p.Resize(n);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      p.r(k, i) = pos(rng);
      p.h(k, i) = force(rng);
      p.h(3 + k, i) = torque(rng);
    }
  }
  if (centroid_at_com) {
    const Vector3d c = p.r.rowwise().mean();
    p.r.colwise() -= c;
  }
  return p;
}

void AddRandomDynamics(std::mt19937_64& rng, Problem* p) {
  std::uniform_real_distribution<double> mass(0.5, 5.0);
  std::normal_distribution<double> unit(0.0, 1.0);
  const Eigen::Index n = p->n();
  p->mass.resize(n);
  p->rotational_inertia.resize(3, 3 * n);
  p->commanded_acceleration.resize(6, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    p->mass(i) = mass(rng);
    Matrix3d a;
    for (int k = 0; k < 9; ++k) a(k / 3, k % 3) = unit(rng);
    p->rotational_inertia.block<3, 3>(0, 3 * i) = 0.1 * (a * a.transpose() + Matrix3d::Identity());
    for (int k = 0; k < 6; ++k) p->commanded_acceleration(k, i) = unit(rng);
  }
  p->has_twist = true;
  for (int k = 0; k < 3; ++k) {
    p->linear_velocity(k) = unit(rng);
    p->angular_velocity(k) = unit(rng);
  }
}

std::vector<NamedProblem> ConformanceProblems(std::uint64_t seed) {
  std::vector<NamedProblem> out;
  out.push_back({"donner_fig2_case1", DonnerFig2(2, 0)});
  out.push_back({"donner_fig2_case2", DonnerFig2(1, 1)});
  out.push_back({"donner_fig2_case3", DonnerFig2(3, -1)});
  out.push_back({"erhart_fig4_torque", ErhartFig4(1.0, Vector3d(0, -0.25, 0), Vector3d(0, 0, 0.25),
                                                  Vector3d(0, 0.25, 0), Vector3d(0, 0, 0.25))});
  out.push_back({"single_effector", MakeProblem({Vector3d(0.1, 0.2, 0.3)}, {Vector3d(1, 2, 3)},
                                                {Vector3d(0.1, -0.2, 0.3)})});
  out.push_back({"all_zero", MakeProblem({Vector3d(-1, 0, 0), Vector3d(1, 0, 0)},
                                         {Vector3d::Zero(), Vector3d::Zero()}, {})});
  out.push_back({"walker_turning", MakeProblem({Vector3d(-0.5, 0, 0), Vector3d(0, 0, 0)},
                                               {Vector3d(10, 0, 0), Vector3d::Zero()},
                                               {Vector3d::Zero(), Vector3d(0, 0, 3)})});
  out.push_back(
      {"three_fingers",
       MakeProblem(
           {Vector3d(0.05, 0, 0), Vector3d(-0.025, 0.0433, 0), Vector3d(-0.025, -0.0433, 0)},
           {Vector3d(-2, 0.5, 1), Vector3d(1, -1.7, 1), Vector3d(1, 1.7, 1)}, {})});
  std::mt19937_64 rng(seed);
  for (int n : {2, 3, 4, 5, 10}) {
    for (int k = 0; k < 3; ++k) {
      Problem p = RandomProblem(rng, n, k == 0);
      AddRandomDynamics(rng, &p);
      out.push_back({"random_n" + std::to_string(n) + "_" + std::to_string(k) + "_seed" +
                         std::to_string(seed),
                     p});
    }
  }
  return out;
}

Matrix3d RandomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> unit(0.0, 1.0);
  Eigen::Quaterniond q(unit(rng), unit(rng), unit(rng), unit(rng));
  q.normalize();
  return q.toRotationMatrix();
}

Problem Rotated(const Problem& p, const Matrix3d& R) {
  Problem q = p;
  q.r = R * p.r;
  for (Eigen::Index i = 0; i < p.n(); ++i) {
    q.h.col(i).head<3>() = R * p.h.col(i).head<3>();
    q.h.col(i).tail<3>() = R * p.h.col(i).tail<3>();
    if (p.has_commanded_acceleration()) {
      q.commanded_acceleration.col(i).head<3>() = R * p.commanded_acceleration.col(i).head<3>();
      q.commanded_acceleration.col(i).tail<3>() = R * p.commanded_acceleration.col(i).tail<3>();
    }
    if (p.rotational_inertia.cols() == 3 * p.n()) {
      q.rotational_inertia.block<3, 3>(0, 3 * i) =
          R * p.rotational_inertia.block<3, 3>(0, 3 * i) * R.transpose();
    }
  }
  q.linear_velocity = R * p.linear_velocity;
  q.angular_velocity = R * p.angular_velocity;
  return q;
}

Problem Permuted(const Problem& p, const std::vector<int>& perm) {
  Problem q = p;
  for (size_t k = 0; k < perm.size(); ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    const auto j = static_cast<Eigen::Index>(perm[k]);
    q.r.col(i) = p.r.col(j);
    q.h.col(i) = p.h.col(j);
    if (p.mass.size() == p.n()) q.mass(i) = p.mass(j);
    if (p.rotational_inertia.cols() == 3 * p.n()) {
      q.rotational_inertia.block<3, 3>(0, 3 * i) = p.rotational_inertia.block<3, 3>(0, 3 * j);
    }
    if (p.has_commanded_acceleration())
      q.commanded_acceleration.col(i) = p.commanded_acceleration.col(j);
  }
  return q;
}

Problem RandomInstance(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  auto vec = [&](double lo, double hi) {
    Vector3d d(g(rng), g(rng), g(rng));
    d.normalize();
    return Vector3d(std::pow(10.0, lo + (hi - lo) * u(rng)) * d);
  };
  Problem p;
  p.Resize(n);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) p.r(k, i) = u(rng) - 0.5;
    Vector3d f = vec(-2, 2);
    Vector3d t = vec(-2, 2);
    const double pick = u(rng);
    if (pick < 0.15) {
      f.setZero();
    } else if (pick < 0.3) {
      t.setZero();
    } else if (pick < 0.4) {
      f(static_cast<int>(3 * u(rng)) % 3) = 0.0;
    } else if (pick < 0.5) {
      t(static_cast<int>(3 * u(rng)) % 3) = 0.0;
    }
    p.h.col(i).head<3>() = f;
    p.h.col(i).tail<3>() = t;
  }
  return p;
}

}  // namespace wb::testing
