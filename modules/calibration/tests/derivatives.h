// A cost functor's Jacobians against Ceres's numeric differentiation (ceres::GradientChecker),
// for the calibration tests: every functor's derivatives are checked twice (autodiff here).
#pragma once

#include <vector>

#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

namespace roost::calibration::testing {

inline ::testing::AssertionResult DerivativesAgree(const ceres::CostFunction& cost,
                                                   const std::vector<const double*>& blocks,
                                                   const ceres::NumericDiffOptions& nd = {}) {
  const std::vector<const ceres::Manifold*>* euclidean = nullptr;
  ceres::GradientChecker checker(&cost, euclidean, nd);
  ceres::GradientChecker::ProbeResults r;
  if (checker.Probe(blocks.data(), 1e-5, &r)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << r.error_log;
}

}  // namespace roost::calibration::testing
