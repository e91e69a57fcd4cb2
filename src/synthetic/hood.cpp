// hood: one large smooth freeform sheet, multi-lobed and twisted, with two planar flanges turned down
// along two of its sides at sharp edges, in mm. Labels:
//   0 the sheet z = f(x, y) over x in [-600, 600], y in [-350, 350]:
//     f = 24 cos(2 pi x / 500) cos(2 pi y / 560) + 6e-5 x y (curvature radius 260 mm at least);
//     three lobes along x and two across, more than a spline of 8 x 8 spans holds at the noise
//   1 the flange y = -350 (normal -y), from z = -80 up to the sheet's edge
//   2 the flange x = 600 (normal +x), from z = -80 up to the sheet's edge
// Points even by area (default 200,000, spacing about 2.3 mm), noise sigma 0.05 mm along the normal.
// A region must end at the two sharp edges and nowhere on the sheet, whatever its size.

#include <cmath>
#include <numbers>

#include "synthetic/kinds.h"
#include "synthetic/sampling.h"

namespace scanfit::synthetic {
namespace {

constexpr double k_half_x = 600.0;
constexpr double k_half_y = 350.0;
constexpr double k_bottom = -80.0;
constexpr double k_lobe_height = 24.0;
constexpr double k_wave_x = 2.0 * std::numbers::pi / 500.0;
constexpr double k_wave_y = 2.0 * std::numbers::pi / 560.0;
constexpr double k_twist = 6e-5;

double height(double x, double y) {
  return k_lobe_height * std::cos(k_wave_x * x) * std::cos(k_wave_y * y) + k_twist * x * y;
}

Eigen::Vector2d gradient(double x, double y) {
  return {-k_lobe_height * k_wave_x * std::sin(k_wave_x * x) * std::cos(k_wave_y * y) + k_twist * y,
          -k_lobe_height * k_wave_y * std::cos(k_wave_x * x) * std::sin(k_wave_y * y) + k_twist * x};
}

// A flange: the plane through `origin` spanned by `along` and +z, trimmed above by the sheet.
Patch flange(const Eigen::Vector3d& origin, const Eigen::Vector3d& along, double length, const Eigen::Vector3d& normal,
             std::int32_t label) {
  const double top = k_lobe_height + k_twist * k_half_x * k_half_y - k_bottom;
  Patch patch(length, top, [=](double a, double b) {
    return SurfaceSample{origin + a * along + Eigen::Vector3d(0.0, 0.0, k_bottom + b), normal, label};
  });
  patch.inside = [=](double a, double b) {
    const Eigen::Vector3d p = origin + a * along;
    return k_bottom + b <= height(p.x(), p.y());
  };
  return patch;
}

}  // namespace

GenerateResult generate_hood(const GenerateParams& params) {
  require_cloud(params, "hood");
  Patch sheet(2.0 * k_half_x, 2.0 * k_half_y, [](double a, double b) {
    const double x = a - k_half_x, y = b - k_half_y;
    const Eigen::Vector2d g = gradient(x, y);
    return SurfaceSample{{x, y, height(x, y)}, Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized(), 0};
  });
  sheet.density = [](double a, double b) { return std::sqrt(1.0 + gradient(a - k_half_x, b - k_half_y).squaredNorm()); };
  // |f_x| < 0.33 and |f_y| < 0.31, so the density stays below 1.1.
  sheet.max_density = 1.1;
  const std::vector<Patch> patches{
      sheet, flange({-k_half_x, -k_half_y, 0.0}, Eigen::Vector3d::UnitX(), 2.0 * k_half_x, -Eigen::Vector3d::UnitY(), 1),
      flange({k_half_x, -k_half_y, 0.0}, Eigen::Vector3d::UnitY(), 2.0 * k_half_y, Eigen::Vector3d::UnitX(), 2)};
  double area = 0.0;
  for (const Patch& patch : patches) area += patch_area(patch);
  const double per_area = static_cast<double>(points_or(params, 200000)) / area;
  Random random(params.seed);
  std::vector<PatchSamples> pieces;
  pieces.reserve(patches.size());
  for (const Patch& patch : patches)
    pieces.push_back({&patch, sample_cloud(patch, per_area, params.sampling, 25.0 * std::numbers::pi / 180.0, random), {}});
  const ScanModel model{noise_or(params, 0.05), params.outliers, 5.0, {}};
  return assemble(pieces, model, random,
                  {"sheet z = 24 cos(2 pi x / 500) cos(2 pi y / 560) + 6e-5 x y, |x| <= 600, |y| <= 350",
                   "flange y = -350 (plane), z from -80 to the sheet", "flange x = 600 (plane), z from -80 to the sheet"});
}

}  // namespace scanfit::synthetic
