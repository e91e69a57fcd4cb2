// scanfit: the command-line program. Each command lives in its own file; this one dispatches and
// maps failures to exit codes (0 success, 1 bad input or failed run, 2 bad usage, 130 and 143
// interrupted by SIGINT and SIGTERM).

#include <signal.h>
#include <unistd.h>

#include <csignal>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <string_view>
#include <utility>
#include <vector>

#if defined(__linux__)
#include <malloc.h>
#endif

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

// Freed memory stays with the process for the next allocation instead of going back to the
// kernel: every stage allocates and frees per-point arrays many times, and a fresh page costs a
// fault and a clear (about 2 ms per MB on the 2-core virtual machines we measure on; smoothing 1M
// points 3.8 -> 3.5 s). The peak grows little (each thread's arena keeps its own: 6 MB on
// segmenting 1M points).
void keep_freed_memory() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest: bigger blocks are always mapped afresh
  mallopt(M_TRIM_THRESHOLD, std::numeric_limits<int>::max());
  mallopt(M_TOP_PAD, 64 << 20);
#endif
}

//! Lists each command with the first line of its description (as git and cmake do); the whole text
//! stays in `scanfit <command> --help`.
class CommandListFormatter : public CLI::Formatter {
 public:
  CommandListFormatter() {
    column_width(16);
    label("SUBCOMMAND", "COMMAND");
  }
  std::string make_subcommand(const CLI::App* command) const override {
    const std::string& text = command->get_description();
    std::ostringstream out;
    CLI::detail::format_help(out, command->get_name(), text.substr(0, text.find('\n')), get_column_width());
    return out.str();
  }
};

}  // namespace

int main(int argc, char** argv) {
  handle_interrupts();
  keep_freed_memory();
  CLI::App app{
      "scanfit: noisy 3D scans to fair, tolerance-bounded surfaces.\n"
      "Smooth, analyse curvature and sharp edges, segment into fitted surfaces, stitch them C0,\n"
      "reconstruct, export to CAD and render. Run `scanfit <command> --help` for each command.",
      "scanfit"};
  app.set_version_flag("--version", std::string("scanfit ") + SCANFIT_VERSION);
  app.require_subcommand(1);
  app.fallthrough(false);
  namespace cli = scanfit::cli;
  const std::pair<const char*, std::vector<void (*)(CLI::App&)>> groups[] = {
      {"The whole job", {cli::add_pipeline_command}},
      {"Stages, one at a time",
       {cli::add_smooth_command, cli::add_analyze_command, cli::add_segment_command, cli::add_fit_command,
        cli::add_stitch_command, cli::add_reconstruct_command, cli::add_export_command}},
      {"Looking at the result",
       {cli::add_render_command, cli::add_view_command, cli::add_compare_command, cli::add_info_command}},
      {"Scans with a known truth", {cli::add_generate_command}},
  };
  for (const auto& [group, add_commands] : groups) {
    for (const auto add_command : add_commands) {
      add_command(app);
      app.get_subcommands({}).back()->group(group);
    }
  }
  // Set after the commands are added: each command keeps the formatter it was created with.
  app.formatter(std::make_shared<CommandListFormatter>());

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
