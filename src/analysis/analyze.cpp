#include "scanfit/analysis/analyze.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <tuple>

#include <tbb/parallel_invoke.h>

#include "core/huge_pages.h"
#include "scanfit/analysis/percentile.h"
#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/geometry/property_names.h"
#include "scanfit/neighbors/graph.h"
#include "scanfit/neighbors/kdtree.h"
#include "scanfit/neighbors/normals.h"
#include "scanfit/neighbors/scan_context.h"

namespace scanfit {
namespace {

// Standard deviation of H of one quadric fit, in units of sigma / (sqrt(N) r^2): sqrt(48) = 6.9
// for equal weights over a disc; about 7 with the (1 - d^2/r^2)^2 weights (measured on a noisy plane).
constexpr double k_mean_curvature_noise = 7.0;
// The colour map saturates at this percentile of |H|, so a few creases do not wash out the rest.
constexpr double k_color_percentile = 95.0;

template <class T>
std::vector<double> fitted_values(std::span<const T> values, std::span<const std::uint8_t> keep) {
  std::vector<double> out = detail::huge_page_vector(values.size(), 0.0);
  std::size_t count = 0;
  for (std::size_t i = 0; i < values.size(); ++i)
    if (keep[i]) out[count++] = static_cast<double>(values[i]);
  out.resize(count);
  return out;
}

}  // namespace

AnalyzeResult analyze(ScanContext& context, const AnalyzeParams& params) {
  if (!(params.percentile >= 0.0 && params.percentile <= 100.0))
    throw InputError::parameter("analyze", "percentile", "0 to 100", params.percentile);
  if (params.median_passes < 0) throw InputError::parameter("analyze", "median_passes", ">= 0", params.median_passes);
  if (params.mean_passes < 0) throw InputError::parameter("analyze", "mean_passes", ">= 0", params.mean_passes);
  if (!(params.zero_band >= 0.0)) throw InputError::parameter("analyze", "zero_band", ">= 0", params.zero_band);
  const Shape& shape = context.shape();
  const std::size_t n = shape.size();
  const auto progress = [&](double f) {
    if (params.progress) params.progress(f);
  };

  AnalyzeResult result;
  auto lap = std::chrono::steady_clock::now();
  const auto stage = [&](double& seconds) {
    const auto now = std::chrono::steady_clock::now();
    seconds = std::chrono::duration<double>(now - lap).count();
    lap = now;
  };
  progress(0.0);
  const NeighborGraph& graph = context.graph();
  const KdTree& tree = context.kd_tree();
  result.mean_spacing = context.spacing();
  stage(result.seconds.tree);
  // A cloud's PCA normals are oriented through the fits (CurvatureParams::orient_centres): far
  // cheaper than orienting them over the whole graph, which is a serial pass.
  const bool bare_cloud = !context.is_mesh() && context.normal_source() == NormalSource::None;
  const std::vector<Eigen::Vector3f> start =
      bare_cloud ? context.unoriented_normals()
                 : std::vector<Eigen::Vector3f>(context.normals().begin(), context.normals().end());
  stage(result.seconds.normals);
  progress(0.1);
  CurvatureParams curvature_params = params.curvature;
  curvature_params.orient_centres = curvature_params.orient_centres || bare_cloud;
  result.curvature = estimate_curvature(shape, tree, start, result.mean_spacing, curvature_params);
  stage(result.seconds.curvature);
  const CurvatureResult& c = result.curvature;
  progress(0.8);

  result.normals = detail::huge_page_vector(n, Eigen::Vector3f::Zero().eval());
  parallel_for(n, [&](std::size_t i) { result.normals[i] = c.fitted[i] ? c.normals[i] : start[i]; });
  // Three serial selections over a million values: side by side.
  double points = 0.0;
  tbb::parallel_invoke(
      [&] { result.noise_g0_threshold = percentile(fitted_values<float>(c.noise_g0, c.fitted), params.percentile); },
      [&] { result.noise_g1_threshold = percentile(fitted_values<float>(c.noise_g1, c.fitted), params.percentile); },
      [&] { points = percentile(fitted_values<std::uint32_t>(c.ball_size, c.fitted), 50.0); });

  result.spacing = local_spacing(shape, graph, c);
  result.sharp = detect_sharp_edges(shape, tree, graph, c, result.spacing, params.sharp);
  stage(result.seconds.sharp);
  progress(0.9);

  std::vector<float> mean = detail::huge_page_vector(n, 0.0f), gaussian = detail::huge_page_vector(n, 0.0f);
  parallel_for(n, [&](std::size_t i) {
    mean[i] = 0.5f * (c.k1[i] + c.k2[i]);
    gaussian[i] = c.k1[i] * c.k2[i];
  });
  const std::array<std::span<const float>, 2> hk = {mean, gaussian};
  const std::vector<std::vector<float>> medians = median_filter(graph, hk, params.median_passes, result.sharp.sharp, c.fitted);
  const std::array<std::span<const float>, 2> hk_medians = {medians[0], medians[1]};
  std::vector<std::vector<float>> means = mean_filter(graph, hk_medians, params.mean_passes, result.sharp.sharp, c.fitted);
  result.mean_filtered = std::move(means[0]);
  result.gaussian_filtered = std::move(means[1]);

  if (points > 0.0 && c.radius > 0.0)
    result.curvature_noise = k_mean_curvature_noise * c.noise_sigma / (std::sqrt(points) * c.radius * c.radius);
  result.zero_band = params.zero_band * result.curvature_noise;

  result.hk_label = detail::huge_page_vector(n, static_cast<std::int32_t>(SurfaceType::flat));
  parallel_for(n, [&](std::size_t i) {
    if (c.fitted[i])
      result.hk_label[i] =
          static_cast<std::int32_t>(surface_type(result.mean_filtered[i], result.gaussian_filtered[i], result.zero_band));
  });
  for (std::int32_t label : result.hk_label) ++result.label_counts[static_cast<std::size_t>(label)];
  stage(result.seconds.labels);
  progress(1.0);
  return result;
}

std::array<std::uint8_t, 3> curvature_color(double mean, double range) {
  const double t = range > 0.0 ? std::clamp(mean / range, -1.0, 1.0) : 0.0;
  const auto level = [](double v) { return static_cast<std::uint8_t>(std::lround(255.0 * v)); };
  // White at zero, towards red (H < 0, convex) or blue (H > 0, concave).
  const double fade = 1.0 - std::abs(t);
  return t <= 0.0 ? std::array{level(1.0), level(fade), level(fade)} : std::array{level(fade), level(fade), level(1.0)};
}

void store_analysis(const AnalyzeResult& result, ScanContext& context) {
  const std::size_t n = context.size();
  AttributeSet& attributes = context.attributes();
  const CurvatureResult& c = result.curvature;
  const auto put = [&](std::string_view name, auto value) {
    Attribute& column = attributes.add(name, ScalarType::Float32, n);
    std::span<float> out = column.values<float>();
    parallel_for(n, [&](std::size_t i) { out[i] = value(i); });
  };
  put(prop::k_k1, [&](std::size_t i) { return c.k1[i]; });
  put(prop::k_k2, [&](std::size_t i) { return c.k2[i]; });
  put(prop::k_mean_curvature, [&](std::size_t i) { return 0.5f * (c.k1[i] + c.k2[i]); });
  put(prop::k_gaussian_curvature, [&](std::size_t i) { return c.k1[i] * c.k2[i]; });
  put(prop::k_noise_g0, [&](std::size_t i) { return c.noise_g0[i]; });
  put(prop::k_noise_g1, [&](std::size_t i) { return c.noise_g1[i]; });
  std::ranges::copy(result.sharp.sharp, attributes.add(prop::k_sharp, ScalarType::UInt8, n).values<std::uint8_t>().begin());
  std::ranges::copy(result.hk_label, attributes.add(prop::k_hk_label, ScalarType::Int32, n).values<std::int32_t>().begin());

  std::vector<double> magnitudes = detail::huge_page_vector(n, 0.0);
  std::size_t smooth = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (c.fitted[i] && !result.sharp.sharp[i]) magnitudes[smooth++] = std::abs(0.5 * (c.k1[i] + c.k2[i]));
  magnitudes.resize(smooth);
  const double range = percentile(std::move(magnitudes), k_color_percentile);
  std::span<std::uint8_t> red = attributes.add(prop::k_red, ScalarType::UInt8, n).values<std::uint8_t>();
  std::span<std::uint8_t> green = attributes.add(prop::k_green, ScalarType::UInt8, n).values<std::uint8_t>();
  std::span<std::uint8_t> blue = attributes.add(prop::k_blue, ScalarType::UInt8, n).values<std::uint8_t>();
  parallel_for(n, [&](std::size_t i) {
    const auto rgb = curvature_color(0.5 * (c.k1[i] + c.k2[i]), range);
    red[i] = rgb[0];
    green[i] = rgb[1];
    blue[i] = rgb[2];
  });
}

}  // namespace scanfit
