// scanfit export S.json OUT.step|OUT.igs --scan IN: the trimmed surface model as a CAD file.

#include <algorithm>
#include <string>

#include <fmt/core.h>

#include "common.h"
#include "scanfit/core/errors.h"
#include "scanfit/fitting/surface_json.h"
#include "scanfit/io/write.h"
#include "stages.h"

namespace scanfit::cli {
namespace {

struct ExportOptions {
  std::string surfaces;
  std::string output;
  std::string scan;
  std::string mesh;
  std::string units = "mm";
  Length tolerance;
  double cell_spacings = 3.0;
  bool ascii = false;
  CommonOptions common;
};

void run_export(const ExportOptions& options) {
  Run run("export", options.common);
  if (options.scan.empty())
    throw InputError::at(options.output, "",
                         "export needs --scan, the segmented scan (with `region`) the surfaces were fitted to: its "
                         "regions trim the faces");
  ScanContext context = read_context(run, options.scan, Needs::Points, {.spatial_order = true});
  SurfaceModel model;
  model.surfaces = read_surfaces_json(options.surfaces, context.shape().origin);
  if (model.surfaces.empty()) throw InputError::at(options.surfaces, "", "no surfaces in the file");
  check_one_surface_per_region(model.surfaces, options.surfaces);
  const double spacing = context.spacing();
  run.describe_input(context, spacing);
  model.region = read_segments(run, context.shape(), options.scan);
  for (const SurfaceEntry& entry : model.surfaces) model.distance = std::max(model.distance, entry.tolerance);

  CadParams params{.tolerance = options.tolerance.resolve(spacing), .cell_spacings = options.cell_spacings};
  Progress progress(run, "export");
  params.progress = progress.callback();
  const CadModel cad = build_cad_model(context, model, params);
  run.report().update(export_report(cad.summary()));
  write_cad(cad, options.output, options.units);
  if (!options.mesh.empty()) {
    const Tessellation tessellation = tessellate(cad);
    run.report()["unmeshed_regions"] = tessellation.unmeshed_regions;
    if (!tessellation.unmeshed_regions.empty())
      run.note(fmt::format("export: {} face(s) could not be triangulated and are missing from {}",
                           tessellation.unmeshed_regions.size(), options.mesh));
    write_shape(tessellation.mesh, options.mesh, {.ascii = options.ascii});
  }
  const CadSummary& s = cad.summary();
  run.note(fmt::format("export: {} faces, {} shared edges, {} free edges, largest seam gap {:.3g}{}; wrote {}", s.faces,
                       s.shared_edges, s.free_edges, s.max_seam_gap, s.valid ? "" : " (OCCT finds the shell invalid)",
                       options.output));
  run.finish();
}

}  // namespace

void add_export_command(CLI::App& root) {
  auto options = std::make_shared<ExportOptions>();
  CLI::App* command = root.add_subcommand(
      "export",
      "Write the surface model as a CAD file (STEP or IGES) with trimmed faces that share their edges.\n"
      "STEP (.step, .stp) or IGES (.igs, .iges), a file a designer can open.\n"
      "Planes, spheres, cylinders and cones are written as analytic surfaces, Bezier patches and splines\n"
      "as B-spline surfaces with their own knots and control points. Each region's surface is trimmed by\n"
      "the region's boundary: where two regions meet, both faces share one edge, the curve where their\n"
      "two surfaces meet (three at a corner); the scan's own border stays a free edge. The faces form\n"
      "one shell. The regions are laid on the scan's mesh, or for a point cloud on a reconstruction of\n"
      "it with cells of --cell spacings. Report keys: faces, shared_edges, free_edges, max_seam_gap\n"
      "(the largest distance sum of the two surfaces along a seam), valid (OpenCASCADE's check).\n"
      "Example: scanfit segment scan.ply seg.ply --surfaces s.json && scanfit stitch seg.ply s.json st.ply st.json\n"
      "         scanfit export st.json model.step --scan st.ply --mesh model.ply");
  command->add_option("S.json", options->surfaces, "surfaces (from `segment`, `fit` or `stitch`)")->required();
  command->add_option("OUT", options->output, "CAD file: .step, .stp, .igs or .iges")->required();
  command->add_option("--scan", options->scan, "the segmented scan the surfaces belong to (with `region`)");
  command->add_option("--mesh", options->mesh, "also write the trimmed faces tessellated (PLY, with `region`)");
  command->add_option("--units", options->units, "length unit of the coordinates, written into the file (default mm)")
      ->check(CLI::IsMember({"mm", "cm", "m", "inch", "foot", "um"}));
  add_length_option(*command, "--tolerance", options->tolerance,
                    "seam and edge tolerance (default: the surfaces' G0 threshold, else 3x the noise)");
  command->add_option("--cell", options->cell_spacings, "a cloud's mesh cell, in mean spacings (default 3)")
      ->check(CLI::PositiveNumber);
  command->add_flag("--ascii", options->ascii, "ascii PLY for --mesh");
  add_common_options(*command, options->common);
  command->callback([options] { run_export(*options); });
}

}  // namespace scanfit::cli
