#pragma once
//! \file
//! \brief Surface-type labels from the signs of mean and Gaussian curvature (seed 000,
//! "Surface-Type Labeling"; Besl and Jain's HK table), after median and mean filtering over the
//! neighbourhood graph.

#include <cstdint>
#include <span>
#include <vector>

namespace scanfit {

class NeighborGraph;

//! \brief The eight HK types and their `hk_label` codes (CLI.md). Signs follow fitting/curvature.h:
//! with outward normals a convex surface has H < 0, so a sphere is a peak.
enum class SurfaceType : std::int32_t {
  flat = 0,           //!< H = 0, K = 0
  peak = 1,           //!< H < 0, K > 0
  ridge = 2,          //!< H < 0, K = 0
  saddle_ridge = 3,   //!< H < 0, K < 0
  minimal = 4,        //!< H = 0, K < 0
  pit = 5,            //!< H > 0, K > 0
  valley = 6,         //!< H > 0, K = 0
  saddle_valley = 7,  //!< H > 0, K < 0
};

//! \brief Per-vertex filters over `graph`: each pass replaces a vertex's value by the median
//! (mean) of itself and its neighbours in the same `group` (so sharp vertices and smooth ones do not
//! mix). Vertices with `valid` = 0 neither change nor contribute. Passes read the previous pass
//! only, so the result does not depend on the thread count. Every channel (one value per vertex
//! each, such as H and K) is filtered alike in one walk over the graph; the result holds them in order.
//! \param group  one class per vertex, or empty for a single class
//! \param valid  one flag per vertex, or empty for all valid
std::vector<std::vector<float>> median_filter(const NeighborGraph& graph, std::span<const std::span<const float>> channels,
                                              int passes, std::span<const std::uint8_t> group = {},
                                              std::span<const std::uint8_t> valid = {});
std::vector<std::vector<float>> mean_filter(const NeighborGraph& graph, std::span<const std::span<const float>> channels,
                                            int passes, std::span<const std::uint8_t> group = {},
                                            std::span<const std::uint8_t> valid = {});

//! \brief HK type of a vertex from (filtered) H and K and a zero band `zero` (1/model units).
//! H counts as zero when |H| <= zero; K counts as zero when the principal curvature of smaller
//! magnitude, H -+ sqrt(H^2 - K), is within `zero` (K compared in the units of a curvature, so one
//! band serves both; K > H^2 is read as an umbilic, k1 = k2 = H). Then H = 0 with K > 0, the
//! table's impossible case, cannot occur.
SurfaceType surface_type(double mean, double gaussian, double zero);

}  // namespace scanfit
