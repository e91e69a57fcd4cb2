// scanfit: the command-line program. Each command lives in its own file; this one dispatches and
// maps failures to exit codes (0 success, 1 bad input or failed run, 2 bad usage, 130 and 143
// interrupted by SIGINT and SIGTERM).

#include <signal.h>
#include <unistd.h>

#include <csignal>
#include <iostream>
#include <string_view>

#include <CLI/CLI.hpp>

#include "common.h"
#include "scanfit/core/errors.h"
#include "scanfit/io/write.h"
#include "stages.h"

namespace {

// Ctrl-C or a scheduler's SIGTERM while a file is written: the temporary goes, the previous file
// stays (CLI.md: whole or not at all). Only async-signal-safe calls: unlink, write, _exit.
extern "C" void on_interrupt(int signal) {
  scanfit::remove_temporary_files();
  constexpr std::string_view k_sigint = "error: interrupted (SIGINT); no output was left half-written\n";
  constexpr std::string_view k_sigterm = "error: terminated (SIGTERM); no output was left half-written\n";
  const std::string_view message = signal == SIGINT ? k_sigint : k_sigterm;
  [[maybe_unused]] const ssize_t ignored = ::write(STDERR_FILENO, message.data(), message.size());
  ::_exit(128 + signal);
}

void handle_interrupts() {
  struct sigaction action {};
  action.sa_handler = on_interrupt;
  sigemptyset(&action.sa_mask);
  for (const int signal : {SIGINT, SIGTERM}) sigaction(signal, &action, nullptr);
}

}  // namespace

int main(int argc, char** argv) {
  handle_interrupts();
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
