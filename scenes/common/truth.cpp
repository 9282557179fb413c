/// \file
/// Ground-truth formulas (see truth.hpp).

#include "scenes/common/truth.hpp"

#include <cmath>

#include "framework/core/measures.hpp"

namespace wb {

void OneDimensionalInternal(double f1, double f2, double* f_I1, double* f_I2) {
  const double compensated = std::abs(f1) + std::abs(f2) - std::abs(f1 + f2);  // [Donner2018 eq. 8]
  auto sgn = [](double x) { return static_cast<double>((x > 0.0) - (x < 0.0)); };
  *f_I1 = 0.5 * sgn(f1) * compensated;
  *f_I2 = 0.5 * sgn(f2) * compensated;
}

void SetTruthFromInternal(Sample* sample) {
  const Disagreement d = ComputeDisagreement(sample->problem.r, sample->h_I_truth);
  sample->F_I_truth = d.F_I;
  sample->T_I_truth = d.T_I;
}

void SetReferenceFromInternal(Sample* sample) {
  const Disagreement d = ComputeDisagreement(sample->problem.r, sample->h_I_reference);
  sample->F_I_reference = d.F_I;
  sample->T_I_reference = d.T_I;
}

std::vector<RowRelation> PlausibleDefinitionRows(const std::string& scenario) {
  const std::string why =
      "the truth is derived from Donner2018 Def. 1, which these solve (the row tests the solver)";
  return {{scenario, "opt", RowKind::kTruthDefinition, why},
          {scenario, "beam2d", RowKind::kTruthDefinition, why}};
}

RowRelation OneDimensionalFormulaRow(const std::string& scenario) {
  return {scenario, "groten_1d", RowKind::kTruthFormula,
          "the truth is Donner2018 eq. 8 on the measured axial forces, this method's formula"};
}

void SetZeroTruth(Sample* sample) {
  sample->h_I_truth.setZero(6, sample->problem.n());
  sample->F_I_truth = 0.0;
  sample->T_I_truth = 0.0;
}

}  // namespace wb
