/// \file
/// Known answers of the 1-D rule [Donner2018 eq. 8].

#include <gtest/gtest.h>

#include "framework/catalog.hpp"
#include "tests/support/canonical_problems.hpp"

namespace wb {
namespace {

Decomposition RunGroten(const Problem& p) {
  auto method = CreateMethod(BuiltinMethods(), "groten_1d", {});
  Decomposition d;
  method->Decompose(p, &d);
  return d;
}

TEST(Groten1dTest, DonnerFig2) {
  const struct {
    double f1, f2, fI1, fI2;
  } cases[] = {{2, 0, 0, 0}, {1, 1, 0, 0}, {3, -1, 1, -1}, {-1, 3, -1, 1}, {-4, 4, -4, 4}};
  for (const auto& c : cases) {
    const Decomposition d = RunGroten(testing::DonnerFig2(c.f1, c.f2));
    ASSERT_EQ(d.status, Status::kOk) << d.message;
    EXPECT_DOUBLE_EQ(d.h_I(0, 0), c.fI1) << c.f1 << "," << c.f2;  // [Donner2018 eq. 8]
    EXPECT_DOUBLE_EQ(d.h_I(0, 1), c.fI2) << c.f1 << "," << c.f2;
  }
}

TEST(Groten1dTest, AnyAxisAlongTheEffectorLine) {
  const Vector3d axis = Vector3d(1, 2, -2) / 3.0;
  const Problem p = testing::MakeProblem({-axis, 2 * axis}, {3 * axis, -1 * axis}, {});
  const Decomposition d = RunGroten(p);
  ASSERT_EQ(d.status, Status::kOk) << d.message;
  EXPECT_LT((d.h_I.col(0).head<3>() - axis).norm(), 1e-12);
}

TEST(Groten1dTest, NotApplicableOutsideOneDimension) {
  EXPECT_EQ(RunGroten(testing::MakeProblem({Vector3d(-1, 0, 0), Vector3d(1, 0, 0)},
                                           {Vector3d(1, 1, 0), Vector3d(1, 0, 0)}, {}))
                .status,
            Status::kNotApplicable);
  EXPECT_EQ(RunGroten(testing::MakeProblem({Vector3d(-1, 0, 0), Vector3d(1, 0, 0)},
                                           {Vector3d(0, 1, 0), Vector3d(0, 1, 0)}, {}))
                .status,
            Status::kNotApplicable);  // forces across the effector line would induce torque
  EXPECT_EQ(RunGroten(testing::MakeProblem({Vector3d(0, 0, 0)}, {Vector3d(1, 0, 0)}, {})).status,
            Status::kNotApplicable);  // n = 1
}

}  // namespace
}  // namespace wb
