#pragma once
//! \file
//! \brief The one fitted-surface type of scanfit: plane, sphere, cylinder, cone, bicubic Bezier
//! patch or bicubic B-spline surface. Region growing, fitting, stitching and reconstruction all ask it the same questions:
//! distance, foot point, normal, parameters, evaluation, normalised parameters.

#include <cstdint>
#include <span>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include "scanfit/fitting/bezier.h"
#include "scanfit/fitting/spline.h"

namespace scanfit {

//! \brief n.x = d with |n| = 1 (the contract's plane); the normal side is positive.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;  //!< d, model units
};

//! \brief |x - center| = radius; outside is positive.
struct Sphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 1.0;  //!< model units, > 0
};

//! \brief Distance to the axis line = radius; outside is positive. `point` is the foot of the
//! fitted points' centroid on the axis, so it lies in the middle of the data.
struct Cylinder {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  //!< unit
  double radius = 1.0;                               //!< model units, > 0
};

//! \brief One nappe: the points at angle `half_angle` from the unit `axis` seen from `apex`; the
//! radius grows along +axis. Outside (away from the axis) is positive.
struct Cone {
  Eigen::Vector3d apex = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  //!< unit, from the apex into the opening
  double half_angle = 0.5;                           //!< radians, in (0, pi/2)
};

//! \brief Surface kinds in the order of the principle of simplest shape (fewest parameters first).
//! A BezierPatch (bezier.h) is the freeform kind of 16 control points; a SplineSurface (spline.h), a
//! C2 grid of such patches, the one of as many as the data asks for.
enum class SurfaceKind : std::uint8_t { Plane, Sphere, Cylinder, Cone, Bezier, Spline };

//! \brief Bezier patches and splines: the kinds of control points, not of a few shape parameters.
inline bool is_freeform(SurfaceKind kind) { return kind == SurfaceKind::Bezier || kind == SurfaceKind::Spline; }

//! \brief "plane", "sphere", "cylinder", "cone", "bezier", "spline" (the surfaces.json spelling).
std::string_view surface_kind_name(SurfaceKind kind);
//! \brief The kinds named in a comma-separated list ("plane,cylinder"), each once, in SurfaceKind order.
//! \throw InputError for an unknown name or an empty list.
std::vector<SurfaceKind> parse_surface_kinds(std::string_view list);

//! \brief The closest point of a surface to a query point.
struct Projection {
  Eigen::Vector3d foot = Eigen::Vector3d::Zero();    //!< closest point on the surface
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ(); //!< unit normal there, towards the positive side
  Eigen::Vector2d parameters = Eigen::Vector2d::Zero();  //!< (u, v) of the foot, as evaluate() takes them
  double signed_distance = 0.0;                      //!< model units, positive on the normal side
};

//! \brief Centre and length that make a surface's parameters dimensionless (see normalized_parameters).
struct SurfaceFrame {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  //!< the centroid of the surface's points
  double scale = 1.0;  //!< RMS distance of those points from the centroid, model units, > 0
};

//! \brief A fitted surface. Geometry only: the fit statistics live in FitResult.
class Surface {
 public:
  using Geometry = std::variant<Plane, Sphere, Cylinder, Cone, BezierPatch, SplineSurface>;

  Surface() = default;
  //! \brief From any kind (Plane, Sphere, ...): implicit on purpose, so `Surface s = Plane{n, d};` reads.
  template <class Kind>
    requires std::is_constructible_v<Geometry, Kind>
  Surface(Kind kind) : geometry_(std::move(kind)) {}  // NOLINT(google-explicit-constructor)

  SurfaceKind kind() const { return static_cast<SurfaceKind>(geometry_.index()); }
  const Geometry& geometry() const { return geometry_; }
  template <class T>
  const T& as() const {
    return std::get<T>(geometry_);
  }

  //! \brief Foot point, normal, (u, v) and signed distance of `p`. Parameters: plane (u, v) in the
  //! frame LocalFrame::from_normal(offset * normal, normal); sphere (azimuth, polar angle) about the
  //! world z axis; cylinder (angle, height along the axis from `point`); cone (angle, slant distance
  //! from the apex); angles in the frame LocalFrame::from_normal(., axis). A point on the axis gets
  //! an arbitrary but deterministic foot; a cone point behind the apex has the apex as foot.
  //! Bezier: the patch's (u, v); Newton steps (bezier.h project()) from the nearest of a 9 x 9 grid
  //! of parameters over [0, 1]^2, so the foot is the global one unless the patch folds within a
  //! grid cell; the normal is du x dv, which also gives the sign of the distance. Spline: the same,
  //! from SplineSurface::coarse_start() (a grid of 2 max(spans, 4) + 1 parameters per direction).
  Projection project(const Eigen::Vector3d& p) const;
  //! \brief The same from a known nearby parameter (a neighbour's foot, during region growing): a
  //! Bezier patch or spline starts its Newton steps there instead of searching the grid (no
  //! allocation: the hot path of region growing); other kinds ignore it.
  Projection project(const Eigen::Vector3d& p, const Eigen::Vector2d& start) const;
  //! \brief Signed distance (model units), exact for every kind (Bezier, spline: through project()); also the
  //! signed implicit value.
  double signed_distance(const Eigen::Vector3d& p) const;
  double distance(const Eigen::Vector3d& p) const { return std::abs(signed_distance(p)); }
  //! \brief Unit normal at the foot point of `p`.
  Eigen::Vector3d normal(const Eigen::Vector3d& p) const { return project(p).normal; }
  //! \brief The surface point of parameters (u, v) (see project()).
  Eigen::Vector3d evaluate(const Eigen::Vector2d& uv) const;

  //! \brief Dimensionless parameter vector in `frame`, for comparing two estimates of one surface
  //! (the xi test of stitching). Lengths are measured from frame.centre and divided by frame.scale;
  //! directions are unit vectors and angles radians, so a distance of 0.001 between two vectors means
  //! a turn of about 1 mrad or a move of 0.1% of the points' RMS radius, for every kind and scale:
  //! - plane:    [n, (d - n.centre) / scale]                                        (4)
  //! - sphere:   [(center - centre) / scale, radius / scale]                        (4)
  //! - cylinder: [axis, (foot of centre on the axis - centre) / scale, radius/scale] (7)
  //! - cone:     [axis, (foot - centre) / scale, radius at the foot / scale, half_angle] (8)
  //! - bezier:   [(p_ij - centre) / scale for the 16 control points, row-major]      (48)
  //! - spline:   [(p_ij - centre) / scale for the control net, row-major i (spans_v + 3) + j]
  //!             (3 (spans_u + 3)(spans_v + 3); only two splines of the same spans compare)
  //! The normal or axis sign is the one closest to `reference_direction` (a plane normal and a
  //! cylinder axis have two equivalent signs; a cone's axis has one).
  Eigen::VectorXd normalized_parameters(const SurfaceFrame& frame,
                                        const Eigen::Vector3d& reference_direction = Eigen::Vector3d::UnitZ()) const;
  //! \brief The normal (plane) or axis of the surface; zero for a sphere; a patch's or spline's normal at (0.5, 0.5).
  Eigen::Vector3d direction() const;
  //! \brief The same surface moved by `by` (model units): from a scan's local frame into its input's
  //! frame (by = Shape::origin) and back (by = -origin). Parameters (u, v) stay those of the same
  //! points, but a plane's: they start at offset * normal, which moves along the normal only.
  Surface translated(const Eigen::Vector3d& by) const;

 private:
  Geometry geometry_;
};

//! \brief A Bezier patch or spline as a spline (a patch is the 1 x 1 spline of its net).
//! \pre is_freeform(freeform.kind())
SplineSurface as_spline(const Surface& freeform);
//! \brief The spline as a surface of `kind` (Spline, or Bezier for a 1 x 1 spline: the patch of its net).
Surface freeform_surface(SurfaceKind kind, const SplineSurface& spline);

//! \brief The x within `radius` of `p` closest to lying on every one of `surfaces` (a seam point
//! for two, a corner for three, the foot for one): Gauss-Newton on their signed distances with
//! their foot normals as gradients, damped towards p (a trust region): a step that would leave the
//! ball or would raise the sum of squared distances raises the damping instead of being cut back,
//! so along directions in which the distances hardly change (nearly parallel planes meeting far
//! away) x stays near p while the step across the surfaces is still taken in full.
Eigen::Vector3d meeting_point(std::span<const Surface* const> surfaces, const Eigen::Vector3d& p, double radius);

}  // namespace scanfit
