// Peer comparison of curvature estimation: scanfit's estimate_curvature (defaults: quadric fits
// around centres, blended at every vertex) against CGAL's Monge jet fitting (degree 2 fit, degree 2
// Monge form) at every vertex over the same neighbours (the points within scanfit's radius), on the
// noisy sphere and torus clouds of the analysis tests (noise 0.05, spacing 1). Prints the median
// relative errors of k1 and k2 against the analytic truth, wall and CPU seconds.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <vector>

#include <CGAL/Monge_via_jet_fitting.h>
#include <CGAL/Simple_cartesian.h>
#include <fmt/core.h>

#include "analysis/analytic_shapes.h"
#include "scanfit/analysis/curvature.h"
#include "scanfit/analysis/percentile.h"
#include "scanfit/core/parallel.h"
#include "scanfit/neighbors/kdtree.h"

namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Fitter = CGAL::Monge_via_jet_fitting<Kernel>;
using Clock = std::chrono::steady_clock;

struct Timed {
  double wall = 0.0, cpu = 0.0;
};

struct Errors {
  double k1 = 0.0, k2 = 0.0;
};

Errors median_errors(std::span<const double> k1, std::span<const double> k2, const std::vector<scanfit::test::Truth>& truth) {
  std::vector<double> e1, e2;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (!std::isfinite(k1[i])) continue;
    const double scale = std::max(std::abs(truth[i].k1), std::abs(truth[i].k2));
    e1.push_back(std::abs(k1[i] - truth[i].k1) / scale);
    e2.push_back(std::abs(k2[i] - truth[i].k2) / scale);
  }
  return {scanfit::percentile(std::move(e1), 50.0), scanfit::percentile(std::move(e2), 50.0)};
}

template <class Fn>
Timed time(Fn&& fn) {
  const auto wall = Clock::now();
  const std::clock_t cpu = std::clock();
  fn();
  return {std::chrono::duration<double>(Clock::now() - wall).count(), double(std::clock() - cpu) / CLOCKS_PER_SEC};
}

void compare(const scanfit::test::Analytic& shape) {
  std::vector<scanfit::test::Truth> truth;
  const scanfit::Shape scan = scanfit::test::sample(shape, false, truth, 0.05);
  const std::size_t n = scan.size();

  scanfit::CurvatureResult ours;
  const Timed ours_time = time([&] { ours = scanfit::estimate_curvature(scan); });
  std::vector<double> k1(n, NAN), k2(n, NAN);
  for (std::size_t i = 0; i < n; ++i)
    if (ours.fitted[i]) {
      k1[i] = ours.k1[i];
      k2[i] = ours.k2[i];
    }
  const Errors ours_errors = median_errors(k1, k2, truth);

  // CGAL over the same balls; its Monge normal is oriented by the true normal, so that the signs
  // follow scanfit's convention (a sphere with outward normals has k = -1/r).
  std::vector<double> c1(n, NAN), c2(n, NAN);
  const Timed cgal_time = time([&] {
    const scanfit::KdTree tree(scan.positions);
    scanfit::parallel_for_chunks(n, [&](std::size_t begin, std::size_t end) {
      std::vector<scanfit::Neighbor> ball;
      std::vector<Kernel::Point_3> points;
      for (std::size_t i = begin; i < end; ++i) {
        tree.radius(scan.positions[i], static_cast<float>(ours.radius), ball);
        if (ball.size() < 6) continue;
        points.clear();
        for (const scanfit::Neighbor& nb : ball) {
          const Eigen::Vector3f& p = scan.positions[nb.index];
          points.emplace_back(p.x(), p.y(), p.z());
        }
        Fitter fitter;
        Fitter::Monge_form form = fitter(points.begin(), points.end(), 2, 2);
        const Eigen::Vector3d& normal = truth[i].normal;
        form.comply_wrt_given_normal(Kernel::Vector_3(normal.x(), normal.y(), normal.z()));
        c1[i] = std::max(form.principal_curvatures(0), form.principal_curvatures(1));
        c2[i] = std::min(form.principal_curvatures(0), form.principal_curvatures(1));
      }
    }, 64);
  });
  const Errors cgal_errors = median_errors(c1, c2, truth);

  fmt::print("| {} cloud, {} points, radius {:.2f} | scanfit estimate_curvature | {:.4f} / {:.4f} | {:.2f} | {:.2f} |\n",
             shape.name, n, ours.radius, ours_errors.k1, ours_errors.k2, ours_time.wall, ours_time.cpu);
  fmt::print("| | CGAL Monge_via_jet_fitting (2, 2), same balls | {:.4f} / {:.4f} | {:.2f} | {:.2f} |\n",
             cgal_errors.k1, cgal_errors.k2, cgal_time.wall, cgal_time.cpu);
}

}  // namespace

int main() {
  fmt::print("| shape | method | median rel. error k1 / k2 | wall s | CPU s |\n| --- | --- | --- | --- | --- |\n");
  compare(scanfit::test::sphere());
  compare(scanfit::test::torus());
}
