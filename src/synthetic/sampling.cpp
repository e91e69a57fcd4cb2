#include "synthetic/sampling.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <numeric>

#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/geometry/property_names.h"

namespace scanfit::synthetic {
namespace {

// Relative spread of the stripe pattern: line spacing +-15% (random per line), spacing along a line
// +-20% (a sine of random phase), which is what a hand-held line scanner's passes look like.
constexpr double k_line_jitter = 0.15;
constexpr double k_along_variation = 0.2;
constexpr double k_along_ratio = 0.75;  // laser lines are sampled more densely than they are spaced
constexpr double k_along_wavelength = 60.0;  // in line spacings: a slow change of sweep speed
// Grid jitter in cells; at most 0.15 keeps every triangle of a cell positively oriented.
constexpr double k_grid_jitter = 0.15;

double fraction(double x) { return x - std::floor(x); }

// x mirrored back into [0, size] (jitter at most one spacing): keeps the density uniform up to the
// border without piling points onto it.
double reflect(double x, double size) { return x < 0.0 ? -x : x > size ? 2.0 * size - x : x; }

bool inside(const Patch& patch, double a, double b) { return !patch.inside || patch.inside(a, b); }

// Grid coordinates over [begin, end]: ceil((end - begin) / spacing) equal intervals.
std::vector<double> grid_lines(double begin, double end, double spacing) {
  const auto intervals = static_cast<std::size_t>(std::max(1.0, std::ceil((end - begin) / spacing)));
  std::vector<double> lines(intervals + 1);
  for (std::size_t i = 0; i <= intervals; ++i)
    lines[i] = begin + (end - begin) * static_cast<double>(i) / static_cast<double>(intervals);
  lines.back() = end;  // exactly: a crease line must land on its parameter, not one rounding off
  return lines;
}

}  // namespace

double Random::gaussian() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double radius = std::sqrt(-2.0 * std::log(1.0 - uniform()));  // 1 - u is in (0, 1]
  const double angle = 2.0 * std::numbers::pi * uniform();
  spare_ = radius * std::sin(angle);
  has_spare_ = true;
  return radius * std::cos(angle);
}

std::vector<Parameter> sample_by_area(const Patch& patch, std::size_t count, Random& random) {
  // The R2 sequence of Roberts (2018), the two-dimensional member of his additive recurrences
  // (powers of the inverse of the plastic number). The first two coordinates of his R3 sequence are
  // not even in the plane: they leave empty bands a few spacings wide.
  constexpr double g = 1.32471795724474602596;
  constexpr double alpha[2] = {1.0 / g, 1.0 / (g * g)};
  const double start[2] = {random.uniform(), random.uniform()};
  // R2 alone is nearly a lattice; a jitter of up to a third of the mean spacing each way keeps it
  // even, like a scanner's merged passes, without the lattice's regular neighbourhoods.
  const double jitter = std::sqrt(patch.width * patch.height / static_cast<double>(std::max<std::size_t>(count, 1))) / 3.0;
  std::vector<Parameter> out;
  out.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    const auto k = static_cast<double>(i);
    const double a_jittered = patch.width * fraction(start[0] + k * alpha[0]) + random.uniform(-jitter, jitter);
    const double a = patch.periodic ? patch.width * fraction(a_jittered / patch.width) : reflect(a_jittered, patch.width);
    const double b = reflect(patch.height * fraction(start[1] + k * alpha[1]) + random.uniform(-jitter, jitter), patch.height);
    const double keep = random.uniform();  // independent of (a, b): a density is met without bands
    if (!inside(patch, a, b)) continue;
    if (patch.density && keep * patch.max_density >= patch.density(a, b)) continue;
    out.push_back({a, b});
  }
  return out;
}

std::vector<Parameter> sample_random(const Patch& patch, std::size_t count, Random& random) {
  std::vector<Parameter> out;
  out.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    const double a = random.uniform(0.0, patch.width);
    const double b = random.uniform(0.0, patch.height);
    const double keep = random.uniform();
    if (!inside(patch, a, b)) continue;
    if (patch.density && keep * patch.max_density >= patch.density(a, b)) continue;
    out.push_back({a, b});
  }
  return out;
}

std::vector<Parameter> sample_cloud(const Patch& patch, double per_area, Sampling sampling, double stripe_angle,
                                    Random& random) {
  const double area = patch.width * patch.height;
  const auto candidates = static_cast<std::size_t>(std::llround(per_area * area * patch.max_density));
  switch (sampling) {
    case Sampling::Striped: {
      std::vector<Parameter> lines = sample_stripes(
          patch, stripe_spacing(static_cast<double>(std::max<std::size_t>(candidates, 1)), area), stripe_angle, random);
      if (!patch.density) return lines;
      std::erase_if(lines,
                    [&](const Parameter& p) { return random.uniform() * patch.max_density >= patch.density(p.a, p.b); });
      return lines;
    }
    case Sampling::Grid: return grid_mesh(patch, 1.0 / std::sqrt(per_area), {}, random).parameters;
    case Sampling::Uniform: return sample_random(patch, candidates, random);
    case Sampling::Default:
    case Sampling::Even: break;
  }
  return sample_by_area(patch, candidates, random);
}

double patch_area(const Patch& patch) {
  if (!patch.inside && !patch.density) return patch.width * patch.height;
  constexpr int cells = 400;
  double sum = 0.0;
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j) {
      const double a = (i + 0.5) * patch.width / cells, b = (j + 0.5) * patch.height / cells;
      if (!patch.inside || patch.inside(a, b)) sum += patch.density ? patch.density(a, b) : 1.0;
    }
  return patch.width * patch.height * sum / (cells * cells);
}

double stripe_spacing(double count, double area) {
  // Mean of 1 / (1 + v sin) over a period is 1 / sqrt(1 - v^2).
  const double per_area_at_unit_spacing = 1.0 / (k_along_ratio * std::sqrt(1.0 - k_along_variation * k_along_variation));
  return std::sqrt(per_area_at_unit_spacing * area / count);
}

std::vector<Parameter> sample_stripes(const Patch& patch, double spacing, double angle, Random& random) {
  const Eigen::Vector2d along(std::cos(angle), std::sin(angle));
  const Eigen::Vector2d across(-along.y(), along.x());
  const Eigen::Vector2d size(patch.width, patch.height);
  double w_min = 0.0;
  double w_max = 0.0;
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(size.x(), 0.0), Eigen::Vector2d(0.0, size.y()), size}) {
    w_min = std::min(w_min, corner.dot(across));
    w_max = std::max(w_max, corner.dot(across));
  }
  const double step = k_along_ratio * spacing;
  const double wavelength = k_along_wavelength * spacing;
  std::vector<Parameter> out;
  for (double w = w_min + random.uniform() * spacing; w < w_max;
       w += spacing * (1.0 + random.uniform(-k_line_jitter, k_line_jitter))) {
    // The part of the line w * across + t * along inside the rectangle.
    double t_min = -std::numeric_limits<double>::infinity();
    double t_max = std::numeric_limits<double>::infinity();
    bool empty = false;
    for (int axis = 0; axis < 2; ++axis) {
      const double origin = w * across[axis];
      if (std::abs(along[axis]) < 1e-12) {
        empty = empty || origin < 0.0 || origin > size[axis];
        continue;
      }
      const double t0 = (0.0 - origin) / along[axis];
      const double t1 = (size[axis] - origin) / along[axis];
      t_min = std::max(t_min, std::min(t0, t1));
      t_max = std::min(t_max, std::max(t0, t1));
    }
    const double phase = random.uniform(0.0, 2.0 * std::numbers::pi);
    const double offset = random.uniform();
    if (empty || t_min >= t_max) continue;
    for (double t = t_min + offset * step; t <= t_max;
         t += step * (1.0 + k_along_variation * std::sin(2.0 * std::numbers::pi * t / wavelength + phase))) {
      const Eigen::Vector2d p = w * across + t * along;
      const double a = std::clamp(p.x(), 0.0, patch.width);
      const double b = std::clamp(p.y(), 0.0, patch.height);
      if (inside(patch, a, b)) out.push_back({a, b});
    }
  }
  return out;
}

GridMesh grid_mesh(const Patch& patch, double spacing, const std::vector<double>& b_lines, Random& random) {
  std::vector<double> a_values = grid_lines(0.0, patch.width, spacing);
  if (patch.periodic) a_values.pop_back();  // the last column is the first one
  const double a_step = patch.width / static_cast<double>(patch.periodic ? a_values.size() : a_values.size() - 1);

  std::vector<double> fixed{0.0};
  fixed.insert(fixed.end(), b_lines.begin(), b_lines.end());
  fixed.push_back(patch.height);
  std::vector<double> b_values{0.0};
  std::vector<double> b_steps{0.0};  // jitter amplitude per row: 0 on fixed lines
  for (std::size_t k = 0; k + 1 < fixed.size(); ++k) {
    const std::vector<double> lines = grid_lines(fixed[k], fixed[k + 1], spacing);
    for (std::size_t i = 1; i < lines.size(); ++i) {
      b_values.push_back(lines[i]);
      b_steps.push_back(i + 1 < lines.size() ? lines[1] - lines[0] : 0.0);
    }
  }

  const std::size_t columns = a_values.size();
  const std::size_t rows = b_values.size();
  GridMesh mesh;
  constexpr std::uint32_t k_dropped = ~std::uint32_t{0};
  std::vector<std::uint32_t> index(columns * rows, k_dropped);
  for (std::size_t j = 0; j < rows; ++j) {
    for (std::size_t i = 0; i < columns; ++i) {
      const bool a_fixed = !patch.periodic && (i == 0 || i + 1 == columns);
      const double a = a_values[i] + (a_fixed ? 0.0 : random.uniform(-k_grid_jitter, k_grid_jitter) * a_step);
      const double b = b_values[j] + random.uniform(-k_grid_jitter, k_grid_jitter) * b_steps[j];
      if (!inside(patch, a, b)) continue;
      index[j * columns + i] = static_cast<std::uint32_t>(mesh.parameters.size());
      mesh.parameters.push_back({std::clamp(a, 0.0, patch.width), b});
    }
  }
  const std::size_t cells = patch.periodic ? columns : columns - 1;
  for (std::size_t j = 0; j + 1 < rows; ++j) {
    for (std::size_t i = 0; i < cells; ++i) {
      const std::size_t next = (i + 1) % columns;
      const std::uint32_t v00 = index[j * columns + i];
      const std::uint32_t v10 = index[j * columns + next];
      const std::uint32_t v01 = index[(j + 1) * columns + i];
      const std::uint32_t v11 = index[(j + 1) * columns + next];
      if (v00 != k_dropped && v10 != k_dropped && v11 != k_dropped) mesh.triangles.push_back({v00, v10, v11});
      if (v00 != k_dropped && v11 != k_dropped && v01 != k_dropped) mesh.triangles.push_back({v00, v11, v01});
    }
  }

  // Trimming can leave vertices that no triangle uses; a mesh should not carry them.
  std::vector<std::uint32_t> renumber(mesh.parameters.size(), k_dropped);
  for (const Triangle& t : mesh.triangles)
    for (const std::uint32_t v : t) renumber[v] = 0;
  std::vector<Parameter> used;
  for (std::size_t v = 0; v < mesh.parameters.size(); ++v) {
    if (renumber[v] == k_dropped) continue;
    renumber[v] = static_cast<std::uint32_t>(used.size());
    used.push_back(mesh.parameters[v]);
  }
  for (Triangle& t : mesh.triangles)
    for (std::uint32_t& v : t) v = renumber[v];
  mesh.parameters = std::move(used);
  return mesh;
}

GenerateResult assemble(const std::vector<PatchSamples>& pieces, const ScanModel& model, Random& random,
                        std::vector<std::string> surface_names) {
  std::size_t total = 0;
  for (const PatchSamples& piece : pieces) total += piece.parameters.size();
  std::vector<SurfaceSample> samples(total);
  std::vector<Triangle> triangles;
  std::size_t first = 0;
  for (const PatchSamples& piece : pieces) {
    parallel_for(piece.parameters.size(), [&](std::size_t i) {
      samples[first + i] = piece.patch->eval(piece.parameters[i].a, piece.parameters[i].b);
    });
    for (const Triangle& t : piece.triangles) {
      Triangle shifted{};
      for (int k = 0; k < 3; ++k) shifted[k] = static_cast<std::uint32_t>(first + t[k]);
      triangles.push_back(shifted);
    }
    first += piece.parameters.size();
  }
  // A patch's parameter orientation need not match its outward normal; the normals decide.
  parallel_for(triangles.size(), [&](std::size_t f) {
    Triangle& t = triangles[f];
    const Eigen::Vector3d& p0 = samples[t[0]].position;
    const Eigen::Vector3d facet = (samples[t[1]].position - p0).cross(samples[t[2]].position - p0);
    const Eigen::Vector3d mean = samples[t[0]].normal + samples[t[1]].normal + samples[t[2]].normal;
    if (facet.dot(mean) < 0.0) std::swap(t[1], t[2]);
  });

  GenerateResult result;
  result.surface_names = std::move(surface_names);
  Shape& truth = result.truth;
  truth.positions.resize(total);
  truth.normals.resize(total);
  auto labels = truth.attributes.add(prop::k_label, ScalarType::Int32, total).values<std::int32_t>();
  for (std::size_t i = 0; i < total; ++i) {
    truth.positions[i] = samples[i].position.cast<float>();
    truth.normals[i] = samples[i].normal.normalized().cast<float>();
    labels[i] = samples[i].label;
  }
  truth.triangles = std::move(triangles);

  std::vector<double> offsets(total);
  for (std::size_t i = 0; i < total; ++i) {
    offsets[i] = model.sigma * random.gaussian();
    if (model.systematic) offsets[i] += model.systematic(samples[i]);
  }
  // Exactly round(fraction * n) outliers, drawn without replacement (partial Fisher-Yates).
  const auto outlier_count = static_cast<std::size_t>(std::llround(model.outliers * static_cast<double>(total)));
  std::vector<std::uint32_t> order(outlier_count > 0 ? total : 0);
  std::iota(order.begin(), order.end(), 0u);
  std::vector<std::uint8_t> is_outlier(outlier_count > 0 ? total : 0, 0);
  for (std::size_t k = 0; k < outlier_count; ++k) {
    const auto pick = k + static_cast<std::size_t>(random.uniform() * static_cast<double>(total - k));
    std::swap(order[k], order[pick]);
    is_outlier[order[k]] = 1;
    offsets[order[k]] = random.uniform(-model.outlier_range, model.outlier_range);
  }

  Shape& scan = result.scan;
  scan = truth;
  for (std::size_t i = 0; i < total; ++i)
    scan.positions[i] = (samples[i].position + offsets[i] * samples[i].normal).cast<float>();
  if (outlier_count > 0) {
    auto marks = scan.attributes.add(prop::k_outlier, ScalarType::UInt8, total).values<std::uint8_t>();
    std::copy(is_outlier.begin(), is_outlier.end(), marks.begin());
  }
  return result;
}

// Appends `from` to `to`: points, normals, faces renumbered, every column (zero where a shape lacks
// it) and `label` offset by `label_offset`.
void append_shape(Shape& to, const Shape& from, std::int32_t label_offset) {
  if (from.size() == 0) return;  // a tiny scene's part may have no point: nothing to copy from
  const std::size_t first = to.size();
  to.positions.insert(to.positions.end(), from.positions.begin(), from.positions.end());
  to.normals.insert(to.normals.end(), from.normals.begin(), from.normals.end());
  for (Triangle t : from.triangles) {
    for (std::uint32_t& v : t) v += static_cast<std::uint32_t>(first);
    to.triangles.push_back(t);
  }
  for (const Attribute& column : from.attributes) to.attributes.add(column.name(), column.type(), first);
  to.attributes.resize(to.size());
  for (Attribute& column : to.attributes) {
    const Attribute* source = from.attributes.find(column.name());
    if (!source || source->type() != column.type()) continue;
    std::memcpy(column.bytes(first), source->bytes(0), from.size() * scalar_size(column.type()));
  }
  auto labels = to.attributes.find(prop::k_label)->values<std::int32_t>();
  for (std::size_t i = first; i < to.size(); ++i) labels[i] += label_offset;
}

void require_cloud(const GenerateParams& params, std::string_view kind) {
  if (params.mesh)
    throw InputError("generate: " + std::string(kind) + " has no mesh variant (panel, primitives and scene have)");
}

double noise_or(const GenerateParams& params, double fallback) { return params.noise < 0.0 ? fallback : params.noise; }

std::size_t points_or(const GenerateParams& params, std::size_t fallback) {
  return params.points == 0 ? fallback : params.points;
}

}  // namespace scanfit::synthetic
