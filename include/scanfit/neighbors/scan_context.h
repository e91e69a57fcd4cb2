#pragma once
//! \file
//! \brief The scan every stage shares: its points and what is derived from them once (kd-tree,
//! neighbour graph, normals with their provenance, spacing, noise), computed on first request and
//! kept (geometry-central's requireNormals() is the model). A stage asks the context and never
//! rebuilds what it holds; `builds()` counts what was built, so a run can show it built each once.

#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "scanfit/analysis/noise.h"
#include "scanfit/geometry/shape.h"
#include "scanfit/neighbors/duplicates.h"
#include "scanfit/neighbors/graph.h"

namespace scanfit {

class KdTree;

//! \brief Where the context's normals came from.
enum class NormalSource : std::uint8_t {
  None,       //!< none yet (asked for, they are estimated: Mesh or Pca)
  File,       //!< read with the scan
  Mesh,       //!< angle-weighted over the faces
  Pca,        //!< PCA over the cloud's neighbour graph, oriented consistently
  Smoothing,  //!< the fitted surfaces' normals of smooth()
  Analysis,   //!< the quadric fits' normals of analyze()
};
//! \brief "none", "file", "mesh", "pca", "smoothing", "analysis" (the report's spelling).
std::string_view normal_source_name(NormalSource source);

//! \brief What a context has built: a run reports it to show that nothing was built twice.
struct ContextBuilds {
  std::size_t kd_trees = 0;
  std::size_t neighbor_graphs = 0;
  std::size_t normal_estimations = 0;  //!< angle-weighted or PCA normal fields
};

struct ContextParams {
  std::size_t cloud_k = 12;  //!< neighbours per point in a cloud's graph (symmetric k-NN), >= 1
  //! false: done_with_kd_tree() frees the tree (a one-stage command that needs the memory after)
  bool keep_kd_tree = true;
  //! false: done_with_graph() frees the graph (a one-stage command whose stage needs the graph only
  //! for the normals)
  bool keep_graph = true;
  //! true: the stages see the points in one spatially coherent (Morton) order, computed once, so
  //! that neither their speed nor their results depend on the file's order (find_distinct_points());
  //! a cloud's coinciding points (exact and near duplicates) become one, so that no neighbourhood
  //! holds thousands of copies of a point. A mesh's vertices are reordered only (its faces join
  //! them). Every per-point result is then in that order: at_input_points() and
  //! restore_input_points() give the input's points back in the input's order.
  bool spatial_order = false;
};

//! \brief A scan and its derived data. Not thread-safe: stages request what they need from the
//! calling thread, then read it from their parallel loops.
class ScanContext {
 public:
  //! \throw InputError when cloud_k is 0, or the points span more than 1e18 model units (the
  //! kd-tree's float squared distances would overflow).
  explicit ScanContext(Shape shape, const ContextParams& params = {});
  ~ScanContext();
  ScanContext(ScanContext&&) noexcept;
  ScanContext& operator=(ScanContext&&) noexcept;

  //! \brief The scan the stages work on: positions, faces, attributes and the current normals
  //! (normals()' once asked); with ContextParams::spatial_order, its distinct points in Morton order.
  const Shape& shape() const { return shape_; }
  //! \brief A shape over shape()'s points (a stage's output) at the input's points, in the input's
  //! order: each input point with its distinct point's position, normal and attributes, but for the
  //! attribute columns that still hold the input's values, which keep each point's own (duplicates
  //! may differ in colour); faces renumbered, origin kept.
  //! \throw InputError when `shape` has another size than size().
  Shape at_input_points(const Shape& shape) const;
  //! \brief Makes shape() at_input_points(shape()) once the stages are done: the scan at the input's
  //! points, with the stages' results. What was derived from the distinct points (kd-tree, graph,
  //! spacing, noise) is dropped, to be derived again from the input's points if asked.
  void restore_input_points();
  //! \brief Points read, and how many of them were merged into another (ContextParams::spatial_order)
  //! until restore_input_points().
  std::size_t input_size() const { return distinct_.distinct_of.empty() ? size() : distinct_.distinct_of.size(); }
  std::size_t merged_duplicates() const { return distinct_.distinct_of.empty() ? 0 : distinct_.merged(); }
  std::span<const Eigen::Vector3f> positions() const { return shape_.positions; }
  std::size_t size() const { return shape_.size(); }
  bool is_mesh() const { return shape_.is_mesh(); }
  //! \brief Where stages write their per-vertex results (CLI.md's properties).
  AttributeSet& attributes() { return shape_.attributes; }

  //! \brief A kd-tree of the positions; after move_points() the same tree answers for the moved ones.
  const KdTree& kd_tree();
  //! \brief A stage is done with the kd-tree: freed unless the context keeps it; asked again, it is rebuilt.
  void done_with_kd_tree();
  //! \brief The graph the stages walk: the mesh's one-ring, or a cloud's symmetric k-NN graph
  //! (neighbor_graph()); kept through move_points() (smoothing moves points far less than the spacing).
  const NeighborGraph& graph();
  //! \brief Whether graph() is built (a stage that needs only some of its edges may do without).
  bool has_graph() const { return has_graph_; }
  //! \brief A cloud's graph() is the symmetric closure of these rows: each point's cloud_k nearest
  //! (KdTree::knn_all()), n x width, without building the graph. For a mesh, empty.
  std::vector<std::uint32_t> cloud_rows();
  //! \brief A stage is done with the graph: freed unless the context keeps it; asked again, it is rebuilt.
  void done_with_graph();
  //! \brief Mean spacing (mean_spacing()), from the graph or the kd-tree the context already has.
  double spacing();
  //! \brief The noise estimate (estimate_noise()) of the current positions.
  const NoiseEstimate& noise();

  //! \brief Unit normals, one per point: the current ones (file, smoothing, analysis), else
  //! estimated from the geometry (geometric_normals()).
  std::span<const Eigen::Vector3f> normals();
  NormalSource normal_source() const { return normal_source_; }
  //! \brief Normals estimated from the geometry itself: angle-weighted for a mesh, PCA over graph()
  //! for a cloud, oriented consistently and turned to agree with the file's where it has them (a
  //! scan's stored normals may come from elsewhere). The normals() themselves unless those came from
  //! the file or a stage.
  std::span<const Eigen::Vector3f> geometric_normals();
  //! \brief Unoriented PCA normals over graph() for a stage that orients them its own way (a
  //! cloud's analysis, through its fits); counted as an estimation, not kept.
  std::vector<Eigen::Vector3f> unoriented_normals();
  //! \brief Replaces the normals (a stage's better ones).
  //! \throw InputError when there is not one per point.
  void set_normals(std::vector<Eigen::Vector3f> normals, NormalSource source);
  //! \brief Moves the points (smoothing) and sets their normals: the graph is kept, the kd-tree
  //! answers for the new positions (KdTree::move_points()), spacing and noise are measured again.
  //! \throw InputError when the sizes differ from size().
  void move_points(PositionVector positions, std::vector<Eigen::Vector3f> normals, NormalSource source);

  const ContextBuilds& builds() const { return builds_; }

 private:
  Shape shape_;
  ContextParams params_;
  DistinctPoints distinct_;        // empty unless the points were reordered or merged
  AttributeSet input_attributes_;  // the input's columns, per input point, once merged
  NormalSource normal_source_ = NormalSource::None;
  std::unique_ptr<KdTree> tree_;
  NeighborGraph graph_;
  bool has_graph_ = false;
  std::vector<Eigen::Vector3f> geometric_normals_;  // only when normals() are not geometric themselves
  double spacing_ = -1.0;                           // < 0: not yet measured
  std::unique_ptr<NoiseEstimate> noise_;
  ContextBuilds builds_;

  std::vector<Eigen::Vector3f> estimate_normals();
};

}  // namespace scanfit
