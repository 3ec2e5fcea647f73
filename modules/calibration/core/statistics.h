// Small statistics shared by the calibrations.
#pragma once

#include <vector>

namespace roost::calibration {

// Integrated autocorrelation time, in samples, of a zero-mean residual sequence: 1 + 2 Σ ρ(lag),
// summed until ρ first drops below 0.05 (at most min(n/4, 2000) lags). The covariance of a fit
// to correlated residuals is too small by this factor. 1 for an all-zero sequence.
double IntegratedAutocorrelation(const std::vector<double>& x);

}  // namespace roost::calibration
