#include "scanfit/fitting/surface.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Cholesky>

#include "scanfit/core/errors.h"
#include "scanfit/fitting/height_field.h"

namespace scanfit {
namespace {

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
// C++20 deduces it without the guide; clang 14 (tidy, fuzz builds) does not yet.
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

// (cos, sin) of the angle of `q` in its frame's (u, v) plane; a point on the axis takes angle 0.
Eigen::Vector2d radial_direction(const Eigen::Vector3d& q, double& rho) {
  rho = std::hypot(q.x(), q.y());
  return rho > 0.0 ? Eigen::Vector2d(q.x() / rho, q.y() / rho) : Eigen::Vector2d(1.0, 0.0);
}

LocalFrame plane_frame(const Plane& s) { return LocalFrame::from_normal(s.offset * s.normal, s.normal); }

// Start of a patch projection: the nearest of a grid of parameters over [0, 1]^2. 9 x 9 keeps the
// start within a few percent of the patch's size of the foot, where Newton converges.
Eigen::Vector2d grid_start(const BezierPatch& patch, const Eigen::Vector3d& p) {
  constexpr int k_grid = 9;
  Eigen::Vector2d best = Eigen::Vector2d::Constant(0.5);
  double best_distance = std::numeric_limits<double>::infinity();
  for (int a = 0; a < k_grid; ++a)
    for (int b = 0; b < k_grid; ++b) {
      const Eigen::Vector2d uv(a / double(k_grid - 1), b / double(k_grid - 1));
      const double d = (patch.point(uv.x(), uv.y()) - p).squaredNorm();
      if (d < best_distance) best_distance = d, best = uv;
    }
  return best;
}

const std::array<Eigen::Vector3d, 16>& control_points(const BezierPatch& s) { return s.control; }
const std::vector<Eigen::Vector3d>& control_points(const SplineSurface& s) { return s.control(); }

Eigen::Vector3d aligned(const Eigen::Vector3d& direction, const Eigen::Vector3d& reference) {
  return direction.dot(reference) < 0.0 ? Eigen::Vector3d(-direction) : direction;
}

}  // namespace

std::string_view surface_kind_name(SurfaceKind kind) {
  switch (kind) {
    case SurfaceKind::Plane: return "plane";
    case SurfaceKind::Sphere: return "sphere";
    case SurfaceKind::Cylinder: return "cylinder";
    case SurfaceKind::Cone: return "cone";
    case SurfaceKind::Bezier: return "bezier";
    case SurfaceKind::Spline: return "spline";
  }
  return "unknown";
}

std::vector<SurfaceKind> parse_surface_kinds(std::string_view list) {
  std::vector<SurfaceKind> kinds;
  while (!list.empty()) {
    const std::size_t comma = list.find(',');
    const std::string_view name = list.substr(0, comma);
    list = comma == std::string_view::npos ? std::string_view() : list.substr(comma + 1);
    bool known = false;
    for (const SurfaceKind kind : {SurfaceKind::Plane, SurfaceKind::Sphere, SurfaceKind::Cylinder, SurfaceKind::Cone,
                                   SurfaceKind::Bezier, SurfaceKind::Spline})
      if (name == surface_kind_name(kind)) {
        if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end()) kinds.push_back(kind);
        known = true;
      }
    if (!known)
      throw InputError("unknown surface type '" + std::string(name) + "' (plane, sphere, cylinder, cone, bezier, spline)");
  }
  if (kinds.empty()) throw InputError("give at least one type");
  std::sort(kinds.begin(), kinds.end());
  return kinds;
}

Projection Surface::project(const Eigen::Vector3d& p) const {
  if (const BezierPatch* patch = std::get_if<BezierPatch>(&geometry_)) return project(p, grid_start(*patch, p));
  if (const SplineSurface* spline = std::get_if<SplineSurface>(&geometry_)) return project(p, spline->coarse_start(p));
  return project(p, Eigen::Vector2d::Zero());
}

Projection Surface::project(const Eigen::Vector3d& p, const Eigen::Vector2d& start) const {
  return std::visit(
      Overloaded{
          [&](const Plane& s) {
            Projection out;
            out.signed_distance = s.normal.dot(p) - s.offset;
            out.foot = p - out.signed_distance * s.normal;
            out.normal = s.normal;
            out.parameters = plane_frame(s).to_local(out.foot).head<2>();
            return out;
          },
          [&](const Sphere& s) {
            Projection out;
            const Eigen::Vector3d w = p - s.center;
            const double rho = w.norm();
            out.normal = rho > 0.0 ? Eigen::Vector3d(w / rho) : Eigen::Vector3d::UnitZ();
            out.signed_distance = rho - s.radius;
            out.foot = s.center + s.radius * out.normal;
            out.parameters = {std::atan2(out.normal.y(), out.normal.x()), std::acos(std::clamp(out.normal.z(), -1.0, 1.0))};
            return out;
          },
          [&](const Cylinder& s) {
            Projection out;
            const LocalFrame frame = LocalFrame::from_normal(s.point, s.axis);
            const Eigen::Vector3d q = frame.to_local(p);
            double rho = 0.0;
            const Eigen::Vector2d c = radial_direction(q, rho);
            out.normal = frame.axes * Eigen::Vector3d(c.x(), c.y(), 0.0);
            out.signed_distance = rho - s.radius;
            out.foot = frame.to_world(Eigen::Vector3d(s.radius * c.x(), s.radius * c.y(), q.z()));
            out.parameters = {std::atan2(c.y(), c.x()), q.z()};
            return out;
          },
          [&](const Cone& s) {
            Projection out;
            const LocalFrame frame = LocalFrame::from_normal(s.apex, s.axis);
            const Eigen::Vector3d q = frame.to_local(p);
            double rho = 0.0;
            const Eigen::Vector2d c = radial_direction(q, rho);
            const double ca = std::cos(s.half_angle), sa = std::sin(s.half_angle);
            const double line_distance = rho * ca - q.z() * sa;
            const double slant = rho * sa + q.z() * ca;
            out.parameters = {std::atan2(c.y(), c.x()), std::max(slant, 0.0)};
            if (slant >= 0.0) {
              out.signed_distance = line_distance;
              out.normal = frame.axes * Eigen::Vector3d(ca * c.x(), ca * c.y(), -sa);
              out.foot = frame.to_world(Eigen::Vector3d(slant * sa * c.x(), slant * sa * c.y(), slant * ca));
            } else {  // behind the apex: the apex is the closest point of the nappe
              const double sign = line_distance < 0.0 ? -1.0 : 1.0;
              const double norm = q.norm();
              out.signed_distance = sign * norm;
              out.normal = norm > 0.0 ? Eigen::Vector3d(sign * (p - s.apex) / norm) : Eigen::Vector3d(-s.axis);
              out.foot = s.apex;
            }
            return out;
          },
          [&](const auto& freeform) {  // BezierPatch, SplineSurface
            const FootPoint foot = scanfit::project(freeform, p, start);
            Projection out;
            out.foot = foot.point;
            out.normal = foot.normal;
            out.parameters = foot.uv;
            out.signed_distance = (p - foot.point).dot(foot.normal);
            return out;
          }},
      geometry_);
}

double Surface::signed_distance(const Eigen::Vector3d& p) const {
  // The hot path of stitching: no frames, no trigonometry except the cone's constants.
  return std::visit(Overloaded{[&](const Plane& s) { return s.normal.dot(p) - s.offset; },
                               [&](const Sphere& s) { return (p - s.center).norm() - s.radius; },
                               [&](const Cylinder& s) {
                                 const Eigen::Vector3d w = p - s.point;
                                 return (w - w.dot(s.axis) * s.axis).norm() - s.radius;
                               },
                               [&](const Cone& s) {
                                 const Eigen::Vector3d w = p - s.apex;
                                 const double h = w.dot(s.axis);
                                 const double rho = (w - h * s.axis).norm();
                                 const double ca = std::cos(s.half_angle), sa = std::sin(s.half_angle);
                                 const double line_distance = rho * ca - h * sa;
                                 if (rho * sa + h * ca >= 0.0) return line_distance;
                                 return line_distance < 0.0 ? -w.norm() : w.norm();
                               },
                               [&](const auto&) { return project(p).signed_distance; }},  // freeform
                    geometry_);
}

Eigen::Vector3d Surface::evaluate(const Eigen::Vector2d& uv) const {
  const double u = uv.x(), v = uv.y();
  return std::visit(
      Overloaded{[&](const Plane& s) { return plane_frame(s).to_world(Eigen::Vector3d(u, v, 0.0)); },
                 [&](const Sphere& s) {
                   return Eigen::Vector3d(s.center + s.radius * Eigen::Vector3d(std::sin(v) * std::cos(u),
                                                                                std::sin(v) * std::sin(u), std::cos(v)));
                 },
                 [&](const Cylinder& s) {
                   return LocalFrame::from_normal(s.point, s.axis)
                       .to_world(Eigen::Vector3d(s.radius * std::cos(u), s.radius * std::sin(u), v));
                 },
                 [&](const Cone& s) {
                   const double rho = v * std::sin(s.half_angle);
                   return LocalFrame::from_normal(s.apex, s.axis)
                       .to_world(Eigen::Vector3d(rho * std::cos(u), rho * std::sin(u), v * std::cos(s.half_angle)));
                 },
                 [&](const auto& freeform) { return freeform.point(u, v); }},
      geometry_);
}

Eigen::Vector3d Surface::direction() const {
  return std::visit(Overloaded{[](const Plane& s) { return s.normal; },
                               [](const Sphere&) { return Eigen::Vector3d::Zero().eval(); },
                               [](const Cylinder& s) { return s.axis; }, [](const Cone& s) { return s.axis; },
                               [](const auto& freeform) { return freeform.normal(0.5, 0.5); }},
                    geometry_);
}

Surface Surface::translated(const Eigen::Vector3d& by) const {
  const auto moved = [&](auto points) {
    for (Eigen::Vector3d& p : points) p += by;
    return points;
  };
  return std::visit(Overloaded{[&](const Plane& s) -> Surface {
                                 return Plane{s.normal, s.offset + s.normal.dot(by)};
                               },
                               [&](const Sphere& s) -> Surface {
                                 return Sphere{s.center + by, s.radius};
                               },
                               [&](const Cylinder& s) -> Surface {
                                 return Cylinder{s.point + by, s.axis, s.radius};
                               },
                               [&](const Cone& s) -> Surface {
                                 return Cone{s.apex + by, s.axis, s.half_angle};
                               },
                               [&](const BezierPatch& s) -> Surface { return BezierPatch{moved(s.control)}; },
                               [&](const SplineSurface& s) -> Surface {
                                 return SplineSurface(s.spans_u(), s.spans_v(), moved(s.control()));
                               }},
                    geometry_);
}

Eigen::VectorXd Surface::normalized_parameters(const SurfaceFrame& frame, const Eigen::Vector3d& reference_direction) const {
  const Eigen::Vector3d& c = frame.centre;
  const double L = frame.scale;
  Eigen::VectorXd out;
  std::visit(Overloaded{[&](const Plane& s) {
                          const Eigen::Vector3d n = aligned(s.normal, reference_direction);
                          const double d = n.dot(s.normal) > 0.0 ? s.offset : -s.offset;
                          out.resize(4);
                          out << n, (d - n.dot(c)) / L;
                        },
                        [&](const Sphere& s) {
                          out.resize(4);
                          out << (s.center - c) / L, s.radius / L;
                        },
                        [&](const Cylinder& s) {
                          const Eigen::Vector3d a = aligned(s.axis, reference_direction);
                          const Eigen::Vector3d foot = s.point + (c - s.point).dot(a) * a;
                          out.resize(7);
                          out << a, (foot - c) / L, s.radius / L;
                        },
                        [&](const Cone& s) {
                          const double h = (c - s.apex).dot(s.axis);
                          const Eigen::Vector3d foot = s.apex + h * s.axis;
                          out.resize(8);
                          out << s.axis, (foot - c) / L, h * std::tan(s.half_angle) / L, s.half_angle;
                        },
                        [&](const auto& freeform) {
                          const auto& control = control_points(freeform);
                          out.resize(3 * static_cast<Eigen::Index>(control.size()));
                          for (std::size_t i = 0; i < control.size(); ++i) out.segment<3>(3 * i) = (control[i] - c) / L;
                        }},
             geometry_);
  return out;
}

SplineSurface as_spline(const Surface& freeform) {
  return freeform.kind() == SurfaceKind::Spline ? freeform.as<SplineSurface>() : SplineSurface(freeform.as<BezierPatch>());
}

Surface freeform_surface(SurfaceKind kind, const SplineSurface& spline) {
  if (kind == SurfaceKind::Spline) return spline;
  BezierPatch patch;
  std::copy(spline.control().begin(), spline.control().end(), patch.control.begin());
  return patch;
}

Eigen::Vector3d meeting_point(std::span<const Surface* const> surfaces, const Eigen::Vector3d& p, double radius) {
  double pull = 1e-6;  // squared weight of |x - p| against the squared distances (dimensionless)
  Eigen::Vector3d x = p;
  // Each surface's foot parameters so far: x moves little, so a patch's or spline's foot is found
  // by Newton steps from the last one, not by its coarse grid again.
  std::vector<Projection> feet(surfaces.size());
  for (std::size_t k = 0; k < surfaces.size(); ++k) feet[k] = surfaces[k]->project(x);
  std::vector<Projection> trial(surfaces.size());
  const auto squared_distances = [](std::span<const Projection> at) {
    double sum = 0.0;
    for (const Projection& f : at) sum += f.signed_distance * f.signed_distance;
    return sum;
  };
  for (int it = 0; it < 30; ++it) {
    Eigen::Matrix3d JJ = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Jr = Eigen::Vector3d::Zero();
    for (const Projection& at : feet) {
      JJ += at.normal * at.normal.transpose();
      Jr += at.normal * at.signed_distance;
    }
    // A step is kept when it stays in the ball and lowers the distances: between curved surfaces
    // that meet at a small angle the linear model can overshoot to where they are farther apart.
    const double at_x = squared_distances(feet);
    Eigen::Vector3d next = x;
    bool kept = false;
    for (int tries = 0; tries < 40 && !kept; ++tries) {
      Eigen::Matrix3d A = JJ;
      A.diagonal().array() += pull;
      next = x + A.ldlt().solve(-Jr - pull * (x - p));
      if ((next - p).norm() <= radius) {
        for (std::size_t k = 0; k < surfaces.size(); ++k) trial[k] = surfaces[k]->project(next, feet[k].parameters);
        kept = squared_distances(trial) <= at_x;
      }
      if (!kept) pull *= 4.0;
    }
    if (!kept) break;
    const double step = (next - x).norm();
    x = next;
    feet.swap(trial);
    if (step <= 1e-12 * radius) break;
  }
  return x;
}

}  // namespace scanfit
