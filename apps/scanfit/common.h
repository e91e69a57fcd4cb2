#pragma once
// Shared plumbing of the CLI commands: common options, the JSON report, progress, length values.

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "scanfit/core/length.h"
#include "scanfit/core/parallel.h"
#include "scanfit/geometry/shape.h"
#include "scanfit/io/read.h"
#include "scanfit/neighbors/scan_context.h"

namespace scanfit::cli {

//! Options every command takes.
struct CommonOptions {
  std::string report;       // --report FILE.json
  std::size_t threads = 0;  // --threads N, 0 = all cores
  bool quiet = false;       // --quiet
  bool progress = false;    // --progress: show progress even when stderr is not a terminal
};

//! Adds --report, --threads, --quiet, --progress to a command.
void add_common_options(CLI::App& command, CommonOptions& options);

//! Adds a length option (parse_length(); a bad value is a usage error); the help text says both forms are accepted.
CLI::Option* add_length_option(CLI::App& command, const std::string& name, Length& target, const std::string& help);

//! What a command is running under: thread limit, progress policy, the report being built.
class Run {
 public:
  Run(std::string command, const CommonOptions& options);

  const std::string& command() const { return command_; }
  nlohmann::json& report() { return report_; }
  bool show_progress() const { return show_progress_; }
  bool quiet() const { return options_.quiet; }
  //! Records input size and spacing in the report (every report has them).
  void describe_input(const Shape& shape, double spacing);
  //! The same for a scan read into a context: the points read, and `duplicate_points` where the
  //! context merged them.
  void describe_input(const ScanContext& context, double spacing);
  //! A line on stderr unless --quiet (never results: those go to stdout or files).
  void note(const std::string& line) const;
  //! Fills `seconds`, `threads`, `peak_rss_bytes` and writes the report if --report was given.
  void finish();

 private:
  std::string command_;
  CommonOptions options_;
  ThreadLimit limit_;
  bool show_progress_;
  std::chrono::steady_clock::time_point start_;
  nlohmann::json report_;
};

//! Percentage progress on stderr, redrawn in place; silent when disabled.
class Progress {
 public:
  Progress(const Run& run, std::string label);
  ~Progress();
  void update(double fraction);
  //! A stage's `progress` parameter that updates this (it must outlive the stage).
  std::function<void(double)> callback() {
    return [this](double fraction) { update(fraction); };
  }

 private:
  bool enabled_;
  std::string label_;
  int shown_ = -1;
};

//! Peak resident set size of this process (VmHWM), bytes; 0 where /proc is unavailable.
std::size_t peak_rss_bytes();

//! From here on, blocks of `mebibytes` and more (per-point arrays of large scans) are mapped on
//! their own and given back when freed (glibc; elsewhere nothing). glibc's default raises the
//! threshold after each such free, so a later stage's arrays land in the heap beside the freed
//! ones and the peak grows by what the earlier stage left. For the commands whose stages free
//! large arrays before others allocate theirs; the lower the threshold, the more pages are zeroed
//! afresh (time) instead of reused.
void map_large_blocks_alone(int mebibytes);

// One registration function per command file.
void add_info_command(CLI::App& root);
void add_generate_command(CLI::App& root);
void add_pipeline_command(CLI::App& root);

}  // namespace scanfit::cli
