#include "common.h"

#include <unistd.h>

#include <fstream>
#include <exception>
#include <iostream>
#include <thread>

#include <fmt/core.h>

#include "scanfit/core/errors.h"
#include "scanfit/io/write.h"
#include "stages.h"

namespace scanfit::cli {

void add_common_options(CLI::App& command, CommonOptions& options) {
  command.add_option("--report", options.report, "write a JSON summary of the run to this file");
  command.add_option("--threads", options.threads, "worker threads (default: all cores); results do not depend on it")
      ->check(CLI::Range(0, 4096));
  command.add_flag("--quiet,-q", options.quiet, "no progress or notes on stderr");
  command.add_flag("--progress", options.progress, "show progress even when stderr is not a terminal");
}

CLI::Option* add_length_option(CLI::App& command, const std::string& name, Length& target, const std::string& help) {
  return command
      .add_option_function<std::string>(
          name,
          [&target](const std::string& text) {
            try {
              target = parse_length(text);
            } catch (const InputError& e) {
              throw CLI::ValidationError(e.what());
            }
          },
          help + " (model units, or a multiple of the mean spacing like 3x)")
      ->type_name("LENGTH");
}

Run::Run(std::string command, const CommonOptions& options)
    : command_(std::move(command)),
      options_(options),
      limit_(options.threads),
      show_progress_(!options.quiet && (options.progress || isatty(STDERR_FILENO))),
      start_(std::chrono::steady_clock::now()) {
  report_["command"] = command_;
  report_["input"] = {{"points", 0}, {"faces", 0}};
  report_["spacing"] = 0.0;
}

void Run::describe_input(const Shape& shape, double spacing) {
  report_["input"] = {{"points", shape.size()}, {"faces", shape.triangles.size()}};
  report_["spacing"] = spacing;
}

void Run::note(const std::string& line) const {
  if (!options_.quiet) std::cerr << line << '\n';
}

void Run::finish() {
  report_["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  report_["threads"] = ThreadLimit::current();
  report_["peak_rss_bytes"] = peak_rss_bytes();
  if (!options_.report.empty()) write_text_file(options_.report, report_.dump(2) + "\n");
}

Progress::Progress(const Run& run, std::string label) : enabled_(run.show_progress()), label_(std::move(label)) {}

Progress::~Progress() {
  // Unwinding from an error: end the line, but do not claim the work was done.
  if (enabled_ && shown_ >= 0) std::cerr << '\r' << label_ << (std::uncaught_exceptions() > 0 ? "\n" : ": done   \n");
}

void Progress::update(double fraction) {
  if (!enabled_) return;
  const int percent = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * 100.0);
  if (percent == shown_) return;
  shown_ = percent;
  std::cerr << '\r' << label_ << ": " << percent << "%" << std::flush;
}

std::size_t peak_rss_bytes() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return static_cast<std::size_t>(std::stoull(line.substr(6))) * 1024;
  }
  return 0;
}

ScanContext read_context(const std::string& path, const ContextParams& params) {
  return ScanContext(read_shape(path).shape, params);
}

}  // namespace scanfit::cli
