#pragma once
//! \file
//! \brief Deterministic synthetic scans with ground truth (`scanfit generate`).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "scanfit/geometry/shape.h"

namespace scanfit {

//! \brief How the points are spread over a surface.
enum class Sampling : std::uint8_t {
  Default,  //!< the kind's own: stripes on the panel, even elsewhere
  Even,     //!< quasi-uniform by area (a jittered low-discrepancy sequence), like merged scanner passes
  Striped,  //!< scanner stripes: lines about a spacing apart, denser along each line
  Uniform,  //!< independent uniform random by area, with the clumps and holes of a resampled scan
  Grid,     //!< the vertices of a jittered grid, as a structured-light camera's pixels
};
//! \brief "even", "striped", "uniform", "grid" (and "default").
std::string_view sampling_name(Sampling sampling);
//! \throw InputError for another name.
Sampling parse_sampling(std::string_view name);

//! \brief Options of every kind; a field a kind does not use is ignored.
struct GenerateParams {
  std::size_t points = 0;      //!< target number of points; 0 = the kind's default
  double noise = -1.0;         //!< Gaussian noise sigma along the true normal, model units; < 0 = the kind's default
  //! fraction of points made outliers, 0 to 1: moved along the normal uniformly within +-5 mm
  //! (panel, primitives, scene), +-0.5 m (building) or +-100 default sigmas (the unitless kinds) and
  //! marked by the uchar attribute `outlier` = 1 in the scan
  double outliers = 0.0;
  std::uint64_t seed = 1;      //!< the same seed gives the same file on every machine and thread count
  bool mesh = false;           //!< triangulate: panel, primitives and scene (the other kinds throw)
  Sampling sampling = Sampling::Default;  //!< of a cloud (a mesh's vertices are its grid's)
  //! true: the points (and the truth's, alike) in a random order, as a merge of scans or another
  //! tool's export has them, instead of the order they were sampled in (scanner order)
  bool shuffle = false;
};

//! \brief A scan and its truth: `scan` carries true normals and the `label` attribute (true surface
//! id); `truth` is the same vertices without noise (and without outliers).
struct GenerateResult {
  Shape scan;
  Shape truth;
  std::vector<std::string> surface_names;  //!< label id -> what the surface is ("fillet", "plane +z", ...)
};

//! \brief Kinds: panel, planes-gap, cylinder-sphere, primitives, scene, building, hood.
const std::vector<std::string>& generate_kinds();

//! \brief Generates a synthetic scan.
//! \throw InputError for an unknown kind, a mesh of a kind without one, or a parameter out of range.
GenerateResult generate(std::string_view kind, const GenerateParams& params = {});

}  // namespace scanfit
