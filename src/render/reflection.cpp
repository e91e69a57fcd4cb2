#include "scanfit/render/reflection.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"

namespace scanfit {

std::vector<float> reflection_field(const Frame& frame, const Camera& camera, const LineLights& lights) {
  if (!(lights.direction.norm() > 1e-12)) throw InputError("reflection lines: zero light direction");
  if (!(lights.spacing > 0 && lights.spacing <= M_PI))
    throw InputError::parameter("reflection lines", "spacing", "in (0, pi] radians", lights.spacing);
  const Eigen::Vector3d along = lights.direction.normalized();
  const Eigen::Vector3d eye = camera.eye.normalized();
  // Angles measured from the reflection straight back at the viewer, so that stripes stay put when
  // only the light direction's length or sign changes.
  Eigen::Vector3d s = eye - eye.dot(along) * along;
  if (s.norm() < 1e-6) s = along.unitOrthogonal();
  s.normalize();
  const Eigen::Vector3d t = along.cross(s);
  // A whole number of periods per turn: no seam where the angle wraps.
  const double periods = std::max(1.0, std::round(2.0 * M_PI / lights.spacing));

  std::vector<float> field(frame.covered.size(), std::numeric_limits<float>::quiet_NaN());
  parallel_for(field.size(), [&](std::size_t i) {
    if (!frame.covered[i]) return;
    const Eigen::Vector3d n = frame.normal[i].cast<double>();
    const Eigen::Vector3d r = 2.0 * n.dot(eye) * n - eye;
    field[i] = static_cast<float>(std::sin(periods * std::atan2(r.dot(t), r.dot(s))));
  }, 4096);
  return field;
}

namespace {

// Marching squares over the pixel centres. Crossings live on cell edges, named by
// 2 * (y * width + x) for the horizontal edge right of pixel (x, y) and + 1 for the vertical one
// below it; a crossing is shared by the two cells of its edge, which is how segments link up.
class ZeroSet {
 public:
  ZeroSet(const std::vector<float>& field, int width, int height) : field_(field), width_(width), height_(height) {}

  bool positive(int x, int y) const { return field_[static_cast<std::size_t>(y) * width_ + x] >= 0.0f; }
  float value(int x, int y) const { return field_[static_cast<std::size_t>(y) * width_ + x]; }

  static std::int64_t horizontal(int x, int y, int width) { return 2 * (static_cast<std::int64_t>(y) * width + x); }
  static std::int64_t vertical(int x, int y, int width) { return horizontal(x, y, width) + 1; }

  Eigen::Vector2d point(std::int64_t edge) const {
    const std::int64_t pixel = edge / 2;
    const int x = static_cast<int>(pixel % width_), y = static_cast<int>(pixel / width_);
    const int x1 = edge % 2 ? x : x + 1, y1 = edge % 2 ? y + 1 : y;
    const double f0 = value(x, y), f1 = value(x1, y1);
    const double t = f0 / (f0 - f1);
    return {x + 0.5 + t * (x1 - x), y + 0.5 + t * (y1 - y)};
  }

 private:
  const std::vector<float>& field_;
  int width_, height_;
};

struct Segment {
  std::int64_t ends[2];
};

}  // namespace

std::vector<Polyline> zero_curves(const std::vector<float>& field, int width, int height) {
  const ZeroSet zero(field, width, height);
  std::vector<Segment> segments;
  for (int y = 0; y + 1 < height; ++y) {
    for (int x = 0; x + 1 < width; ++x) {
      const float a = zero.value(x, y), b = zero.value(x + 1, y), c = zero.value(x + 1, y + 1), d = zero.value(x, y + 1);
      if (std::isnan(a) || std::isnan(b) || std::isnan(c) || std::isnan(d)) continue;
      const bool sa = a >= 0, sb = b >= 0, sc = c >= 0, sd = d >= 0;
      const std::int64_t top = ZeroSet::horizontal(x, y, width), bottom = ZeroSet::horizontal(x, y + 1, width);
      const std::int64_t left = ZeroSet::vertical(x, y, width), right = ZeroSet::vertical(x + 1, y, width);
      std::int64_t crossed[4];
      int count = 0;
      if (sa != sb) crossed[count++] = top;
      if (sb != sc) crossed[count++] = right;
      if (sd != sc) crossed[count++] = bottom;
      if (sa != sd) crossed[count++] = left;
      if (count == 2) {
        segments.push_back({{crossed[0], crossed[1]}});
      } else if (count == 4) {
        // Saddle: the centre's sign says which diagonal pair is connected.
        if (((a + b + c + d) >= 0) == sa) {
          segments.push_back({{top, right}});
          segments.push_back({{bottom, left}});
        } else {
          segments.push_back({{top, left}});
          segments.push_back({{right, bottom}});
        }
      }
    }
  }

  // Each crossing joins at most two segments: sort the (edge, segment end) pairs to pair them up.
  std::vector<std::pair<std::int64_t, std::uint32_t>> ends;
  ends.reserve(2 * segments.size());
  for (std::uint32_t s = 0; s < segments.size(); ++s)
    for (std::uint32_t e = 0; e < 2; ++e) ends.emplace_back(segments[s].ends[e], 2 * s + e);
  std::sort(ends.begin(), ends.end());
  constexpr std::uint32_t k_none = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> partner(2 * segments.size(), k_none);  // segment end -> the other segment's end
  for (std::size_t i = 0; i + 1 < ends.size(); ++i)
    if (ends[i].first == ends[i + 1].first) {
      partner[ends[i].second] = ends[i + 1].second;
      partner[ends[i + 1].second] = ends[i].second;
    }

  std::vector<Polyline> curves;
  std::vector<std::uint8_t> used(segments.size(), 0);
  auto trace = [&](std::uint32_t start_end) {
    Polyline curve;
    std::uint32_t end = start_end;
    curve.push_back(zero.point(segments[end / 2].ends[end % 2]));
    while (!used[end / 2]) {
      used[end / 2] = 1;
      const std::uint32_t other = end ^ 1u;
      curve.push_back(zero.point(segments[other / 2].ends[other % 2]));
      if (partner[other] == k_none) break;
      end = partner[other];
    }
    curves.push_back(std::move(curve));
  };
  // Open curves from their free ends first, then the closed loops that remain.
  for (std::uint32_t e = 0; e < partner.size(); ++e)
    if (partner[e] == k_none && !used[e / 2]) trace(e);
  for (std::uint32_t s = 0; s < segments.size(); ++s)
    if (!used[s]) trace(2 * s);
  return curves;
}

std::vector<Polyline> stripe_boundaries(const Frame& frame, const std::vector<float>& field, double crease_angle) {
  const int w = frame.width, h = frame.height;
  const float cos_limit = static_cast<float>(std::cos(crease_angle));
  std::vector<float> masked = field;
  parallel_for(static_cast<std::size_t>(h), [&](std::size_t row) {
    const int y = static_cast<int>(row);
    for (int x = 0; x < w; ++x) {
      const std::size_t i = frame.index(x, y);
      if (!frame.covered[i]) continue;
      auto apart = [&](int xx, int yy) {
        if (xx < 0 || yy < 0 || xx >= w || yy >= h) return false;
        const std::size_t j = frame.index(xx, yy);
        return frame.covered[j] && (frame.normal[i].dot(frame.normal[j]) < cos_limit ||
                                    std::abs(frame.depth[i] - frame.depth[j]) * frame.scale > 3.0);
      };
      if (apart(x + 1, y) || apart(x - 1, y) || apart(x, y + 1) || apart(x, y - 1))
        masked[i] = std::numeric_limits<float>::quiet_NaN();
    }
  }, 8);
  return zero_curves(masked, w, h);
}

LineResidual line_residual(const Polyline& curve) {
  LineResidual result;
  if (curve.size() < 2) return result;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : curve) mean += p;
  mean /= static_cast<double>(curve.size());
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector2d& p : curve) covariance += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(covariance);
  const Eigen::Vector2d normal = solver.eigenvectors().col(0);
  double sum = 0.0;
  for (const Eigen::Vector2d& p : curve) {
    const double d = std::abs((p - mean).dot(normal));
    sum += d * d;
    result.max = std::max(result.max, d);
  }
  result.rms = std::sqrt(sum / static_cast<double>(curve.size()));
  return result;
}

Roughness stripe_roughness(const std::vector<Polyline>& curves, double window) {
  Roughness result;
  const double reach2 = window * window;
  double sum = 0.0;
  for (const Polyline& curve : curves) {
    const std::size_t n = curve.size();
    bool measured = false;
    for (std::size_t i = 0; i < n; ++i) {
      // The run of points around i within the window; skipped when an end of the curve cuts it.
      std::size_t first = i, last = i;
      while (first > 0 && (curve[first - 1] - curve[i]).squaredNorm() <= reach2) --first;
      while (last + 1 < n && (curve[last + 1] - curve[i]).squaredNorm() <= reach2) ++last;
      if (first == 0 || last + 1 == n) continue;
      const Eigen::Vector2d chord = curve[last] - curve[first];
      if (chord.norm() < window) continue;  // a curve folding back on itself: no chord frame
      const Eigen::Vector2d u = chord.normalized(), v(-u.y(), u.x());
      Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
      Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
      for (std::size_t j = first; j <= last; ++j) {
        const Eigen::Vector2d d = curve[j] - curve[i];
        const double x = d.dot(u) / window;  // scaled to about [-1, 1] for conditioning
        const Eigen::Vector3d basis(1.0, x, x * x);
        normal += basis * basis.transpose();
        rhs += basis * d.dot(v);
      }
      const Eigen::Vector3d coefficients = normal.ldlt().solve(rhs);
      // The centre point sits at x = y = 0, so its residual is the fitted constant.
      sum += coefficients[0] * coefficients[0];
      ++result.points;
      measured = true;
    }
    result.curves += measured;
  }
  result.rms = result.points ? std::sqrt(sum / static_cast<double>(result.points)) : 0.0;
  return result;
}

}  // namespace scanfit
