#pragma once
/// \file
/// Ground-truth formulas shared by the scenes.

#include "framework/core/problem.hpp"
#include "framework/scene.hpp"

namespace wb {

/// Internal forces of two effectors pushing along one axis [Donner2018 eq. 8]:
/// f_I,i = ½ sgn(f_i)(|f_1| + |f_2| − |f_1 + f_2|).
void OneDimensionalInternal(double f1, double f2, double* f_I1, double* f_I2);

/// Fills F_I_truth, T_I_truth from h_I_truth [Donner2018 eq. 28] using the sample's positions.
void SetTruthFromInternal(Sample* sample);

/// Sets an all-zero truth (agents agree): h_I = 0, F_I = T_I = 0.
void SetZeroTruth(Sample* sample);

}  // namespace wb
