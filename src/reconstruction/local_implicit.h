#pragma once
//! \file
//! \brief The local implicits of reconstruction (seed 000, "Proposed Research – Local
//! Approximations"): in each octree cell a quadric height field, or two to four of them meeting at
//! a sharp edge or corner (or the end of a narrow strip) and combined by max (convex) or min (concave).

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace scanfit::reconstruction {

//! \brief A function value with its gradient (model units; the gradient is unit length on the surface).
struct FieldSample {
  double value = 0.0;
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
};

//! \brief w = h(u, v), a quadric height field over a local frame, as the implicit (w - h) / |(-h_u,
//! -h_v, 1)|: positive on the frame normal's side and a signed distance to first order near the
//! surface, so pieces fitted apart can be compared by min and max.
struct QuadricPiece {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  //!< columns u, v, normal
  std::array<double, 6> a{};                           //!< h = a0 + a1 u + a2 v + a3 u^2 + a4 u v + a5 v^2, model units

  //! \brief The value, and its gradient without the term of the normalisation's own derivative
  //! (which vanishes on the surface: the normals there are exact).
  FieldSample evaluate(const Eigen::Vector3d& x) const;
  //! \brief The unit normal of the height field above x (towards the positive side).
  Eigen::Vector3d normal(const Eigen::Vector3d& x) const;
};

//! \brief How the pieces of a cell combine: one piece; the largest (a convex edge or corner: the
//! solid is the intersection of the pieces' inner sides); the smallest (concave: their union);
//! max(p0, min(p1, p2)) and min(p0, max(p1, p2)) at corners of convex and concave edges. Four
//! pieces are only ever all convex (Max) or all concave (Min).
enum class Combine : std::uint8_t { Single, Max, Min, MaxOfMin, MinOfMax };

//! \brief The local implicit of one cell: pieces [first, first + count) of the shared piece list.
struct CellImplicit {
  std::uint32_t first = 0;
  std::uint8_t count = 0;
  Combine combine = Combine::Single;

  FieldSample evaluate(std::span<const QuadricPiece> pieces, const Eigen::Vector3d& x) const;
};

//! \brief The points of one cell's support, in double, with their (oriented) normals and, when a
//! surface model is given, their regions (-1: none) and their feet on their regions' surfaces.
struct SupportPoints {
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector3d> normals;
  std::vector<std::int32_t> regions;  //!< empty without a model
  std::vector<Eigen::Vector3d> feet;  //!< empty without a model; a point of no region is its own foot
  void clear() {
    positions.clear();
    normals.clear();
    regions.clear();
    feet.clear();
  }
};

//! \brief Thresholds of the cell fit (reconstruct.h explains the defaults).
struct CellFitParams {
  double tolerance = 0.0;            //!< model units, > 0
  double outside_share = 0.05;       //!< share of the support's points allowed beyond the tolerance (noise, outliers)
  double crease_angle = 0.0;         //!< radians: pieces whose mean normals differ by less are one smooth surface
  std::size_t min_piece_points = 3;  //!< a plane's worth: a narrow face between two creases may hold no more
};

//! \brief A cell's fitted implicit, before its pieces join the shared list.
struct CellFit {
  std::vector<QuadricPiece> pieces;  //!< 1 to 4
  Combine combine = Combine::Single;
  bool holds = false;       //!< the support's points are within the tolerance (CellFitParams)
  double rms = 0.0;         //!< RMS residual over the support, model units
  std::size_t outside = 0;  //!< the support's points beyond the tolerance
};

//! \brief Fits one cell: a single quadric; where the normals say the support holds a crease (the
//! quadric's normals miss the points' normals by much more than pieces fitted to normal clusters
//! do) or a surface model's regions meet at more than `crease_angle`, two to four pieces combined
//! by their convexity. The pieces' points come from the normal clusters or, in a small support,
//! from the planes its points lie on, whichever fits better. Returns the fit that holds with the
//! fewest pieces, else the lowest RMS. `scratch` is reused between calls.
CellFit fit_cell(const SupportPoints& support, const CellFitParams& params, std::vector<std::int32_t>& scratch);

//! \brief The thesis' C1 piecewise quadratic weight of t = distance / support radius (1 at the
//! centre... 3/4 at t = 0, 0 from t = 1 on) and its derivative in t.
std::array<double, 2> partition_weight(double t);

}  // namespace scanfit::reconstruction
