#include "scanfit/synthetic/generate.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <string>

#include "scanfit/core/errors.h"
#include "synthetic/kinds.h"
#include "synthetic/sampling.h"

namespace scanfit {
namespace synthetic {
namespace {

// Splits a requested total (`points`) over the segments in the proportions of `defaults`, the
// paper's counts, which are what 0 gives.
std::vector<std::size_t> split_count(const GenerateParams& params, std::vector<std::size_t> defaults) {
  std::size_t total = 0;
  for (const std::size_t n : defaults) total += n;
  if (params.points == 0 || params.points == total) return defaults;
  std::size_t given = 0;
  for (std::size_t k = 0; k + 1 < defaults.size(); ++k) {
    defaults[k] = static_cast<std::size_t>(std::llround(static_cast<double>(params.points * defaults[k]) / total));
    given += defaults[k];
  }
  defaults.back() = params.points - std::min(given, params.points);
  return defaults;
}

constexpr double k_gap = 0.0015;   // planes-gap: between the segments, about one spacing
constexpr double k_bias = 0.0004;  // planes-gap: B's calibration offset, two default sigmas
constexpr double k_radius = 2.0;   // cylinder-sphere
constexpr double k_height = 1.0;   // cylinder-sphere: of the cylinder

// The paper's kinds: their even sampling (sample_cloud's default), or the one asked for at the same density.
std::vector<Parameter> sample_paper_kind(const Patch& patch, std::size_t count, const GenerateParams& params,
                                         Random& random) {
  return sample_cloud(patch, static_cast<double>(count) / (patch.width * patch.height), params.sampling,
                      std::numbers::pi / 5.0, random);
}

// The same permutation of the scan's and the truth's points (Fisher-Yates), from its own stream.
void shuffle_points(GenerateResult& result, std::uint64_t seed) {
  std::vector<std::uint32_t> order(result.scan.size());
  std::iota(order.begin(), order.end(), 0u);
  Random random(seed ^ 0x5deece66dULL);
  for (std::size_t k = order.size(); k > 1; --k)
    std::swap(order[k - 1], order[static_cast<std::size_t>(random.uniform() * static_cast<double>(k))]);
  result.scan.keep_vertices(order);
  result.truth.keep_vertices(order);
}

}  // namespace

// planes-gap, after seed 001 section 3.1 (unitless, the paper's scale: a part about 0.1 across).
// The truth is ONE plane z = 0 split into two segments side by side with a gap of 0.0015 (about one
// spacing): A (label 0) x in [-0.05, 0], B (label 1) x in [0.0015, 0.0515], both y in [0, 0.1];
// 2439 and 1800 points (spacing 0.0014 and 0.0017). Noise default sigma = 0.0002. The scan of B
// carries a scanner calibration error: +0.0004 (two default sigmas) along z plus a tilt of 0.2
// degrees about the y axis from B's inner edge, so the segments fit as two planes with a gap,
// as in the paper's figure 3b; the truth of both is z = 0.
GenerateResult generate_planes_gap(const GenerateParams& params) {
  require_cloud(params, "planes-gap");
  const std::vector<std::size_t> counts = split_count(params, {2439, 1800});
  const double tilt = std::tan(0.2 * std::numbers::pi / 180.0);
  Random random(params.seed);
  std::vector<Patch> patches;
  for (int side = 0; side < 2; ++side) {
    const double x0 = side == 0 ? -0.05 : k_gap;
    patches.emplace_back(0.05, 0.1, [x0, side](double a, double b) {
      return SurfaceSample{Eigen::Vector3d(x0 + a, b, 0.0), Eigen::Vector3d::UnitZ(), side};
    });
  }
  std::vector<PatchSamples> pieces;
  pieces.reserve(2);
  for (int side = 0; side < 2; ++side)
    pieces.push_back({&patches[side], sample_paper_kind(patches[side], counts[side], params, random), {}});
  const ScanModel model{noise_or(params, 0.0002), params.outliers, 0.02, [tilt](const SurfaceSample& s) {
                          return s.label == 1 ? k_bias + (s.position.x() - k_gap) * tilt : 0.0;
                        }};
  return assemble(pieces, model, random,
                  {"plane A: z = 0, x in [-0.05, 0], y in [0, 0.1]",
                   "plane B: z = 0, x in [0.0015, 0.0515], y in [0, 0.1]; scanned +0.0004 high and tilted 0.2 deg"});
}

// cylinder-sphere, after seed 001 section 3.2 (unitless): a revolution part, the cylinder
// x^2 + y^2 = 4, z in [0, 1] (label 0, 1080 points) standing on the hemisphere |p| = 2, z <= 0
// (label 1, 3200 points); they meet tangentially (G1) on the circle z = 0. Each is sampled
// uniformly by area (the sphere by Archimedes' map, uniform in z). Noise default sigma = 0.002.
GenerateResult generate_cylinder_sphere(const GenerateParams& params) {
  require_cloud(params, "cylinder-sphere");
  const std::vector<std::size_t> counts = split_count(params, {1080, 3200});
  Random random(params.seed);
  const Patch cylinder(2.0 * std::numbers::pi * k_radius, k_height, [](double a, double b) {
    const Eigen::Vector3d radial(std::cos(a / k_radius), std::sin(a / k_radius), 0.0);
    return SurfaceSample{k_radius * radial + Eigen::Vector3d(0.0, 0.0, b), radial, 0};
  });
  const Patch sphere(2.0 * std::numbers::pi * k_radius, k_radius, [](double a, double b) {
    const double z = b - k_radius;
    const double rho = std::sqrt(std::max(0.0, k_radius * k_radius - z * z));
    const Eigen::Vector3d p(rho * std::cos(a / k_radius), rho * std::sin(a / k_radius), z);
    return SurfaceSample{p, p / k_radius, 1};
  });
  std::vector<PatchSamples> pieces{{&cylinder, sample_paper_kind(cylinder, counts[0], params, random), {}},
                                   {&sphere, sample_paper_kind(sphere, counts[1], params, random), {}}};
  const ScanModel model{noise_or(params, 0.002), params.outliers, 0.2, {}};
  return assemble(pieces, model, random,
                  {"cylinder: axis z, radius 2, z in [0, 1]", "sphere: centre origin, radius 2, z <= 0 (tangent to the cylinder at z = 0)"});
}

}  // namespace synthetic

const std::vector<std::string>& generate_kinds() {
  static const std::vector<std::string> kinds{"panel",    "planes-gap", "cylinder-sphere", "primitives", "scene",
                                              "building", "hood"};
  return kinds;
}

std::string_view sampling_name(Sampling sampling) {
  switch (sampling) {
    case Sampling::Default: return "default";
    case Sampling::Even: return "even";
    case Sampling::Striped: return "striped";
    case Sampling::Uniform: return "uniform";
    case Sampling::Grid: return "grid";
  }
  return "default";
}

Sampling parse_sampling(std::string_view name) {
  for (const Sampling s : {Sampling::Default, Sampling::Even, Sampling::Striped, Sampling::Uniform, Sampling::Grid})
    if (name == sampling_name(s)) return s;
  throw InputError("generate: unknown sampling '" + std::string(name) + "' (even, striped, uniform, grid)");
}

GenerateResult generate(std::string_view kind, const GenerateParams& params) {
  if (!std::isfinite(params.noise)) throw InputError::parameter("generate", "noise", "finite", params.noise);
  if (!(params.outliers >= 0.0 && params.outliers <= 1.0))
    throw InputError::parameter("generate", "outliers", "0 to 1", params.outliers);
  // 100 million points is about 4 GB of scan and truth; beyond that a typo is likelier than intent.
  if (params.points > 100'000'000)
    throw InputError::parameter("generate", "points", "at most 100,000,000", static_cast<double>(params.points));
  GenerateResult result;
  if (kind == "panel")
    result = synthetic::generate_panel(params);
  else if (kind == "planes-gap")
    result = synthetic::generate_planes_gap(params);
  else if (kind == "cylinder-sphere")
    result = synthetic::generate_cylinder_sphere(params);
  else if (kind == "primitives")
    result = synthetic::generate_primitives(params);
  else if (kind == "scene")
    result = synthetic::generate_scene(params);
  else if (kind == "hood")
    result = synthetic::generate_hood(params);
  else if (kind == "building")
    result = synthetic::generate_building(params);
  else
    throw InputError("generate: unknown kind '" + std::string(kind) +
                     "' (panel, planes-gap, cylinder-sphere, primitives, scene, building, hood)");
  if (result.scan.size() == 0)
    throw InputError("generate: too few points for " + std::string(kind) + " (asked " + std::to_string(params.points) +
                     ", none came out)");
  if (params.shuffle) synthetic::shuffle_points(result, params.seed);
  return result;
}

}  // namespace scanfit
