// The library's stages as Python functions: keyword arguments named as the CLI's flags, results with
// the keys of the CLI's reports (report/report.h builds both), arrays that own the library's output.

#include <algorithm>
#include <chrono>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <variant>

#include "bindings.h"
#include "convert.h"
#include "scanfit/analysis/analyze.h"
#include "scanfit/core/errors.h"
#include "scanfit/core/length.h"
#include "scanfit/core/parallel.h"
#include "scanfit/export/cad_model.h"
#include "scanfit/fitting/surface_json.h"
#include "scanfit/geometry/property_names.h"
#include "scanfit/io/read.h"
#include "scanfit/io/write.h"
#include "scanfit/neighbors/scan_context.h"
#include "scanfit/neighbors/spacing.h"
#include "scanfit/render/image.h"
#include "scanfit/report/report.h"
#include "scanfit/synthetic/score.h"

namespace scanfit::python {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double k_degree = std::numbers::pi / 180.0;

// What every report has besides the stage's keys (CLI.md), but peak_rss_bytes: that is the process's.
nlohmann::json common_keys(const char* command, const Shape& shape, double spacing, Clock::time_point start) {
  return {{"command", command},
          {"input", {{"points", shape.size()}, {"faces", shape.triangles.size()}}},
          {"spacing", spacing},
          {"seconds", std::chrono::duration<double>(Clock::now() - start).count()},
          {"threads", ThreadLimit::current()}};
}

// A length keyword: None, a number (model units) or a string like "3x" (mean spacings, measured
// only then).
double length_of(const py::object& value, ScanContext& context, double if_none, const std::string& what) {
  if (value.is_none()) return if_none;
  if (!py::isinstance<py::str>(value)) return value.cast<double>();
  Length length;
  try {
    length = parse_length(value.cast<std::string>());
  } catch (const InputError& e) {
    throw InputError(what + ": " + e.what());
  }
  return length.relative ? length.resolve(context.spacing()) : length.value;
}

double degrees_or(const py::object& value, double if_none) {
  return value.is_none() ? if_none : value.cast<double>() * k_degree;
}

const Scan* scan_object(const py::object& scan) { return py::isinstance<Scan>(scan) ? &scan.cast<const Scan&>() : nullptr; }

// The input's points as the array the library read them from (a Scan's own, or the one converted
// from a bare array), for results that keep them.
py::array input_points(const py::object& scan) {
  const Scan* held = scan_object(scan);
  return held ? held->points : float_rows(scan, "points");
}

// A result's scan: `points` and `normals` with the input's faces and attributes (the same arrays),
// and `added` over them.
Scan scan_like(const py::object& input, py::array points, py::object normals, const py::dict& added) {
  const Scan* held = scan_object(input);
  py::dict attributes = held ? py::dict(held->attributes) : py::dict();
  for (const auto& [name, values] : added) attributes[name] = values;
  return Scan{std::move(points), std::move(normals), held ? held->faces : py::object(py::none()), attributes};
}

// The region ids of a stage that needs a segmentation: `region`, else the scan's `region` attribute,
// else its ground-truth `label` (as `scanfit fit` and `stitch` read a file).
std::vector<std::int32_t> segments_of(const py::object& scan, const py::object& region, std::size_t n, const char* stage) {
  if (!region.is_none()) return int_ids(region, n, std::string(stage) + ": region");
  if (const Scan* held = scan_object(scan))
    for (const char* name : {"region", "label"})
      if (held->attributes.contains(name)) return int_ids(held->attributes[name], n, std::string(stage) + ": " + name);
  throw InputError(std::string(stage) + ": no region ids: give region=, or a Scan with a `region` (or `label`) attribute");
}

// A surface model's surfaces and thresholds: surfaces.json's document (as segment() and fit()
// return it in `model`), its `surfaces` list, or the path of a surfaces.json file.
// In the local frame of the scan of Shape::origin `origin` (given in the file's frame).
SurfaceModel surface_model_of(const py::object& surfaces, const Eigen::Vector3d& origin) {
  if (py::isinstance<py::str>(surfaces) || py::hasattr(surfaces, "__fspath__"))
    return read_surface_model_json(py::module_::import("os").attr("fspath")(surfaces).cast<std::string>(), origin);
  nlohmann::json document = to_json(surfaces);
  if (document.is_array()) document = {{"surfaces", std::move(document)}};
  if (!document.is_object() || !document.contains("surfaces") || !document["surfaces"].is_array())
    throw InputError("surfaces: expected surfaces.json's document, its `surfaces` list, or a path");
  return surface_model_from_json(document, "surfaces", origin);
}

std::vector<SurfaceEntry> surfaces_of(const py::object& surfaces, const Eigen::Vector3d& origin) {
  return surface_model_of(surfaces, origin).surfaces;
}

// In the file's frame, like surfaces.json.
py::object model_dict(const SurfaceModel& model, const Eigen::Vector3d& origin) {
  return to_python(surface_model_json(model, origin));
}

// ---- stages ----

// A stage's per-point results, made over the context's points (in its spatial order), at the
// input's points in the input's order.
Shape in_input_order(const ScanContext& context, Shape results) {
  results.origin = context.shape().origin;
  return context.at_input_points(results);
}

py::object read_scan(const py::object& path) {
  const std::string file = py::str(path);
  Shape shape;
  {
    py::gil_scoped_release released;
    shape = read_shape(file).shape;
  }
  return py::cast(scan_of(std::move(shape)));
}

void write_scan(const py::object& scan, const py::object& path, bool ascii) {
  const Shape shape = shape_of(scan, true);
  const std::string file = py::str(path);
  py::gil_scoped_release released;
  write_shape(shape, file, {.ascii = ascii});
}

py::object generate_scan(const std::string& kind, std::size_t n, const py::object& noise, double outliers,
                         std::uint64_t seed, bool mesh, const std::string& sampling, bool shuffle, std::size_t threads) {
  const ThreadLimit limit(threads);
  const auto start = Clock::now();
  GenerateParams params{.points = n,
                        .noise = noise.is_none() ? -1.0 : noise.cast<double>(),
                        .outliers = outliers,
                        .seed = seed,
                        .mesh = mesh,
                        .sampling = parse_sampling(sampling),
                        .shuffle = shuffle};
  GenerateResult result;
  double spacing = 0.0;
  {
    py::gil_scoped_release released;
    result = generate(kind, params);
    spacing = mean_spacing(result.scan);
  }
  nlohmann::json report = generate_report(kind, result);
  report.update(common_keys("generate", result.scan, spacing, start));
  return make_result(
      "GenerateResult", report,
      {{"scan", py::cast(scan_of(std::move(result.scan)))}, {"truth", py::cast(scan_of(std::move(result.truth)))}});
}

py::object smooth_scan(const py::object& scan, const py::object& width, int order, const py::object& angle, int iterations,
                       const py::object& tolerance, std::size_t threads) {
  const ThreadLimit limit(threads);
  const auto start = Clock::now();
  // The kd-tree a cloud's graph comes from is not needed after it.
  ScanContext context(shape_of(scan, false), {.keep_kd_tree = false, .spatial_order = true});
  SmoothParams params;
  params.width = length_of(width, context, 0.0, "smooth: width");
  params.order = order;
  params.angle = degrees_or(angle, 0.0);
  params.iterations = iterations;
  params.tolerance = length_of(tolerance, context, std::numeric_limits<double>::infinity(), "smooth: tolerance");
  SmoothResult result;
  {
    py::gil_scoped_release released;
    result = smooth(context, params);
    context.spacing();
  }
  nlohmann::json report = smooth_report(result, params, context.spacing());
  report.update(common_keys("smooth", context.shape(), context.spacing(), start));
  Shape smoothed;
  smoothed.positions = std::move(result.positions);
  smoothed.normals = std::move(result.normals);
  std::ranges::copy(
      result.displacement,
      smoothed.attributes.add(prop::k_displacement, ScalarType::Float32, context.size()).values<float>().begin());
  smoothed = in_input_order(context, std::move(smoothed));
  const std::span<const float> moved = smoothed.attributes.find(prop::k_displacement)->values<float>();
  py::array points = owning_array(std::move(smoothed.positions)), normals = owning_array(std::move(smoothed.normals)),
            displacement = owning_array(std::vector<float>(moved.begin(), moved.end()));
  py::dict added;
  added["displacement"] = displacement;
  return make_result("SmoothResult", report,
                     {{"points", points},
                      {"normals", normals},
                      {"displacement", displacement},
                      {"scan", py::cast(scan_like(scan, points, normals, added))}});
}

py::object analyze_scan(const py::object& scan, const py::object& radius, double percentile, double sharp_factor,
                        double sharp_width, int median_passes, int mean_passes, double zero_band, std::size_t threads) {
  const ThreadLimit limit(threads);
  const auto start = Clock::now();
  ScanContext context(shape_of(scan, false), {.spatial_order = true});
  AnalyzeParams params;
  params.curvature.radius = length_of(radius, context, 0.0, "analyze: radius");
  params.percentile = percentile;
  params.sharp.factor = sharp_factor;
  params.sharp.width = sharp_width;
  params.median_passes = median_passes;
  params.mean_passes = mean_passes;
  params.zero_band = zero_band;
  AnalyzeResult result;
  {
    py::gil_scoped_release released;
    result = analyze(context, params);
    store_analysis(result, context);
  }
  nlohmann::json report = analyze_report(result, params, context.spacing());
  report.update(common_keys("analyze", context.shape(), context.spacing(), start));
  Shape analyzed;
  analyzed.positions.assign(context.positions().begin(), context.positions().end());
  analyzed.normals = std::move(result.normals);
  analyzed.attributes = std::move(context.attributes());
  analyzed = in_input_order(context, std::move(analyzed));
  py::array normals = owning_array(std::move(analyzed.normals));
  const py::dict added = attribute_arrays(std::move(analyzed.attributes));
  std::vector<std::pair<const char*, py::object>> extras{{"normals", normals}};
  for (const auto& [name, values] : added)
    extras.emplace_back(PyUnicode_AsUTF8(name.ptr()), py::reinterpret_borrow<py::object>(values));
  extras.emplace_back("scan", py::cast(scan_like(scan, input_points(scan), normals, added)));
  return make_result("AnalyzeResult", report, extras);
}

py::object segment_scan(const py::object& scan, const std::string& method, const py::object& tolerance,
                        const py::object& angle, std::size_t k, bool project, std::size_t threads) {
  const ThreadLimit limit(threads);
  const auto start = Clock::now();
  // The point method frees the kd-tree after its features: growth's arrays take its place.
  ScanContext context(shape_of(scan, false), {.keep_kd_tree = false, .spatial_order = true});
  SegmentationParams params;
  if (method == "mesh")
    params.method = SegmentMethod::Mesh;
  else if (method == "points")
    params.method = SegmentMethod::Points;
  else if (method != "auto")
    throw InputError("segment: method must be auto, points or mesh, not '" + method + "'");
  params.points.k = k;
  params.angle = degrees_or(angle, 0.0);
  params.distance = length_of(tolerance, context, 0.0, "segment: tolerance");
  const bool mesh = params.method == SegmentMethod::Mesh || (params.method == SegmentMethod::Auto && context.is_mesh());
  nlohmann::json report = nlohmann::json::object();
  Segmentation segmentation;
  {
    py::gil_scoped_release released;
    // The mesh method grows from the analysis of the scan as it is, as `scanfit segment` does.
    std::unique_ptr<AnalyzeResult> analysis;
    if (mesh && context.is_mesh()) {
      analysis = std::make_unique<AnalyzeResult>(analyze(context));
      report = segment_analysis_report(*analysis);
    }
    segmentation = segment(context, params, analysis.get());
  }
  report.update(segment_report(segmentation));
  report.update(common_keys("segment", context.shape(), context.spacing(), start));
  std::vector<std::pair<const char*, py::object>> extras{{"model", model_dict(segmentation.model, context.shape().origin)}};
  Shape segmented;
  segmented.positions.assign(context.positions().begin(), context.positions().end());
  if (project) {
    const auto* mesh_details = std::get_if<MeshSegmentResult>(&segmentation.details);
    project_to_model(
        segmentation.model,
        mesh_details ? std::span<const Eigen::Vector2f>(mesh_details->foot) : std::span<const Eigen::Vector2f>(),
        segmented.positions, {});
  }
  store_regions(segmented.attributes, segmentation.model.region);
  segmented = in_input_order(context, std::move(segmented));
  if (project) extras.emplace_back("projected", owning_array(std::move(segmented.positions)));
  const py::dict added = attribute_arrays(std::move(segmented.attributes));
  extras.emplace_back("region", added["region"]);
  const Scan* held = scan_object(scan);
  extras.emplace_back("scan",
                      py::cast(scan_like(scan, input_points(scan), held ? held->normals : py::object(py::none()), added)));
  return make_result("SegmentResult", report, extras);
}

py::object fit_scan(const py::object& scan, const py::object& region, const py::object& types, const py::object& tolerance,
                    std::size_t threads) {
  const ThreadLimit limit(threads);
  const auto start = Clock::now();
  const std::string list =
      py::isinstance<py::str>(types) ? types.cast<std::string>() : py::str(",").attr("join")(types).cast<std::string>();
  std::vector<SurfaceKind> kinds;
  try {
    kinds = parse_surface_kinds(list);
  } catch (const InputError& e) {
    throw InputError(std::string("fit: types: ") + e.what());
  }
  ScanContext context(shape_of(scan, false));
  std::vector<std::int32_t> segments = segments_of(scan, region, context.size(), "fit");
  const double limit_rms = length_of(tolerance, context, 0.0, "fit: tolerance");
  SurfaceModel model;
  {
    py::gil_scoped_release released;
    model = fit_regions(context.positions(), context.shape().normals, std::move(segments), kinds, limit_rms);
    context.spacing();
  }
  nlohmann::json report = fit_report(model, limit_rms);
  report.update(common_keys("fit", context.shape(), context.spacing(), start));
  return make_result("FitResult", report, {{"model", model_dict(model, context.shape().origin)}});
}

py::object stitch_scan(const py::object& scan, const py::object& surfaces, const py::object& region, double xi,
                       int max_rounds, const py::object& gap_tolerance, std::size_t threads) {
  const ThreadLimit limit(threads);
  const auto start = Clock::now();
  ScanContext context(shape_of(scan, false));
  SurfaceModel model = surface_model_of(surfaces, context.shape().origin);  // with its G1 threshold, as the CLI's
  model.region = segments_of(scan, region, context.size(), "stitch");
  StitchParams params;
  params.xi = xi;
  params.max_rounds = max_rounds;
  params.gap_tolerance = length_of(gap_tolerance, context, 0.0, "stitch: gap_tolerance");
  StitchResult result;
  {
    py::gil_scoped_release released;
    result = stitch(context, model, params);
  }
  nlohmann::json report = stitch_report(model, result, params);
  report.update(common_keys("stitch", context.shape(), context.spacing(), start));
  AttributeSet stored;
  store_stitched(stored, model, result);
  store_seam_continuity(stored, seam_continuity(context, model, params.boundary_radius));
  const py::dict added = attribute_arrays(std::move(stored));
  return make_result("StitchResult", report,
                     {{"model", model_dict(model, context.shape().origin)},
                      {"stitched", added["stitched"]},
                      {"seam_gap", added["seam_gap"]},
                      {"seam_angle", added["seam_angle"]}});
}

py::object reconstruct_scan(const py::object& scan, const py::object& surfaces, const py::object& region,
                            const py::object& tolerance, int depth, double crease_angle, double max_gap,
                            std::size_t threads) {
  const ThreadLimit limit(threads);
  const auto start = Clock::now();
  ScanContext context(shape_of(scan, false), {.keep_graph = false});
  std::optional<SurfaceModel> model;
  if (!surfaces.is_none()) {
    model.emplace();
    model->surfaces = surfaces_of(surfaces, context.shape().origin);
    model->region = segments_of(scan, region, context.size(), "reconstruct");
  }
  ReconstructParams params;
  params.tolerance = length_of(tolerance, context, 0.0, "reconstruct: tolerance");
  params.depth = depth;
  params.crease_angle = crease_angle * k_degree;
  params.max_gap = max_gap;
  ReconstructResult result;
  {
    py::gil_scoped_release released;
    result = reconstruct(context, model ? &*model : nullptr, params);
  }
  nlohmann::json report = reconstruct_report(result);
  report.update(common_keys("reconstruct", context.shape(), context.spacing(), start));
  return make_result("ReconstructResult", report, {{"mesh", py::cast(scan_of(std::move(result.mesh)))}});
}

py::object export_scan(const py::object& scan, const py::object& surfaces, const py::object& output,
                       const py::object& region, const std::string& units, const py::object& tolerance, double cell,
                       std::size_t threads) {
  const ThreadLimit limit(threads);
  const auto start = Clock::now();
  ScanContext context(shape_of(scan, false));
  SurfaceModel model;
  model.surfaces = surfaces_of(surfaces, context.shape().origin);
  if (model.surfaces.empty()) throw InputError("export: no surfaces");
  model.region = segments_of(scan, region, context.size(), "export");
  for (const SurfaceEntry& entry : model.surfaces) model.distance = std::max(model.distance, entry.tolerance);
  const CadParams params{.tolerance = length_of(tolerance, context, 0.0, "export: tolerance"), .cell_spacings = cell};
  const std::string file = py::module_::import("os").attr("fspath")(output).cast<std::string>();
  Shape mesh;
  nlohmann::json report;
  {
    py::gil_scoped_release released;
    const CadModel cad = build_cad_model(context, model, params);
    write_cad(cad, file, units);
    report = export_report(cad.summary());
    Tessellation tessellation = tessellate(cad);
    mesh = std::move(tessellation.mesh);
    report["unmeshed_regions"] = tessellation.unmeshed_regions;
  }
  report["file"] = file;
  report.update(common_keys("export", context.shape(), context.spacing(), start));
  return make_result("ExportResult", report, {{"mesh", py::cast(scan_of(std::move(mesh)))}});
}

py::object render_scan(const py::object& scan, const py::object& output, const py::object& mode, const py::object& scalar,
                       const std::string& curvature, const std::string& view, int width, int height,
                       const py::object& stripe_direction, double stripe_spacing, double range, const py::object& tolerance,
                       const py::object& splat_radius, bool no_legend, std::size_t threads) {
  const ThreadLimit limit(threads);
  const auto start = Clock::now();
  RenderParams params;
  params.scalar = scalar.is_none() ? std::string() : scalar.cast<std::string>();
  params.mode = !mode.is_none()         ? render_mode(mode.cast<std::string>())
                : params.scalar.empty() ? RenderMode::Shaded
                                        : RenderMode::Scalar;
  if (params.mode == RenderMode::Scalar && params.scalar.empty())
    throw InputError("render: mode 'scalar' needs scalar=NAME");
  params.curvature = curvature_kind(curvature);
  params.width = width;
  params.height = height;
  params.range = range;
  params.legend = !no_legend;
  params.lights.spacing = stripe_spacing * k_degree;
  params.eye = view_direction(view);
  if (!stripe_direction.is_none()) params.lights.direction = view_direction(stripe_direction.cast<std::string>());
  ScanContext context(shape_of(scan, true));
  params.tolerance = length_of(tolerance, context, 0.0, "render: tolerance");
  params.splat_radius = length_of(splat_radius, context, 0.0, "render: splat_radius");
  RenderResult result;
  {
    py::gil_scoped_release released;
    params.spacing = context.spacing();
    result = render(context.shape(), params);
  }
  nlohmann::json report = picture_report(result, params);
  if (!output.is_none()) {
    const std::string path = py::str(output);
    write_png(result.image, path);
    report["file"] = path;
  }
  report.update(common_keys("render", context.shape(), context.spacing(), start));
  const int rows = result.image.height, columns = result.image.width;
  py::array image = owning_array(std::move(result.image.rgb)).attr("reshape")(rows, columns, 3);
  return make_result("RenderResult", report, {{"image", image}});
}

// ---- scores against ground truth ----

std::vector<std::uint8_t> mask_of(const py::object& mask, std::size_t n) {
  if (mask.is_none()) return {};
  const py::array selected = py::array::ensure(mask);
  if (!selected || selected.ndim() != 1 || static_cast<std::size_t>(selected.shape(0)) != n)
    throw InputError("mask: expected " + std::to_string(n) + " booleans, one per point");
  const auto bytes =
      py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>::ensure(selected.attr("astype")("bool"));
  return std::vector<std::uint8_t>(bytes.data(), bytes.data() + n);
}

py::object stats_result(const DistanceStats& stats) {
  return make_result("DistanceStats", {{"rms", stats.rms}, {"max", stats.max}, {"mean", stats.mean}});
}

py::object distance_to_truth_of(const py::object& points, const py::object& truth, const py::object& mask) {
  const Shape measured = shape_of(points, false);
  Shape true_shape = shape_of(truth, false);
  true_shape.set_origin(measured.origin);  // scans read from two files may have two origins
  const std::vector<std::uint8_t> selected = mask_of(mask, measured.size());
  DistanceStats stats;
  {
    py::gil_scoped_release released;
    stats = distance_to_truth(measured.positions, true_shape, selected);
  }
  return stats_result(stats);
}

py::object normal_angle_error_of(const py::object& normals, const py::object& truth, bool unoriented,
                                 const py::object& mask) {
  const py::array measured = float_rows(normals, "normals"), true_normals = float_rows(truth, "truth");
  if (measured.shape(0) != true_normals.shape(0))
    throw InputError("normal_angle_error: normals and truth differ in length");
  const std::span<const Eigen::Vector3f> a(static_cast<const Eigen::Vector3f*>(measured.data()), measured.shape(0));
  const std::span<const Eigen::Vector3f> b(static_cast<const Eigen::Vector3f*>(true_normals.data()), true_normals.shape(0));
  return stats_result(normal_angle_error(a, b, unoriented, mask_of(mask, a.size())));
}

double adjusted_rand_index_of(const py::object& a, const py::object& b) {
  const std::vector<std::int32_t> first = int_ids(a, py::len(a), "a");
  return adjusted_rand_index(first, int_ids(b, first.size(), "b"));
}

double purity_of(const py::object& regions, const py::object& labels) {
  const std::vector<std::int32_t> first = int_ids(regions, py::len(regions), "regions");
  return purity(first, int_ids(labels, first.size(), "labels"));
}

// ---- docstrings ----

#define SCAN_DOC                                                                                            \
  "scan : Scan, or an (N, 3) array of points\n"                                                             \
  "    float32 points in C order are used in place, without a copy (debug_positions_address() shows it);\n" \
  "    float64 and other numbers are converted to float32 once per call (a Scan converts them once, when\n" \
  "    made). Normals and faces are copied into the library's types.\n"
#define LENGTH_NOTE "model units or a string of mean spacings (\"3x\")"
#define THREADS_DOC "threads : int\n    Worker threads, 0 = all cores (default). Results do not depend on it.\n"
#define COMMON_KEYS "\ncommand, input {points, faces}, spacing (mean point spacing, model units), seconds, threads"

constexpr const char* k_read_doc = R"(read(path) -> Scan

Read a scan or mesh: PLY (ascii, binary either endian; every vertex property kept with its type),
STL, OBJ, OFF, XYZ/PTS/ASC/TXT, PCD; the format is chosen by content, then extension. Points and
normals are float32, faces int32, every other vertex property an entry of `attributes`.
Raises InputError naming the file and the place (line or byte) for anything malformed.
)";

constexpr const char* k_write_doc = R"(write(scan, path, *, ascii=False)

Write a scan atomically (a temporary file, then renamed): PLY binary little endian by default
(ascii=True for ascii PLY) with every attribute, or by the extension .stl, .obj, .off, .xyz
(positions, normals, faces only).
)";

constexpr const char* k_generate_doc =
    R"(generate(kind, *, n=0, noise=None, outliers=0.0, seed=1, mesh=False, sampling="default", shuffle=False,
         threads=0) -> Result

A deterministic synthetic scan with ground truth (`scanfit generate`).

kind : str
    "panel" (styling panel about 1000 x 600 mm: two freeform surfaces meeting at a 20 degree
    character line, a fillet and a flange; 200k points), "planes-gap", "cylinder-sphere",
    "primitives" (machined block 120 x 80 x 40 mm; 200k points), "scene" (the panel and three
    blocks beside it, each turned its own way; 400k points), "building" (a house as terrestrial
    LiDAR sees it, metres: walls, roofs and ground, labels 0-10, among window recesses and ledges,
    11 on, and trees, -1, a quarter of the points; 200k points), "hood" (one smooth freeform sheet
    1200 x 700 mm, multi-lobed and twisted, label 0, with two flat flanges turned down at sharp edges,
    1 and 2; mm; 200k points).
n : int
    Target number of points; 0 = the kind's default.
noise : float, optional
    Gaussian noise sigma along the true normal, model units; default the kind's (panel 0.05 mm).
outliers : float
    Fraction of points made outliers (moved up to 5 mm along the normal, attribute `outlier` = 1).
seed : int
    Random seed: the same seed gives the same scan on every machine and thread count.
mesh : bool
    Triangulate (panel, primitives and scene).
sampling : str
    How a cloud's points are spread: "even" (by area), "striped" (scanner lines), "uniform"
    (independent random), "grid"; "default" = the kind's (striped on the panel, else even).
shuffle : bool
    The points (and the truth's alike) in a random order instead of scanner order.
)" THREADS_DOC R"(
Returns a Result: scan (Scan with true normals and the int attribute `label`, the true surface
id), truth (the same points without noise), kind, labels ([{label, surface}]: what each label is),)" COMMON_KEYS ".\n";

constexpr const char* k_smooth_doc =
    R"(smooth(scan, *, width=None, order=2, angle=None, iterations=2, tolerance=None, threads=0) -> Result

Smooth a mesh or point cloud by local polynomial fitting, keeping sharp edges and never moving a
vertex farther than `tolerance` from its input (`scanfit smooth`; the README's Smoothing section).
Each vertex moves onto the best-fitting of the height fields of `order` fitted around it, over the
mesh edges (or a cloud's 12 nearest neighbours) within `width` and within `angle` of its normal.
Normals are estimated from the geometry; a scan's own normals only orient them.

)" SCAN_DOC R"(width : float or str, optional
    Neighbourhood radius, )" LENGTH_NOTE R"(. Default 6x the mean spacing.
order : int
    Polynomial order of the local fits, 1 to 4. Default 2.
angle : float, optional
    Normal-angle limit of neighbourhoods, degrees. Default: from the data's normal noise (10 to 30).
iterations : int
    Smoothing passes. Default 2.
tolerance : float or str, optional
    Largest distance any vertex may move from its input, )" LENGTH_NOTE R"(. Default: no bound.
)" THREADS_DOC R"(
Returns a Result with the keys of `scanfit smooth --report`: max_displacement, rms_displacement
(model units), iterations, width (model units), width_spacings, order, angle_degrees,
noise_estimate (model units), tolerance, unfitted and clamped (vertex counts),)" COMMON_KEYS R"(;
and points (N, 3) float32, normals (N, 3) float32 (of the fitted surfaces), displacement (N,)
float32 (signed distance moved along the normal, model units), scan (a Scan of the smoothed points
with the input's faces and attributes and `displacement`).
Raises InputError for parameters out of range.
)";

constexpr const char* k_analyze_doc =
    R"(analyze(scan, *, radius=None, percentile=90.0, sharp_factor=10.0, sharp_width=1.5,
        median_passes=1, mean_passes=2, zero_band=5.0, threads=0) -> Result

Curvature, G0/G1 noise, sharp edges and HK surface-type labels of a mesh or point cloud
(`scanfit analyze`): quadric height fields fitted within `radius` of centres and blended at every
vertex.

)" SCAN_DOC R"(radius : float or str, optional
    Fitting ball radius, )" LENGTH_NOTE R"(. Default: from the noise, 3x to 12x.
percentile : float
    G0/G1 thresholds: the value above this percentage of the vertices, 0 to 100. Default 90.
sharp_factor : float
    c of 1/|k_max| < c x local spacing, the sharp-edge candidates. Default 10.
sharp_width : float
    Sharp band around a crease, local spacings, 0.1 to 5. Default 1.5.
median_passes, mean_passes : int
    Median (default 1) then mean (default 2) filter passes on H and K before labelling.
zero_band : float
    HK zero band in curvature-noise units. Default 5.
)" THREADS_DOC R"(
Returns a Result with the keys of `scanfit analyze --report`: sharp_vertices, noise_g0_threshold
(model units), noise_g1_threshold (radians), percentile, radius (model units), radius_spacings,
noise_estimate, unfitted, centres, sharp_candidates, sharp_tests, zero_band (1/model units),
hk_labels (count per type), analyze_seconds,)" COMMON_KEYS R"(;
and the per-vertex arrays of CLI.md: k1, k2, mean_curvature, gaussian_curvature (1/model units),
noise_g0 (model units), noise_g1 (radians), sharp (uint8), hk_label (int32: 0 flat, 1 peak, 2 ridge,
3 saddle ridge, 4 minimal, 5 pit, 6 valley, 7 saddle valley), red, green, blue (mean curvature
colours), normals (fitted, (N, 3)), and scan (the input with them as attributes and the fitted
normals).
)";

constexpr const char* k_segment_doc =
    R"(segment(scan, *, method="auto", tolerance=None, angle=None, k=16, project=False, threads=0) -> Result

Split a scan into regions, each fitted by the simplest surface that holds it (`scanfit segment`):
plane < sphere < cylinder < cone < spline. Clouds grow regions from seeds of low surface
variation; meshes from the seeds of the analysis' HK labels, never across a sharp vertex.

)" SCAN_DOC R"(method : str
    "auto" (mesh for a scan with faces, else points), "points" or "mesh".
tolerance : float or str, optional
    G0: largest distance of a point to its region's surface, )" LENGTH_NOTE R"(.
    Default 3 sigma of the noise (or 3x a region's own noise); given, it holds for every region.
angle : float, optional
    G1: largest angle between a point's normal and the surface's, degrees. Default 3x the median
    normal noise.
k : int
    Neighbours of the normal and surface-variation covariance, 9 to 64. Default 16.
project : bool
    Also return `projected`: the points moved onto their region's surface.
)" THREADS_DOC R"(
Returns a Result with the keys of `scanfit segment --report`: regions, unassigned (points),
noise_g0_threshold (model units), noise_g1_threshold (radians), types (count per surface type),
method and its figures,)" COMMON_KEYS R"(; and region ((N,) int32, -1 unassigned), model (the
surface model as surfaces.json holds it: a dict; json.dump() it, or pass it to stitch() and
reconstruct()), projected ((N, 3) float32, with project=True), scan (the input with `region` and
red green blue per region).
)";

constexpr const char* k_fit_doc =
    R"(fit(scan, *, region=None, types="plane,sphere,cylinder,cone", tolerance=None, threads=0) -> Result

Fit one surface to each region of a segmented scan, the simplest allowed type whose RMS residual is
within `tolerance` (`scanfit fit`).

)" SCAN_DOC R"(region : (N,) integers, optional
    Region id per point, -1 = unassigned (skipped). Default: the scan's `region` attribute, else its
    ground-truth `label`.
types : str or list of str
    Allowed types: plane, sphere, cylinder, cone, bezier (one bicubic patch), spline (bicubic
    B-spline of as many spans as the region needs). Default "plane,sphere,cylinder,cone".
tolerance : float or str, optional
    Largest RMS residual of an acceptable simpler type, )" LENGTH_NOTE R"(.
    Default 1.25x the best type's RMS.
)" THREADS_DOC R"(
Returns a Result with the keys of `scanfit fit --report`: regions, surfaces, types (count per type),
unfitted_regions (ids), tolerance,)" COMMON_KEYS R"(; and model (surfaces.json's document, a dict).
)";

constexpr const char* k_stitch_doc =
    R"(stitch(scan, surfaces, *, region=None, xi=0.001, max_rounds=200, gap_tolerance=None, threads=0) -> Result

C0 collection of adjacent surfaces by refitting (`scanfit stitch`): each primitive takes in the
nearest points of an adjacent segment one at a time while its normalised parameters stay within
`xi` of where the refit began, but never so as to turn a tangent seam; then splines and Bezier
patches, and primitives on tangent seams still apart, are refitted to targets on their seams (the
other surface where that one stays, halfway where both move).

)" SCAN_DOC R"(surfaces : dict, list or path
    The surface model: surfaces.json's document (`model` of segment() or fit()), its "surfaces"
    list, or the path of a surfaces.json file. One surface per region.
region : (N,) integers, optional
    Region id per point. Default: the scan's `region` attribute, else its `label`.
xi : float
    Parameter change limit per refit, normalised (about 1 mrad or 0.1% of the segment). Default 0.001.
max_rounds : int
    Rounds over all surfaces at most (a safeguard: stitching stops when every pair meets). Default 200.
gap_tolerance : float or str, optional
    A pair whose largest gap is within this already meets, )" LENGTH_NOTE R"(.
    Default 0.1x the noise of its fits.
)" THREADS_DOC R"(
Returns a Result with the keys of `scanfit stitch --report`: pairs ([{a, b, gap_before, gap_after,
points_added, ...}], model units), rounds, converged, xi, surfaces,)" COMMON_KEYS R"(; and model
(the stitched surfaces with their `continuity`, a dict as surfaces.json holds it), stitched ((N,)
int32: the id of the surface that took the point in, -1), seam_gap and seam_angle ((N,) float32:
on a region boundary, how far apart (model units) and at what angle (radians) the two surfaces
meet there; NaN elsewhere).
)";

constexpr const char* k_reconstruct_doc =
    R"(reconstruct(scan, *, surfaces=None, region=None, tolerance=None, depth=0, crease_angle=8.0,
            max_gap=2.5, threads=0) -> Result

Reconstruct a scan as one triangle mesh that keeps its creases and leaves open scans open
(`scanfit reconstruct`): an octree of local implicits blended by partition of unity, polygonized
by dual contouring.

)" SCAN_DOC R"(surfaces : dict, list or path, optional
    The surface model of a segmentation of these points (segment()'s `model`): the regions decide
    the pieces.
region : (N,) integers, optional
    With surfaces: region id per point. Default: the scan's `region` attribute, else its `label`.
tolerance : float or str, optional
    How far a cell's implicit may leave its points, )" LENGTH_NOTE R"(.
    Default 3x the noise estimate, within 1/50 to 1/4 of the spacing; where the cells' own
    residual is under a quarter of the estimate (noise-free CAD data), 3x that residual.
depth : int
    Finest octree level, 1 to 20; 0 (default) = cells of at most 1.5 spacings.
crease_angle : float
    Degrees: pieces meeting at less are one surface. Default 8.
max_gap : float
    Mean spacings: no vertex farther from the scan. Default 2.5.
)" THREADS_DOC R"(
Returns a Result with the keys of `scanfit reconstruct --report`: vertices, faces, max_error,
rms_error (model units), cells, sharp_cells, lattice_cells, trimmed_vertices, untangled_vertices,
dropped_faces, depth, cell_size, tolerance, stage_seconds,)" COMMON_KEYS R"(; and mesh (a Scan with
normals and faces).
)";

constexpr const char* k_export_doc =
    R"(export(scan, surfaces, output, *, region=None, units="mm", tolerance=None, cell=3.0, threads=0) -> Result

Write the surface model as a CAD file (`scanfit export`): STEP (.step, .stp) or IGES (.igs, .iges),
one shell of faces trimmed by the regions' boundaries, where two regions meet one shared edge on
the curve where their surfaces meet, the scan's border free. Analytic surfaces stay analytic;
Bezier patches and splines keep their knots and control points.

)" SCAN_DOC R"(surfaces : dict, list or path
    The surface model of these regions (`model` of segment(), fit() or stitch()), its "surfaces"
    list, or the path of a surfaces.json file. One surface per region.
output : str or path
    The CAD file; its extension chooses the format.
region : (N,) integers, optional
    Region id per point. Default: the scan's `region` attribute, else its `label`.
units : str
    Length unit written into the file: mm (default), cm, m, inch, foot, um.
tolerance : float or str, optional
    Seam and edge tolerance, )" LENGTH_NOTE R"(. Default the surfaces' G0 threshold, else 3x the noise.
cell : float
    A cloud's regions are laid on a reconstruction of it with cells of this many mean spacings. Default 3.
)" THREADS_DOC R"(
Returns a Result with the keys of `scanfit export --report`: faces, shared_edges, free_edges,
max_seam_gap, max_edge_tolerance, tolerance, valid, file, unmeshed_regions (regions whose face OCCT
could not triangulate),)" COMMON_KEYS R"(; and mesh (the trimmed faces tessellated: a Scan with
normals, faces and `region`).
)";

constexpr const char* k_render_doc =
    R"(render(scan, output=None, *, mode=None, scalar=None, curvature="mean", view="iso", width=1200,
       height=900, stripe_direction=None, stripe_spacing=9.0, range=0.0, tolerance=None,
       splat_radius=None, no_legend=False, threads=0) -> Result

A picture of a mesh or cloud, drawn off-screen (Mesa, software; no window or GPU) (`scanfit render`).

)" SCAN_DOC R"(    Its attributes are what the colour modes show (k1 k2 or mean_curvature, region, deviation, ...).
output : str or path, optional
    Also write the picture to this PNG file.
mode : str, optional
    shaded, reflection (zebra stripes of line lights), curvature, regions, deviation, scalar,
    continuity (the `seam_gap` of stitch()'s scan: green within `tolerance`).
    Default shaded, or scalar when `scalar` is given.
scalar : str, optional
    The attribute to colour by (scalar mode).
curvature : str
    Curvature mode: mean, gaussian, k1, k2 or max (max |k|). Default mean.
view : str
    iso, top, bottom, front, back, left, right, or "x,y,z" from the model to the eye. Default iso.
width, height : int
    Picture size, pixels, 64 to 16384. Default 1200 x 900.
stripe_direction : str, optional
    Reflection: direction "x,y,z" of the line lights. Default the longest bounding-box axis.
stripe_spacing : float
    Reflection: degrees between neighbouring lights. Default 9.
range : float
    Curvature, deviation: colour-map half range in property units; 0 (default) = 98th percentile of |value|.
tolerance : float or str, optional
    Deviation, continuity: half-width of the green band, )" LENGTH_NOTE R"(. Default range/4.
splat_radius : float or str, optional
    Clouds: disc radius, )" LENGTH_NOTE R"(. Default 0.9x.
no_legend : bool
    No colour bar.
)" THREADS_DOC R"(
Returns a Result with image ((height, width, 3) uint8 RGB, rows from the top) and the keys of the
picture's entry in `scanfit render --report`: quantity, width, height, covered_pixels, range,
tolerance, minimum, maximum, light_direction, light_spacing_degrees (as the mode has them), file
(with output),)" COMMON_KEYS R"(.
Raises InputError naming a property the mode needs and the scan lacks; Error when GL is unavailable.
)";

constexpr const char* k_distance_doc = R"(distance_to_truth(points, truth, *, mask=None) -> Result

Distance of each point to the true surface, `truth` being a noise-free sampling of it with
normals (generate()'s `truth`): the distance to the tangent plane at the nearest truth sample.
points : Scan or (N, 3) array; truth : Scan with normals; mask : optional (N,) booleans, the points scored.
Returns a Result with rms, max, mean (model units).
)";

constexpr const char* k_angle_doc = R"(normal_angle_error(normals, truth, *, unoriented=False, mask=None) -> Result

Angle between each normal and the truth normal of the same index (radians), ignoring the sign
when `unoriented`. normals, truth : (N, 3) arrays; mask : optional (N,) booleans.
Returns a Result with rms, max, mean (radians).
)";

constexpr const char* k_ari_doc = R"(adjusted_rand_index(a, b) -> float

Adjusted Rand index of two labelings of the same points (Hubert and Arabie): 1 for identical
partitions, about 0 for random ones. Every value, -1 included, is one cluster. a, b : (N,) integers.
)";

constexpr const char* k_purity_doc = R"(purity(regions, labels) -> float

The share of the points with a region whose region's majority label is their own label; points of
region -1 are not counted. regions, labels : (N,) integers.
)";

constexpr const char* k_address_doc = R"(debug_positions_address(scan) -> int

The address of the points the library reads for `scan`, taken as every stage takes them: equal to
`scan.points.ctypes.data` (or the array's) when they are used in place, without a copy.
)";

}  // namespace

void add_stages(py::module_& m) {
  using py::arg;
  const py::none none;
  m.def("read", &read_scan, k_read_doc, arg("path"));
  m.def("write", &write_scan, k_write_doc, arg("scan"), arg("path"), py::kw_only(), arg("ascii") = false);
  m.def("generate", &generate_scan, k_generate_doc, arg("kind"), py::kw_only(), arg("n") = 0, arg("noise") = none,
        arg("outliers") = 0.0, arg("seed") = 1, arg("mesh") = false, arg("sampling") = "default", arg("shuffle") = false,
        arg("threads") = 0);
  m.def("smooth", &smooth_scan, k_smooth_doc, arg("scan"), py::kw_only(), arg("width") = none, arg("order") = 2,
        arg("angle") = none, arg("iterations") = 2, arg("tolerance") = none, arg("threads") = 0);
  m.def("analyze", &analyze_scan, k_analyze_doc, arg("scan"), py::kw_only(), arg("radius") = none, arg("percentile") = 90.0,
        arg("sharp_factor") = 10.0, arg("sharp_width") = 1.5, arg("median_passes") = 1, arg("mean_passes") = 2,
        arg("zero_band") = 5.0, arg("threads") = 0);
  m.def("segment", &segment_scan, k_segment_doc, arg("scan"), py::kw_only(), arg("method") = "auto",
        arg("tolerance") = none, arg("angle") = none, arg("k") = SegmentParams{}.k, arg("project") = false,
        arg("threads") = 0);
  m.def("fit", &fit_scan, k_fit_doc, arg("scan"), py::kw_only(), arg("region") = none,
        arg("types") = "plane,sphere,cylinder,cone", arg("tolerance") = none, arg("threads") = 0);
  m.def("stitch", &stitch_scan, k_stitch_doc, arg("scan"), arg("surfaces"), py::kw_only(), arg("region") = none,
        arg("xi") = StitchParams{}.xi, arg("max_rounds") = StitchParams{}.max_rounds, arg("gap_tolerance") = none,
        arg("threads") = 0);
  m.def("reconstruct", &reconstruct_scan, k_reconstruct_doc, arg("scan"), py::kw_only(), arg("surfaces") = none,
        arg("region") = none, arg("tolerance") = none, arg("depth") = 0, arg("crease_angle") = 8.0,
        arg("max_gap") = ReconstructParams{}.max_gap, arg("threads") = 0);
  m.def("export", &export_scan, k_export_doc, arg("scan"), arg("surfaces"), arg("output"), py::kw_only(),
        arg("region") = none, arg("units") = "mm", arg("tolerance") = none, arg("cell") = CadParams{}.cell_spacings,
        arg("threads") = 0);
  m.def("render", &render_scan, k_render_doc, arg("scan"), arg("output") = none, py::kw_only(), arg("mode") = none,
        arg("scalar") = none, arg("curvature") = "mean", arg("view") = "iso", arg("width") = RenderParams{}.width,
        arg("height") = RenderParams{}.height, arg("stripe_direction") = none, arg("stripe_spacing") = 9.0,
        arg("range") = 0.0, arg("tolerance") = none, arg("splat_radius") = none, arg("no_legend") = false,
        arg("threads") = 0);
  m.def("distance_to_truth", &distance_to_truth_of, k_distance_doc, arg("points"), arg("truth"), py::kw_only(),
        arg("mask") = none);
  m.def("normal_angle_error", &normal_angle_error_of, k_angle_doc, arg("normals"), arg("truth"), py::kw_only(),
        arg("unoriented") = false, arg("mask") = none);
  m.def("adjusted_rand_index", &adjusted_rand_index_of, k_ari_doc, arg("a"), arg("b"));
  m.def("purity", &purity_of, k_purity_doc, arg("regions"), arg("labels"));
  m.def("debug_positions_address", &positions_address, k_address_doc, arg("scan"));
}

}  // namespace scanfit::python
