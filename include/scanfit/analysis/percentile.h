#pragma once
//! \file
//! \brief Percentiles of per-vertex values: the region-growing thresholds of seed 000 ("the value
//! that is larger than that of a certain percentage of the other vertices") and medians.

#include <vector>

namespace scanfit {

//! \brief The value at rank floor(percent / 100 * n) of the sorted `values` (clamped to the last),
//! so at least `percent` % of them are at or below it; percentile 50 is the median (upper one for
//! even n). Takes the values by value because it partially sorts them. O(n).
//! \param percent 0 to 100
//! \return 0 for no values.
//! \throw InputError for a percent outside 0..100.
double percentile(std::vector<double> values, double percent);

}  // namespace scanfit
