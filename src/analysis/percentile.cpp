#include "scanfit/analysis/percentile.h"

#include <algorithm>
#include <cmath>

#include "scanfit/core/errors.h"

namespace scanfit {

double percentile(std::vector<double> values, double percent) {
  if (!(percent >= 0.0 && percent <= 100.0)) throw InputError::parameter("percentile", "percent", "0 to 100", percent);
  if (values.empty()) return 0.0;
  const auto rank = std::min(values.size() - 1, static_cast<std::size_t>(std::floor(percent / 100.0 * double(values.size()))));
  const auto nth = values.begin() + static_cast<std::ptrdiff_t>(rank);
  std::nth_element(values.begin(), nth, values.end());
  return *nth;
}

}  // namespace scanfit
