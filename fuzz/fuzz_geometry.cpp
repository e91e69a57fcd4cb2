// libFuzzer target for the stages (fuzz/README.md): the bytes choose a small adversarial shape
// (random points, duplicates, lines, planes, one or two points, curved patches, huge and tiny
// scales and offsets, NaN, infinite and zero normals, degenerate and non-manifold faces) and the
// stages' small parameters; smooth, analyze, segment, fit, stitch, reconstruct and render then run
// on it. InputError is accepted; any other exception, a crash, a sanitizer report, a hang or a
// broken output invariant (check() aborts) is a finding.

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/coordinates.h"
#include "io/faces.h"
#include "scanfit/analysis/analyze.h"
#include "scanfit/core/errors.h"
#include "scanfit/fitting/primitive_fit.h"
#include "scanfit/fitting/spline.h"
#include "scanfit/neighbors/scan_context.h"
#include "scanfit/reconstruction/reconstruct.h"
#include "scanfit/render/picture.h"
#include "scanfit/segmentation/segment.h"
#include "scanfit/smoothing/smooth.h"
#include "scanfit/stitching/stitch.h"

namespace scanfit::fuzz {
namespace {

// Keeps every case small, so that one runs in well under libFuzzer's -timeout.
constexpr std::size_t k_max_points = 400;
constexpr std::size_t k_max_faces = 800;

// The fuzz bytes as a stream of choices; zeros once they run out, so every input decodes.
class Bytes {
 public:
  explicit Bytes(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  std::uint8_t byte() { return at_ < bytes_.size() ? bytes_[at_++] : 0; }
  std::size_t below(std::size_t n) { return n == 0 ? 0 : (std::size_t{byte()} << 8 | byte()) % n; }
  bool flag() { return (byte() & 1) != 0; }
  //! In [-1, 1].
  double unit() { return static_cast<double>(std::uint16_t(byte() << 8 | byte())) / 32767.5 - 1.0; }
  Eigen::Vector3d vector() {
    const double x = unit(), y = unit(), z = unit();
    return {x, y, z};
  }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t at_ = 0;
};

[[noreturn]] void finding(const char* what) {
  std::fprintf(stderr, "fuzz_geometry: broken invariant: %s\n", what);
  std::abort();
}
void check(bool ok, const char* what) {
  if (!ok) finding(what);
}

struct Points {
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector3d> normals;  // exact normals of the generators (zero where none)
  std::vector<Triangle> grid_faces;      // triangulations of the generated grids
};

// A regular grid of `side` x `side` points of a height field or a parametric patch, triangulated.
template <class Surface>
void add_grid(Points& points, std::size_t side, const Surface& surface) {
  const auto first = static_cast<std::uint32_t>(points.positions.size());
  for (std::size_t i = 0; i < side; ++i)
    for (std::size_t j = 0; j < side; ++j) {
      const double u = side > 1 ? static_cast<double>(i) / static_cast<double>(side - 1) : 0.5;
      const double v = side > 1 ? static_cast<double>(j) / static_cast<double>(side - 1) : 0.5;
      const auto [p, n] = surface(u, v);
      points.positions.push_back(p);
      points.normals.push_back(n);
    }
  for (std::uint32_t i = 0; i + 1 < side; ++i)
    for (std::uint32_t j = 0; j + 1 < side; ++j) {
      const auto s = static_cast<std::uint32_t>(side);
      const std::uint32_t a = first + i * s + j, b = a + 1, c = a + s, d = c + 1;
      points.grid_faces.push_back({a, b, d});
      points.grid_faces.push_back({a, d, c});
    }
}

// One group of points from the generator the bytes choose.
void add_group(Points& points, Bytes& bytes) {
  const std::size_t room = k_max_points - points.positions.size();
  if (room == 0) return;
  const std::size_t count = std::min<std::size_t>(room, 1 + bytes.below(120));
  const std::size_t side = std::max<std::size_t>(2, static_cast<std::size_t>(std::sqrt(static_cast<double>(count))));
  const auto push = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
    points.positions.push_back(p);
    points.normals.push_back(n);
  };
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  switch (bytes.byte() % 12) {
    case 0:  // random points
      for (std::size_t i = 0; i < count; ++i) push(bytes.vector(), zero);
      break;
    case 1: {  // exact duplicates of one point, or of the points so far
      const Eigen::Vector3d p = bytes.vector();
      for (std::size_t i = 0; i < count; ++i)
        if (points.positions.empty() || bytes.flag()) {
          push(p, zero);
        } else {
          const std::size_t k = bytes.below(points.positions.size());
          push(points.positions[k], points.normals[k]);
        }
      break;
    }
    case 2: {  // near duplicates: within a millionth or a float ulp of one point
      const Eigen::Vector3d p = bytes.vector();
      const double jitter = bytes.flag() ? 1e-6 : 1e-7 * std::numeric_limits<float>::epsilon();
      for (std::size_t i = 0; i < count; ++i) push(p + jitter * bytes.vector(), zero);
      break;
    }
    case 3: {  // all on a line
      const Eigen::Vector3d a = bytes.vector(), d = bytes.vector();
      for (std::size_t i = 0; i < count; ++i)
        push(a + (bytes.flag() ? bytes.unit() : static_cast<double>(i) / count) * d, zero);
      break;
    }
    case 4: {  // a plane: random or a grid
      const Eigen::Vector3d a = bytes.vector(), u = bytes.vector(), v = bytes.vector();
      const Eigen::Vector3d n = u.cross(v).normalized();
      if (bytes.flag()) {
        for (std::size_t i = 0; i < count; ++i) push(a + bytes.unit() * u + bytes.unit() * v, n);
      } else {
        add_grid(points, std::min(side, 20UL), [&](double s, double t) { return std::pair{a + s * u + t * v, n}; });
      }
      break;
    }
    case 5:  // one point
      push(bytes.vector(), zero);
      break;
    case 6:  // two points
      push(bytes.vector(), zero);
      push(bytes.vector(), zero);
      break;
    case 7: {  // a quadric height field z = a x^2 + b xy + c y^2 over a grid, with noise
      const double a = bytes.unit(), b = bytes.unit(), c = bytes.unit(), noise = 1e-3 * (bytes.byte() % 4);
      add_grid(points, std::min(side, 20UL), [&](double s, double t) {
        const double x = 2 * s - 1, y = 2 * t - 1;
        const Eigen::Vector3d n = Eigen::Vector3d(-(2 * a * x + b * y), -(b * x + 2 * c * y), 1).normalized();
        return std::pair{Eigen::Vector3d(x, y, a * x * x + b * x * y + c * y * y + noise * bytes.unit()), n};
      });
      break;
    }
    case 8: {  // a sphere patch or a whole sphere
      const Eigen::Vector3d centre = bytes.vector();
      const double radius = 0.1 + std::abs(bytes.unit()), polar = bytes.flag() ? std::numbers::pi : 0.5;
      add_grid(points, std::min(side, 20UL), [&](double s, double t) {
        const double phi = 2 * std::numbers::pi * s, theta = polar * t;
        const Eigen::Vector3d n(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
        return std::pair{Eigen::Vector3d(centre + radius * n), n};
      });
      break;
    }
    case 9: {  // a cylinder
      const double radius = 0.1 + std::abs(bytes.unit()), length = 0.1 + std::abs(bytes.unit());
      add_grid(points, std::min(side, 20UL), [&](double s, double t) {
        const double phi = 1.5 * std::numbers::pi * s;
        const Eigen::Vector3d n(std::cos(phi), std::sin(phi), 0);
        return std::pair{Eigen::Vector3d(radius * n + Eigen::Vector3d(0, 0, length * t)), n};
      });
      break;
    }
    case 10: {  // two planes meeting at a sharp edge (a roof)
      const double slope = bytes.unit() * 3;
      add_grid(points, std::min(side, 20UL), [&](double s, double t) {
        const double x = 2 * s - 1;
        const Eigen::Vector3d n = Eigen::Vector3d(x < 0 ? slope : -slope, 0, 1).normalized();
        return std::pair{Eigen::Vector3d(x, t, slope * (1 - std::abs(x))), n};
      });
      break;
    }
    default: {  // a few far outliers
      const double far = std::pow(10.0, 1 + bytes.byte() % 8);
      for (std::size_t i = 0; i < std::min<std::size_t>(count, 4); ++i) push(far * bytes.vector(), zero);
      break;
    }
  }
}

// Scale and offset: ordinary, tiny (1e-12), huge (1e7 to 1e30), far from 0.
constexpr std::array<double, 8> k_scales{1.0, 1e-12, 1e-6, 1e3, 1e7, 1e15, 1e30, 0.0};
constexpr std::array<double, 6> k_offsets{0.0, 1e7, -1e12, 1e20, 1e30, 1e-9};

// Normals: none, the generators', random, or with NaN, infinite and zero ones mixed in.
void choose_normals(Shape& shape, const Points& points, Bytes& bytes) {
  const std::size_t mode = bytes.byte() % 6;
  if (mode == 0) return;
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  shape.normals.resize(shape.size());
  for (std::size_t i = 0; i < shape.size(); ++i) {
    Eigen::Vector3f n = points.normals[i].cast<float>();
    if (mode == 2 || n.isZero()) n = bytes.vector().normalized().cast<float>();
    if (mode >= 3 && bytes.byte() % 4 == 0) {
      const std::array<Eigen::Vector3f, 5> bad{Eigen::Vector3f(nan, nan, nan), Eigen::Vector3f(nan, 0, 1),
                                               Eigen::Vector3f(inf, 0, 0), Eigen::Vector3f::Zero(),
                                               Eigen::Vector3f(1e30f, 1e30f, 0)};
      n = bad[bytes.byte() % bad.size()];
    }
    if (mode == 5) n = Eigen::Vector3f::Zero();
    shape.normals[i] = n;
  }
}

// Faces: the grids' triangulations and faces from the bytes (repeated, out-of-range and collinear
// indices, fans of three or more faces on one edge), through the readers' FaceBuilder, which drops
// degenerate polygons and names the bad ones. False when it rejects the shape, as a reader would.
bool choose_faces(Shape& shape, const Points& points, Bytes& bytes) {
  const std::size_t mode = bytes.byte() % 4;
  if (mode == 0 || shape.size() == 0) return true;
  std::vector<std::vector<std::int64_t>> polygons;
  if (mode != 2)
    for (const Triangle& t : points.grid_faces) polygons.push_back({t[0], t[1], t[2]});
  if (mode >= 2) {
    const std::size_t extra = bytes.below(64);
    const auto n = static_cast<std::int64_t>(shape.size());
    for (std::size_t f = 0; f < extra; ++f) {
      const std::size_t corners = 3 + bytes.byte() % 3;
      std::vector<std::int64_t> polygon;
      for (std::size_t c = 0; c < corners; ++c) polygon.push_back(static_cast<std::int64_t>(bytes.below(n + 2)) - 1);
      polygons.push_back(std::move(polygon));
    }
    // A non-manifold fan: three or more faces on the edge of the first two vertices.
    if (n >= 5 && bytes.flag())
      for (std::int64_t k = 2; k < std::min<std::int64_t>(n, 6); ++k) polygons.push_back({0, 1, k});
  }
  ReadInfo info;
  io::FaceBuilder builder(shape.triangles, info);
  for (const auto& polygon : polygons) {
    if (shape.triangles.size() >= k_max_faces) break;
    if (!builder.add(polygon, shape.size()).empty()) return false;
  }
  return true;
}

std::optional<Shape> decode_shape(Bytes& bytes) {
  Points points;
  const std::size_t groups = 1 + bytes.byte() % 4;
  for (std::size_t g = 0; g < groups; ++g) add_group(points, bytes);
  const double scale = k_scales[bytes.byte() % k_scales.size()];
  const double offset = k_offsets[bytes.byte() % k_offsets.size()];
  Shape shape;
  shape.input_coordinates.reserve(points.positions.size());
  for (const Eigen::Vector3d& p : points.positions) {
    const Eigen::Vector3d q = scale * p + Eigen::Vector3d::Constant(offset);
    // Readers reject coordinates beyond float or double: so does the decoder.
    if (!q.allFinite() || q.cwiseAbs().maxCoeff() > 1e30) return std::nullopt;
    shape.input_coordinates.push_back(q);
  }
  io::place_coordinates(shape, io::CoordinateStorage::Double, "fuzz");
  for (const Eigen::Vector3f& p : shape.positions)
    if (!p.allFinite()) return std::nullopt;
  choose_normals(shape, points, bytes);
  if (!choose_faces(shape, points, bytes)) return std::nullopt;
  return shape;
}

// FUZZ_GEOMETRY_VERBOSE=1 with one input: what it decoded to and how long each stage took (for
// turning a finding into a test).
bool verbose() {
  static const bool on = std::getenv("FUZZ_GEOMETRY_VERBOSE") != nullptr;
  return on;
}

// Prints the time since the last call and `what` comes next, when verbose.
void lap(const char* what) {
  static auto last = std::chrono::steady_clock::now();
  const auto now = std::chrono::steady_clock::now();
  if (verbose()) std::fprintf(stderr, "%.3f s; %s\n", std::chrono::duration<double>(now - last).count(), what);
  last = now;
}

void describe(const Shape& shape) {
  std::fprintf(stderr, "shape: %zu points, %zu faces, %s normals, origin (%g, %g, %g)\n", shape.size(),
               shape.triangles.size(), shape.has_normals() ? "with" : "no", shape.origin.x(), shape.origin.y(),
               shape.origin.z());
  for (std::size_t i = 0; i < shape.size(); ++i)
    std::fprintf(stderr, "  v %.9g %.9g %.9g%s\n", shape.positions[i].x(), shape.positions[i].y(), shape.positions[i].z(),
                 shape.has_normals() ? (" n " + std::to_string(shape.normals[i].x()) + " " +
                                        std::to_string(shape.normals[i].y()) + " " + std::to_string(shape.normals[i].z()))
                                           .c_str()
                                     : "");
  for (const Triangle& t : shape.triangles) std::fprintf(stderr, "  f %u %u %u\n", t[0], t[1], t[2]);
}

bool all_finite(std::span<const Eigen::Vector3f> values) {
  return std::all_of(values.begin(), values.end(), [](const Eigen::Vector3f& v) { return v.allFinite(); });
}

void check_mesh(const Shape& mesh, const char* stage) {
  const std::size_t n = mesh.size();
  check(mesh.normals.empty() || mesh.normals.size() == n, stage);
  check(all_finite(mesh.positions), stage);
  for (const Triangle& t : mesh.triangles)
    check(t[0] < n && t[1] < n && t[2] < n && t[0] != t[1] && t[1] != t[2] && t[0] != t[2], stage);
}

// Every point's region is -1 or the region of one of the model's surfaces (segment(): id = region).
void check_model(const SurfaceModel& model, std::size_t n, const char* stage) {
  check(model.region.size() == n, stage);
  std::vector<bool> has_surface;
  for (const SurfaceEntry& entry : model.surfaces) {
    check(entry.region >= 0 && entry.region < static_cast<std::int64_t>(n), stage);
    has_surface.resize(std::max<std::size_t>(has_surface.size(), entry.region + 1));
    has_surface[entry.region] = true;
  }
  for (const std::int32_t r : model.region)
    check(r == -1 || (r >= 0 && static_cast<std::size_t>(r) < has_surface.size() && has_surface[r]), stage);
}

void render_small(const Shape& shape, RenderMode mode, Bytes& bytes) {
  if (shape.size() == 0) return;
  RenderParams params{
      .mode = mode, .width = 48 + static_cast<int>(bytes.byte() % 32), .height = 40, .legend = bytes.flag()};
  lap("render");
  const RenderResult result = render(shape, params);
  check(result.image.width == params.width && result.image.height == params.height &&
            result.image.rgb.size() == static_cast<std::size_t>(params.width) * params.height * 3,
        "render: image size");
}

void run_stages(Shape input, Bytes& bytes) {
  const std::size_t n = input.size();
  const ContextParams context_params{.cloud_k = 1 + bytes.below(16), .spatial_order = bytes.flag()};
  ScanContext context(std::move(input), context_params);
  const std::size_t m = context.size();
  check(m <= n, "context: more points than the input");

  if (bytes.flag()) render_small(context.shape(), RenderMode::Shaded, bytes);

  SmoothParams smooth_params{.order = 1 + bytes.byte() % 4, .iterations = bytes.byte() % 3};
  if (bytes.flag()) smooth_params.tolerance = context.spacing() * 0.5;
  if (bytes.flag()) smooth_params.angle = 0.05 + bytes.byte() % 8 * 0.1;
  lap("smooth");
  SmoothResult smoothed = smooth(context, smooth_params);
  check(smoothed.positions.size() == m && smoothed.normals.size() == m && smoothed.displacement.size() == m,
        "smooth: sizes");
  check(all_finite(smoothed.positions), "smooth: non-finite position");
  check(std::isfinite(smoothed.max_displacement), "smooth: non-finite displacement");
  if (std::isfinite(smooth_params.tolerance))
    for (std::size_t i = 0; i < m; ++i) {
      const Eigen::Vector3f& before = context.positions()[i];
      const double slack = 1e-5 * before.cast<double>().norm() + 1e-30;
      check((smoothed.positions[i] - before).cast<double>().norm() <= smooth_params.tolerance * (1 + 1e-5) + slack,
            "smooth: moved beyond the tolerance");
    }
  context.move_points(std::move(smoothed.positions), std::move(smoothed.normals), NormalSource::Smoothing);

  AnalyzeParams analyze_params;
  analyze_params.curvature.order = 2 + bytes.byte() % 3;
  analyze_params.median_passes = bytes.byte() % 2;
  analyze_params.mean_passes = bytes.byte() % 3;
  lap("analyze");
  const AnalyzeResult analysis = analyze(context, analyze_params);
  check(analysis.hk_label.size() == m && analysis.normals.size() == m, "analyze: sizes");
  std::size_t labelled = 0;
  for (const std::size_t count : analysis.label_counts) labelled += count;
  check(labelled == m, "analyze: label counts");
  for (const std::int32_t label : analysis.hk_label) check(label >= 0 && label < 8, "analyze: hk_label out of range");
  store_analysis(analysis, context);
  if (bytes.flag()) render_small(context.shape(), RenderMode::Curvature, bytes);

  SegmentationParams segment_params;
  segment_params.method = static_cast<SegmentMethod>(bytes.byte() % 3);
  segment_params.points.min_region = 4 + bytes.byte() % 32;
  segment_params.points.max_iterations = 1 + bytes.byte() % 5;
  segment_params.mesh.min_seed = 16 + bytes.byte() % 16;
  segment_params.mesh.min_region = 16 + bytes.byte() % 32;
  segment_params.mesh.max_iterations = 1 + bytes.byte() % 5;
  lap("segment");
  Segmentation segmentation = segment(context, segment_params, &analysis);
  check_model(segmentation.model, m, "segment: regions");
  store_regions(context.attributes(), segmentation.model.region);
  if (bytes.flag()) render_small(context.shape(), RenderMode::Regions, bytes);

  StitchParams stitch_params{.max_rounds = 1 + bytes.byte() % 4};
  lap("stitch");
  const StitchResult stitched = stitch(context, segmentation.model, stitch_params);
  check(stitched.taken_by.size() == m && stitched.points_added.size() == segmentation.model.surfaces.size(),
        "stitch: sizes");
  for (const std::int32_t s : stitched.taken_by)
    check(s >= -1 && s < static_cast<std::int64_t>(segmentation.model.surfaces.size()), "stitch: taken_by");
  check_model(segmentation.model, m, "stitch: regions");

  // The default lattice (cells of 1.5 spacings), coarser ones, or a coarse fixed depth. Not a finer
  // lattice: each lattice site then looks (2 reach + 1)^3 sites around it, and on a sparse cloud each
  // point has lattice blocks of its own: 30 s for 100 points under ASan at 1/15 spacing cells, 3.5 s
  // for 200 at 0.6 spacings (fuzz/README.md).
  constexpr std::array<double, 4> k_cell_spacings{1.5, 2.0, 4.0, 20.0};
  ReconstructParams reconstruct_params{.depth = bytes.flag() ? 1 + static_cast<int>(bytes.byte() % 3) : 0,
                                       .cell_spacings = k_cell_spacings[bytes.byte() % k_cell_spacings.size()],
                                       .min_support = 8 + bytes.below(16)};
  const bool with_model = bytes.flag() && !segmentation.model.surfaces.empty();
  if (verbose())
    std::fprintf(stderr, "reconstruct: depth %d, min_support %zu, model %d\n", reconstruct_params.depth,
                 reconstruct_params.min_support, with_model ? 1 : 0);
  lap("reconstruct");
  const ReconstructResult reconstructed =
      reconstruct(context, with_model ? &segmentation.model : nullptr, reconstruct_params);
  lap("checks");
  check_mesh(reconstructed.mesh, "reconstruct: mesh");
  if (reconstructed.mesh.is_mesh() && bytes.flag()) render_small(reconstructed.mesh, RenderMode::Reflection, bytes);
}

// The fits on their own: every kind, and the spline, on the decoded points (at most 200).
void run_fits(const Shape& shape, Bytes& bytes) {
  std::vector<Eigen::Vector3d> points, normals;
  for (std::size_t i = 0; i < std::min<std::size_t>(shape.size(), 200); ++i) {
    points.emplace_back(shape.positions[i].cast<double>());
    if (shape.has_normals()) normals.emplace_back(shape.normals[i].cast<double>());
  }
  const FitParams params{.max_iterations = 5 + bytes.byte() % 30, .spline_max_spans = 1 + bytes.byte() % 3};
  const auto kind = static_cast<SurfaceKind>(bytes.byte() % 6);
  lap("fit_surface");
  const FitResult fit = fit_surface(kind, points, normals, params);
  if (fit.ok) check(std::isfinite(fit.rms) && std::isfinite(fit.max_error), "fit_surface: non-finite figures");
  if (bytes.flag()) {
    const std::array<SurfaceKind, 4> kinds{SurfaceKind::Plane, SurfaceKind::Sphere, SurfaceKind::Cylinder,
                                           SurfaceKind::Cone};
    lap("fit_simplest");
    const FitResult simplest = fit_simplest(points, normals, kinds, 0.0, params);
    if (simplest.ok) check(std::isfinite(simplest.rms), "fit_simplest: non-finite rms");
  }
  if (bytes.flag()) {
    lap("fit_spline");
    const SplineFit spline = fit_spline(points, {.max_spans = 1 + bytes.byte() % 3});
    if (spline.ok) check(std::isfinite(spline.rms) && spline.parameters.size() == points.size(), "fit_spline");
  }
}

}  // namespace
}  // namespace scanfit::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace scanfit;
  fuzz::Bytes bytes({data, size});
  std::optional<Shape> shape = fuzz::decode_shape(bytes);
  if (!shape) return 0;
  if (fuzz::verbose()) fuzz::describe(*shape);
  try {
    fuzz::run_fits(*shape, bytes);
  } catch (const InputError&) {
    // A parameter or input the fits cannot take, named: expected.
  }
  try {
    fuzz::run_stages(std::move(*shape), bytes);
  } catch (const InputError&) {
    // Input a stage cannot process, named: expected. Anything else escapes and is a finding.
  }
  fuzz::lap("done");
  return 0;
}
