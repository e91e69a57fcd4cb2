// Whether the mesh method's regions depend on how a part lies and how it is tessellated: the part
// in the 24 axis-aligned rotations (at x1 and x5.24 in turn), on its own tessellation and on two
// remeshes of it (tests/common/remesh.h: at the mean edge length and at 0.7x it), each through the
// CLI's path (points in the scan context's spatial order). Prints a row per tessellation: region
// counts (least, most, against the file as read) and the share of feature edges (over 45 degrees)
// a region crosses, worst and median.
//
// Usage: segment_invariance MESH   (e.g. ../shared/data/cad_meshes/fandisk.off)

#include <algorithm>
#include <cstdio>
#include <exception>
#include <vector>

#include "common/mesh_edges.h"
#include "common/poses.h"
#include "common/remesh.h"
#include "scanfit/analysis/analyze.h"
#include "scanfit/io/read.h"
#include "scanfit/neighbors/scan_context.h"
#include "scanfit/segmentation/segment_mesh.h"

namespace {

using namespace scanfit;

struct Figures {
  std::size_t regions = 0;
  double crossed_share = 0.0;
};

Figures segmented(Shape shape) {
  ScanContext context(std::move(shape), {.spatial_order = true});
  const AnalyzeResult analysis = analyze(context, {});
  const MeshSegmentResult r = segment_mesh(context, analysis, {});
  const test::Crossings c = test::crossed_feature_edges(context.shape(), r.region);
  return {r.regions.size(), double(c.crossed) / double(std::max<std::size_t>(c.features, 1))};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: segment_invariance MESH\n");
    return 1;
  }
  try {
    const Shape mesh = read_shape(argv[1]).shape;
    const double mean_edge = test::mean_edge_length(mesh);
    const Figures reference = segmented(mesh);
    std::printf("%s as read: %zu regions, %.1f%% of feature edges crossed\n", argv[1], reference.regions,
                100.0 * reference.crossed_share);
    std::printf(
        "| tessellation | vertices | poses | regions (least-most) | off the file's, worst | crossed, median | crossed, "
        "worst |\n");
    std::printf("|---|---|---|---|---|---|---|\n");
    const struct {
      const char* name;
      double relative_length;  // 0: the file's own tessellation
    } tessellations[] = {{"as read", 0.0}, {"remeshed at the mean edge", 1.0}, {"remeshed at 0.7x", 0.7}};
    for (const auto& t : tessellations) {
      const Shape shape = t.relative_length > 0.0 ? test::remesh(mesh, {t.relative_length * mean_edge, 30.0, 6}) : mesh;
      std::vector<std::size_t> counts;
      std::vector<double> crossed;
      for (const test::Pose& pose : test::axis_poses()) {
        const Figures f = segmented(test::posed(shape, pose));
        counts.push_back(f.regions);
        crossed.push_back(f.crossed_share);
      }
      const auto [least, most] = std::minmax_element(counts.begin(), counts.end());
      const double off = std::max(double(reference.regions) - double(*least), double(*most) - double(reference.regions)) /
                         double(reference.regions);
      std::sort(crossed.begin(), crossed.end());
      std::printf("| %s | %zu | %zu | %zu-%zu | %.0f%% | %.1f%% | %.1f%% |\n", t.name, shape.size(), counts.size(), *least,
                  *most, 100.0 * off, 100.0 * crossed[crossed.size() / 2], 100.0 * crossed.back());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "segment_invariance: %s\n", e.what());
    return 1;
  }
  return 0;
}
