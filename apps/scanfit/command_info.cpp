// scanfit info IN: what a file holds, as JSON on stdout.

#include <iostream>

#include "common.h"
#include "scanfit/io/read.h"
#include "scanfit/neighbors/spacing.h"

namespace scanfit::cli {
namespace {

struct InfoOptions {
  std::string input;
  CommonOptions common;
};

nlohmann::json describe(const ReadResult& read, double spacing) {
  const Shape& shape = read.shape;
  nlohmann::json properties = nlohmann::json::array();
  const std::string coordinate_type(scalar_name(shape.double_coordinates ? ScalarType::Float64 : ScalarType::Float32));
  for (const char* name : {"x", "y", "z"}) properties.push_back({{"name", name}, {"type", coordinate_type}});
  if (shape.has_normals()) {
    for (const char* name : {"nx", "ny", "nz"}) properties.push_back({{"name", name}, {"type", "float"}});
  }
  for (const Attribute& a : shape.attributes)
    properties.push_back({{"name", a.name()}, {"type", std::string(scalar_name(a.type()))}});
  // In the input's frame, from the file's own values where they are kept.
  BoundingBox box;
  for (std::size_t v = 0; v < shape.size(); ++v) box.extend(shape.coordinate(v));
  nlohmann::json bbox = nullptr;
  if (!box.empty())
    bbox = {{"min", {box.min.x(), box.min.y(), box.min.z()}}, {"max", {box.max.x(), box.max.y(), box.max.z()}}};
  nlohmann::json info = {{"format", std::string(format_name(read.info.format))},
                         {"encoding", read.info.encoding},
                         {"points", shape.size()},
                         {"faces", shape.triangles.size()},
                         {"properties", properties},
                         {"bbox", bbox},
                         {"origin", {shape.origin.x(), shape.origin.y(), shape.origin.z()}},
                         {"spacing", spacing},
                         {"degenerate_faces", read.info.degenerate_faces},
                         {"polygons_triangulated", read.info.polygons_triangulated},
                         {"nonfinite_points", read.info.nonfinite_points},
                         {"welded_vertices", read.info.welded_vertices},
                         {"warnings", read.info.warnings}};
  return info;
}

}  // namespace

void add_info_command(CLI::App& root) {
  auto options = std::make_shared<InfoOptions>();
  CLI::App* command =
      root.add_subcommand("info",
                          "Print what a scan or mesh file holds, as JSON.\n"
                          "On stdout: format, points, faces, properties (names and types), bbox (in the\n"
                          "file's own frame), spacing, what the reader dropped, and `origin`: the point\n"
                          "scanfit measures positions from (0 0 0 unless the coordinates are far from 0 for\n"
                          "the scan's size; outputs are in the file's frame all the same). The cheapest way\n"
                          "to check that a file reads.\n"
                          "Example: scanfit info scan.ply");
  command->add_option("IN", options->input, "scan or mesh (ply, stl, obj, off, xyz/pts/asc/txt, pcd)")->required();
  add_common_options(*command, options->common);
  command->callback([options] {
    Run run("info", options->common);
    const ReadResult read = read_shape(options->input);
    const double spacing = mean_spacing(read.shape);
    const nlohmann::json info = describe(read, spacing);
    std::cout << info.dump(2) << '\n';
    run.describe_input(read.shape, spacing);
    run.report().update(info);
    run.finish();
  });
}

}  // namespace scanfit::cli
