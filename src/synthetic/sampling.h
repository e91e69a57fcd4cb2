#pragma once
// Shared machinery of the synthetic kinds: portable random numbers, surface pieces described by a
// map from a parameter rectangle, three samplers (quasi-uniform by area, scanner stripes, jittered
// grid mesh) and the assembly of scan and truth.

#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "scanfit/geometry/shape.h"
#include "scanfit/synthetic/generate.h"

namespace scanfit::synthetic {

//! Scan attribute (uchar) set to 1 on outliers. Not in prop:: yet because only `generate` writes it.

//! Random numbers that are the same with every standard library: std::mt19937_64 is specified bit
//! for bit, its distributions are not, so uniform and Gaussian values are derived here.
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  //! Uniform in [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  //! Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  //! Standard normal (Box-Muller; the second value of each pair is kept for the next call).
  double gaussian();

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

//! A point of a true surface: position, unit outward normal, surface id.
struct SurfaceSample {
  Eigen::Vector3d position;
  Eigen::Vector3d normal;
  std::int32_t label = 0;
};

//! Parameters (a, b) of a sample in its piece's rectangle.
struct Parameter {
  double a = 0.0;
  double b = 0.0;
};

//! One surface piece as the image of the rectangle [0, width] x [0, height]. The parameters are
//! lengths close to arc length, so a spacing in parameters is close to one on the surface.
struct Patch {
  Patch(double w, double h, std::function<SurfaceSample(double a, double b)> f)
      : width(w), height(h), eval(std::move(f)) {}

  double width = 0.0;
  double height = 0.0;
  std::function<SurfaceSample(double a, double b)> eval;
  //! Area of the surface per unit parameter area, at most `max_density`; empty = 1 everywhere.
  std::function<double(double a, double b)> density;
  double max_density = 1.0;
  //! Trimming: the piece is the part of the rectangle where this holds; empty = all of it.
  std::function<bool(double a, double b)> inside;
  bool periodic = false;  //!< a = 0 and a = width are the same curve (a closed wall)
};

//! The surface area of a piece inside its trimming (density times the parameter area), from a fine
//! grid's cells: to spread points by area over pieces.
double patch_area(const Patch& patch);

//! Samples uniform by surface area from `count` candidates spread over the rectangle by a Kronecker
//! (R2) sequence that starts at a random offset, each jittered by up to a third of the mean spacing:
//! quasi-uniform, like a scanner's even coverage.
//! Exactly `count` for an untrimmed piece of constant density; otherwise the candidates outside the
//! trimming or above the density are rejected (so ask for count = per_area * width * height * max_density).
std::vector<Parameter> sample_by_area(const Patch& patch, std::size_t count, Random& random);

//! Scanner stripes over the whole rectangle of `patch`: parallel lines at `angle` (radians, from
//! the a axis) whose spacing `spacing` varies by +-15% at random from line to line, sampled at
//! `0.75 spacing` along each line with a smooth +-20% variation. Trimming is honoured.
std::vector<Parameter> sample_stripes(const Patch& patch, double spacing, double angle, Random& random);

//! The stripe spacing that gives about `count` samples over `area` (parameter units squared).
double stripe_spacing(double count, double area);

//! Independent uniform random candidates over the rectangle, `count` of them, rejected outside the
//! trimming or above the density (as sample_by_area asks its count).
std::vector<Parameter> sample_random(const Patch& patch, std::size_t count, Random& random);

//! A cloud's samples of `patch` at `per_area` points per unit of surface area, spread by `sampling`
//! (not Default): stripes at `stripe_angle` (radians, from the a axis) thinned where the density
//! exceeds 1, a grid's vertices, or sample_by_area / sample_random.
std::vector<Parameter> sample_cloud(const Patch& patch, double per_area, Sampling sampling, double stripe_angle,
                                    Random& random);

//! A triangulated jittered grid over the rectangle of `patch`, cells about `spacing` wide. The grid
//! has lines exactly at every b in `b_lines` (interior lines where the surface is not smooth or
//! changes label) and those lines are not jittered across, so no triangle straddles them.
struct GridMesh {
  std::vector<Parameter> parameters;
  std::vector<Triangle> triangles;
};
GridMesh grid_mesh(const Patch& patch, double spacing, const std::vector<double>& b_lines, Random& random);

//! What to do with the true samples: noise along the true normal, outliers, a systematic error.
struct ScanModel {
  double sigma = 0.0;           //!< Gaussian noise along the normal, model units
  double outliers = 0.0;        //!< fraction of points displaced by up to +-outlier_range
  double outlier_range = 0.0;   //!< model units
  //! Extra displacement along the normal (a scanner's calibration error); empty = none.
  std::function<double(const SurfaceSample&)> systematic;
};

//! The samples taken on one patch.
struct PatchSamples {
  const Patch* patch;
  std::vector<Parameter> parameters;
  std::vector<Triangle> triangles;  //!< indices into `parameters`; empty for a cloud
};

//! Evaluates every (patch, parameter) in parallel, then builds `truth` (exact positions, normals,
//! `label`) and `scan` (the same plus noise, outliers marked in `outlier`); triangles are oriented
//! by the true normals. Random numbers are drawn in index order, so the result does not depend on
//! the thread count.
GenerateResult assemble(const std::vector<PatchSamples>& pieces, const ScanModel& model, Random& random,
                        std::vector<std::string> surface_names);

//! Appends `from`'s points to `to`: normals, faces renumbered, every column (zero where a shape
//! lacks it), and `label` offset by `label_offset`.
void append_shape(Shape& to, const Shape& from, std::int32_t label_offset);

//! \throw InputError when a mesh is asked of `kind`, which has none.
void require_cloud(const GenerateParams& params, std::string_view kind);

//! The noise sigma and the number of points a caller asked for, or the kind's defaults.
double noise_or(const GenerateParams& params, double fallback);
std::size_t points_or(const GenerateParams& params, std::size_t fallback);

}  // namespace scanfit::synthetic
