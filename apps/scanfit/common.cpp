#include "common.h"

#include <unistd.h>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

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

void Run::describe_input(const ScanContext& context, double spacing) {
  report_["input"] = {{"points", context.input_size()}, {"faces", context.shape().triangles.size()}};
  report_["spacing"] = spacing;
  if (context.merged_duplicates() > 0) report_["duplicate_points"] = context.merged_duplicates();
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

void map_large_blocks_alone(int mebibytes) {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, mebibytes << 20);
#else
  (void)mebibytes;
#endif
}

std::size_t peak_rss_bytes() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return static_cast<std::size_t>(std::stoull(line.substr(6))) * 1024;
  }
  return 0;
}

namespace {

// What the points lack to span a surface: "" when they do. Two passes, O(n): the point farthest
// from the first, then the one farthest from the line through both.
std::string surface_shortfall(std::span<const Eigen::Vector3f> points, std::size_t read) {
  if (read == 1) return "1 point";
  const Eigen::Vector3d first = points[0].cast<double>();
  Eigen::Vector3d far = first;
  for (const Eigen::Vector3f& p : points)
    if ((p.cast<double>() - first).squaredNorm() > (far - first).squaredNorm()) far = p.cast<double>();
  const double length = (far - first).norm();
  if (length == 0.0) return fmt::format("all {} points are at one position", read);
  const Eigen::Vector3d axis = (far - first) / length;
  double off_line = 0.0;
  for (const Eigen::Vector3f& p : points) {
    const Eigen::Vector3d d = p.cast<double>() - first;
    off_line = std::max(off_line, (d - d.dot(axis) * axis).norm());
  }
  // Float positions round at 6e-8 of their size: points written on a line sit within a few of those
  // of it, while any scanned surface is wider than a millionth of its length.
  constexpr double k_line_width = 1e-6;
  if (off_line <= k_line_width * (length + first.norm())) return fmt::format("all {} points lie on a line", read);
  return "";
}

}  // namespace

ScanContext read_context(const Run& run, const std::string& path, Needs needs, const ContextParams& params,
                         const std::optional<Eigen::Vector3d>& origin) {
  ReadResult read = read_shape(path);
  const std::string& reason = read.info.empty_reason;
  if (read.shape.size() == 0) throw InputError::at(path, "", reason.empty() ? "no points" : "no points (" + reason + ")");
  if (origin) read.shape.set_origin(*origin);
  ScanContext context(std::move(read.shape), params);
  if (needs == Needs::Surface) {
    if (const std::string shortfall = surface_shortfall(context.positions(), context.input_size()); !shortfall.empty())
      throw InputError::at(path, "",
                           shortfall + "; " + run.command() + " needs a surface (3 or more points not on one line)");
  }
  return context;
}

}  // namespace scanfit::cli
