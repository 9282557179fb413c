#pragma once
/// \file
/// Ground-truth formulas shared by the scenes.

#include <string>
#include <vector>

#include "framework/core/problem.hpp"
#include "framework/scene.hpp"

namespace wb {

/// Internal forces of two effectors pushing along one axis [Donner2018 eq. 8]:
/// f_I,i = ½ sgn(f_i)(|f_1| + |f_2| − |f_1 + f_2|).
void OneDimensionalInternal(double f1, double f2, double* f_I1, double* f_I2);

/// Fills F_I_truth, T_I_truth from h_I_truth [Donner2018 eq. 28] using the sample's positions.
void SetTruthFromInternal(Sample* sample);

/// Fills F_I_reference, T_I_reference from h_I_reference [Donner2018 eq. 28]; leaves the truth
/// untouched (a reference is never a truth).
void SetReferenceFromInternal(Sample* sample);

/// The rows of the methods that solve Donner2018 Problem 1 (eq. 17–21) exactly, `opt` and
/// `beam2d`, marked RowKind::kTruthDefinition for `scenario` ("" = every scenario): the truth
/// is derived by hand from the same definition, so those rows test the solver, not the choice
/// of definition.
std::vector<RowRelation> PlausibleDefinitionRows(const std::string& scenario);

/// The `groten_1d` row marked RowKind::kTruthFormula for `scenario`: the truth is Donner2018
/// eq. 8 on the measured forces, which is that method.
RowRelation OneDimensionalFormulaRow(const std::string& scenario);

/// Sets an all-zero truth (agents agree): h_I = 0, F_I = T_I = 0.
void SetZeroTruth(Sample* sample);

}  // namespace wb
