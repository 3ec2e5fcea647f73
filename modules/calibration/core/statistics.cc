#include "modules/calibration/core/statistics.h"

#include <algorithm>

namespace roost::calibration {

double IntegratedAutocorrelation(const std::vector<double>& x) {
  double var = 0;
  for (double v : x) var += v * v;
  if (var <= 0) return 1.0;
  double t = 1.0;
  for (size_t lag = 1; lag < std::min<size_t>(x.size() / 4, 2000); ++lag) {
    double c = 0;
    for (size_t i = lag; i < x.size(); ++i) c += x[i] * x[i - lag];
    const double rho = c / var;
    if (rho < 0.05) break;
    t += 2 * rho;
  }
  return t;
}

}  // namespace roost::calibration
