// scanfit: the command-line program. Each command lives in its own file; this one dispatches and
// maps failures to exit codes (0 success, 1 bad input or failed run, 2 bad usage).

#include <iostream>

#include <CLI/CLI.hpp>

#include "common.h"
#include "stages.h"
#include "scanfit/core/errors.h"

int main(int argc, char** argv) {
  CLI::App app{
      "scanfit: noisy 3D scans to fair, tolerance-bounded surfaces.\n"
      "Smooth, analyse curvature and sharp edges, segment into fitted surfaces, stitch them C0,\n"
      "reconstruct and render. Run `scanfit <command> --help` for each command.",
      "scanfit"};
  app.set_version_flag("--version", std::string("scanfit ") + SCANFIT_VERSION);
  app.require_subcommand(1);
  app.fallthrough(false);
  scanfit::cli::add_info_command(app);
  scanfit::cli::add_generate_command(app);
  scanfit::cli::add_smooth_command(app);
  scanfit::cli::add_analyze_command(app);
  scanfit::cli::add_segment_command(app);
  scanfit::cli::add_fit_command(app);
  scanfit::cli::add_stitch_command(app);
  scanfit::cli::add_reconstruct_command(app);
  scanfit::cli::add_export_command(app);
  scanfit::cli::add_render_command(app);
  scanfit::cli::add_compare_command(app);
  scanfit::cli::add_view_command(app);
  scanfit::cli::add_pipeline_command(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const scanfit::Error& e) {  // every failure the library reports: bad input, a failed fit, no GL
    std::cerr << "error: " << e.what() << '\n';
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "error: out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
