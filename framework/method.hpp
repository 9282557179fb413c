#pragma once
/// \file
/// The method plug-in interface (ARCHITECTURE.md "Plug-ins"). A method has static info and a
/// lifecycle: `Prepare(n)` may allocate and is not timed; `Decompose(problem, out)` checks the
/// input, calls `DoDecompose`, and derives h_I = h − h_M. Numerical trouble is a status.

#include <climits>
#include <map>
#include <string>

#include "framework/core/decomposition.hpp"
#include "framework/core/problem.hpp"
#include "framework/params.hpp"

namespace wb {

/// What a method needs and promises.
struct Capabilities {
  bool needs_inertias = false;                ///< needs Problem::mass and rotational_inertia
  bool needs_commanded_acceleration = false;  ///< needs Problem::commanded_acceleration
  bool needs_twist = false;                   ///< needs the object twist
  bool iterative = false;                     ///< reports iterations and residuals
  bool allocation_free = true;                ///< no heap use in Decompose after Prepare
  bool rotation_invariant = true;             ///< decomposition rotates with the frame {o}
  bool permutation_invariant = true;          ///< relabelling effectors relabels the result
  bool time_series = true;                    ///< fast enough for per-sample use on time series
  int min_effectors = 1;                      ///< smallest n it applies to
  int max_effectors = INT_MAX;                ///< largest n it applies to
  /// Time and memory of one Decompose in n, e.g. "O(n) time and memory" (`bench list`).
  std::string cost;
  /// What max_effectors rests on when it bounds the cost rather than the method's domain: the
  /// measurement at the limit. Empty when max_effectors is the domain (e.g. planar n = 2).
  std::string limit_note;
};

/// Static description of a method.
struct MethodInfo {
  std::string id;               ///< catalogue id, e.g. "pinv"
  std::string display_name;     ///< e.g. "Moore–Penrose pseudoinverse G†"
  std::string citation;         ///< key and equations, e.g. "Donner2018 eq. 7"
  std::string summary;          ///< one sentence
  std::string invariance_note;  ///< which invariances it lacks, and why (empty: all hold)
  std::string auxiliary;        ///< meaning of Decomposition::auxiliary (empty: none)
  Capabilities capabilities;
};

/// Base class of every decomposition method.
class Method {
 public:
  /// Constructs with static info.
  explicit Method(MethodInfo info) : info_(std::move(info)) {}
  virtual ~Method() = default;
  Method(const Method&) = delete;
  Method& operator=(const Method&) = delete;

  /// Static info of this method.
  const MethodInfo& info() const { return info_; }

  /// Sizes internal storage for n effectors. May allocate; not timed. Called automatically by
  /// Decompose when n changes.
  void Prepare(Eigen::Index n);
  /// The n of the last Prepare (−1 before the first).
  Eigen::Index prepared_n() const { return prepared_n_; }

  /// Decomposes `p` into `out` (h_M, h_I, status, certificates). Checks shapes, finiteness and
  /// required inputs first; a problem the method cannot handle yields kNotApplicable with a
  /// message. Allocation-free after Prepare(n) when the method claims it and `out` is sized.
  Status Decompose(const Problem& p, Decomposition* out);

  /// Lists the method's parameters (its current values are the effective ones).
  virtual void VisitParams(ParamVisitor& visitor) { (void)visitor; }

  /// Effective parameters, formatted, keyed by name.
  std::map<std::string, std::string> EffectiveParams();

  /// For time series: when enabled, an iterative method may start from the previous sample's
  /// solution. Closed-form methods ignore it.
  virtual void SetWarmStart(bool enabled) { (void)enabled; }

  /// Called once after the last sample of a cell (and at the end of a `bench decompose` input).
  /// A method holding a resource across samples (the external method's process) checks and
  /// releases it here, and throws std::runtime_error when that reveals a failure; the runner
  /// records it as the cell's error. Most methods hold nothing.
  virtual void Finish() {}

 protected:
  /// Method-specific preparation for n effectors.
  virtual void DoPrepare(Eigen::Index n) { (void)n; }
  /// Writes h_M (and certificates) into `out`, or sets a non-ok status. `p` is valid and
  /// finite, with n == prepared size, and holds every input the capabilities name. h_M must
  /// satisfy G h_M = G h; the framework derives h_I = h − h_M. A method whose own definition of
  /// the internal wrench is not h − h_M (e.g. it counts applied moments as internal, which are
  /// not in null(G)) keeps that h_M and also sets `out->has_own_disagreement` with own_F_I,
  /// own_T_I (eq. 28 of its own internal wrench); the measures then report those as its F_I,
  /// T_I, and eq. 28 of h − h_M as F_I_nullspace, T_I_nullspace.
  virtual void DoDecompose(const Problem& p, Decomposition* out) = 0;

 private:
  MethodInfo info_;
  Eigen::Index prepared_n_ = -1;
};

}  // namespace wb
