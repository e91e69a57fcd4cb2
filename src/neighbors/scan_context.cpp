#include "scanfit/neighbors/scan_context.h"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <string>
#include <type_traits>

#include <fmt/format.h>

#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/neighbors/kdtree.h"
#include "scanfit/neighbors/normals.h"
#include "scanfit/neighbors/spacing.h"

namespace scanfit {
namespace {

void check_size(std::size_t got, std::size_t want, const char* what) {
  if (got != want)
    throw InputError(std::string("scan context: ") + std::to_string(got) + " " + what + " for " + std::to_string(want) +
                     " points");
}

// The kd-tree measures float squared distances: beyond this extent (model units) they overflow to
// infinity (3 x 1e19^2 > 3.4e38); 1e18 leaves a factor of 100 over it.
constexpr double k_max_extent = 1e18;

}  // namespace

std::string_view normal_source_name(NormalSource source) {
  switch (source) {
    case NormalSource::None: return "none";
    case NormalSource::File: return "file";
    case NormalSource::Mesh: return "mesh";
    case NormalSource::Pca: return "pca";
    case NormalSource::Smoothing: return "smoothing";
    case NormalSource::Analysis: return "analysis";
  }
  return "none";
}

ScanContext::ScanContext(Shape shape, const ContextParams& params) : shape_(std::move(shape)), params_(params) {
  if (params_.cloud_k == 0) throw InputError::parameter("scan context", "cloud_k", ">= 1", params_.cloud_k);
  if (const double extent = bounding_box(shape_.positions).extent().maxCoeff(); extent > k_max_extent)
    throw InputError(fmt::format("scan context: the points span {:g} model units, more than {:g}: rescale the scan", extent,
                                 k_max_extent));
  if (shape_.has_normals()) normal_source_ = NormalSource::File;
  if (!params_.spatial_order) return;
  DistinctPoints distinct = find_distinct_points(shape_.positions, !is_mesh());
  bool identity = distinct.merged() == 0;
  for (std::size_t i = 0; identity && i < distinct.kept.size(); ++i) identity = distinct.kept[i] == i;
  if (identity) return;
  distinct_ = std::move(distinct);
  // Only merged points need their own input values kept: a permutation gives them back exactly.
  if (distinct_.merged() > 0) input_attributes_ = shape_.attributes;
  shape_.keep_vertices(distinct_.kept);
}

Shape ScanContext::at_input_points(const Shape& shape) const {
  // The kept points' count, not size(): restore_input_points() hands shape_ itself over.
  check_size(shape.size(), distinct_.distinct_of.empty() ? size() : distinct_.kept.size(),
             "points of a shape to write back");
  if (distinct_.distinct_of.empty()) return shape;
  const std::span<const std::uint32_t> back = distinct_.distinct_of;
  const auto gathered = [&](const auto& values) {
    std::remove_cvref_t<decltype(values)> out(values.empty() ? 0 : back.size());
    parallel_for(out.size(), [&](std::size_t i) { out[i] = values[back[i]]; });
    return out;
  };
  Shape out;
  out.origin = shape.origin;
  out.double_coordinates = shape.double_coordinates;
  out.positions = gathered(shape.positions);
  out.normals = gathered(shape.normals);
  out.input_coordinates = gathered(shape.input_coordinates);
  out.triangles.resize(shape.triangles.size());
  parallel_for(out.triangles.size(), [&](std::size_t f) {
    for (int k = 0; k < 3; ++k) out.triangles[f][k] = distinct_.kept[shape.triangles[f][k]];
  });
  for (const Attribute& column : shape.attributes) {
    // A column that still holds the kept points' input values was carried, not computed: each
    // input point gets its own value back (duplicates may differ in colour or label).
    const Attribute* input = input_attributes_.find(column.name());
    const std::size_t width = scalar_size(column.type());
    bool carried = input && input->type() == column.type();
    for (std::size_t d = 0; carried && d < distinct_.kept.size(); ++d)
      carried = std::memcmp(column.bytes(d), input->bytes(distinct_.kept[d]), width) == 0;
    Attribute& written = out.attributes.add(column.name(), column.type(), 0);
    written = carried ? *input : column;
    if (!carried) written.gather(back);
  }
  return out;
}

void ScanContext::restore_input_points() {
  if (distinct_.distinct_of.empty()) return;
  // Derived from the distinct points, and the memory the input's points need.
  tree_.reset();
  graph_ = NeighborGraph();
  has_graph_ = false;
  geometric_normals_.clear();
  spacing_ = -1.0;
  noise_.reset();
  Shape input = at_input_points(shape_);
  shape_ = std::move(input);
  distinct_ = DistinctPoints();
  input_attributes_ = AttributeSet();
}

ScanContext::~ScanContext() = default;
ScanContext::ScanContext(ScanContext&&) noexcept = default;
ScanContext& ScanContext::operator=(ScanContext&&) noexcept = default;

const KdTree& ScanContext::kd_tree() {
  if (!tree_) {
    tree_ = std::make_unique<KdTree>(shape_.positions);
    ++builds_.kd_trees;
  }
  return *tree_;
}

void ScanContext::done_with_kd_tree() {
  if (!params_.keep_kd_tree) tree_.reset();
}

void ScanContext::done_with_graph() {
  if (params_.keep_graph) return;
  graph_ = NeighborGraph();
  has_graph_ = false;
}

const NeighborGraph& ScanContext::graph() {
  if (!has_graph_) {
    // A cloud's graph is the tree's k-NN rows; a mesh asks the tree only for isolated vertices.
    graph_ =
        is_mesh() && !tree_ ? neighbor_graph(shape_, params_.cloud_k) : neighbor_graph(shape_, kd_tree(), params_.cloud_k);
    has_graph_ = true;
    ++builds_.neighbor_graphs;
  }
  return graph_;
}

std::vector<std::uint32_t> ScanContext::cloud_rows() {
  if (is_mesh()) return {};
  return kd_tree().knn_all(params_.cloud_k);
}

double ScanContext::spacing() {
  // A cloud's from the kd-tree whether or not the graph exists yet: the graph's rows would give
  // it rounded otherwise, and the spacing would depend on the order stages asked.
  if (spacing_ < 0.0) spacing_ = is_mesh() ? mean_spacing(shape_) : mean_spacing(shape_, nullptr, &kd_tree());
  return spacing_;
}

const NoiseEstimate& ScanContext::noise() {
  // A mesh measures it over its edges: a kd-tree built for it on the input would serve the stages
  // after smoothing only as a moved tree, whose balls come in another order than a new tree's.
  if (!noise_)
    noise_ = std::make_unique<NoiseEstimate>(is_mesh() ? estimate_noise(shape_.positions, graph())
                                                       : estimate_noise(shape_.positions, kd_tree()));
  return *noise_;
}

std::vector<Eigen::Vector3f> ScanContext::estimate_normals() {
  ++builds_.normal_estimations;
  if (!is_mesh()) return graph_pca_normals(shape_.positions, graph());
  std::vector<Eigen::Vector3f> normals = angle_weighted_normals(shape_.positions, shape_.triangles);
  // Consistent winding already orients a mesh (even one in separate pieces, which propagation
  // from each piece's top could not); only a badly wound one needs propagation.
  if (!consistently_wound(shape_.triangles)) orient_normals(shape_.positions, graph(), normals);
  return normals;
}

std::span<const Eigen::Vector3f> ScanContext::normals() {
  if (normal_source_ == NormalSource::None) {
    shape_.normals = estimate_normals();
    normal_source_ = is_mesh() ? NormalSource::Mesh : NormalSource::Pca;
  }
  return shape_.normals;
}

std::span<const Eigen::Vector3f> ScanContext::geometric_normals() {
  if (normal_source_ == NormalSource::None || normal_source_ == NormalSource::Mesh || normal_source_ == NormalSource::Pca)
    return normals();
  if (geometric_normals_.empty()) {
    // A cloud's PCA normals take their signs from the normals it has (the file's or a stage's): the
    // orientation over the graph (a serial pass, a quarter second a million points) is needed only
    // where those cannot decide (zero, not finite, or at right angles), and then everywhere, as it
    // would have been.
    const std::span<const Eigen::Vector3f> current = shape_.normals;
    if (is_mesh()) {
      geometric_normals_ = estimate_normals();
    } else {
      ++builds_.normal_estimations;
      geometric_normals_ = unoriented_pca_normals(shape_.positions, graph());
      // Checked before any sign is turned: the orientation, where it runs, starts from PCA's signs
      // as it always did.
      std::atomic<bool> decided = true;
      parallel_for(geometric_normals_.size(), [&](std::size_t i) {
        const float dot = geometric_normals_[i].dot(current[i]);
        if (!(dot < 0.0f || dot > 0.0f) && !geometric_normals_[i].isZero()) decided.store(false, std::memory_order_relaxed);
      });
      if (!decided) orient_normals(shape_.positions, graph(), geometric_normals_);
    }
    parallel_for(geometric_normals_.size(), [&](std::size_t i) {
      if (geometric_normals_[i].dot(current[i]) < 0.0f) geometric_normals_[i] = -geometric_normals_[i];
    });
  }
  return geometric_normals_;
}

std::vector<Eigen::Vector3f> ScanContext::unoriented_normals() {
  ++builds_.normal_estimations;
  return unoriented_pca_normals(shape_.positions, graph());
}

void ScanContext::set_normals(std::vector<Eigen::Vector3f> normals, NormalSource source) {
  check_size(normals.size(), size(), "normals");
  shape_.normals = std::move(normals);
  normal_source_ = source;
}

void ScanContext::move_points(PositionVector positions, std::vector<Eigen::Vector3f> normals, NormalSource source) {
  check_size(positions.size(), size(), "positions");
  check_size(normals.size(), size(), "normals");
  if (tree_) tree_->move_points(positions);
  shape_.positions = std::move(positions);
  set_normals(std::move(normals), source);
  geometric_normals_.clear();
  spacing_ = -1.0;
  noise_.reset();
}

}  // namespace scanfit
