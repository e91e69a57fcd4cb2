#pragma once
//! \file
//! \brief Ground-truth quality checks of a triangle mesh (a reconstruction): topology,
//! self-intersections, the dihedral angle at true creases, and distances to the mesh.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "scanfit/geometry/shape.h"

namespace scanfit {

//! \brief Edge and face counts of a mesh's connectivity. An edge is an unordered pair of vertex
//! indices used by at least one triangle; triangles with a repeated corner index have no edges and
//! belong to no component (they are only counted as degenerate).
struct MeshTopology {
  std::size_t edges = 0;
  std::size_t boundary_edges = 0;        //!< used by one triangle
  std::size_t nonmanifold_edges = 0;     //!< used by more than two triangles
  std::size_t misoriented_edges = 0;     //!< used by two triangles that traverse it in the same direction
  std::size_t degenerate_triangles = 0;  //!< a repeated corner index, or zero area (in double)
  std::size_t components = 0;            //!< classes of triangles connected through shared edges

  bool edge_manifold() const { return nonmanifold_edges == 0; }
  bool oriented() const { return misoriented_edges == 0; }
  //! \brief Watertight: every edge has exactly two triangles (orientation is oriented()'s).
  bool closed() const { return boundary_edges == 0 && edge_manifold(); }
};

//! \brief The topology figures of `mesh`'s triangles, from its edges sorted once: O(n log n).
//! \throw InputError for no triangles; TopologyError for a corner index out of range.
MeshTopology mesh_topology(const Shape& mesh);

//! \brief Pairs of triangles that meet other than along what they share by vertex index: without a
//! common vertex, touching or crossing at all; with one, meeting anywhere but at it; with a common
//! edge, folded onto each other (coplanar and on the same side of it); the same three corners, always.
//! Coplanar means within the float rounding of the positions (4 float ulps of the largest
//! coordinate), so a fold survives storage as float; otherwise the tests are exact signs computed
//! in double. Vertices are not welded: coincident vertices of different indices touch. Degenerate
//! triangles (mesh_topology's) are skipped. Broad phase through an AabbTree of the triangles,
//! parallel over triangles; the count does not depend on the thread count.
//! \param stop_after stop counting once this many pairs are found (a quick "any?" check)
//! \return the number of intersecting pairs, at most `stop_after`
//! \throw InputError for no triangles; TopologyError for a corner index out of range.
std::size_t count_self_intersections(const Shape& mesh, std::size_t stop_after = std::numeric_limits<std::size_t>::max());

//! \brief 1 for every triangle on an edge of more than two triangles (mesh_topology's non-manifold edges).
//! \throw InputError for no triangles; TopologyError for a corner index out of range.
std::vector<std::uint8_t> nonmanifold_edge_triangles(const Shape& mesh);

//! \brief 1 for every triangle that meets another as count_self_intersections() counts them, per triangle.
//! \throw InputError for no triangles; TopologyError for a corner index out of range.
std::vector<std::uint8_t> self_intersecting_triangles(const Shape& mesh);

//! \brief A point of a true crease and the true normals of the surfaces meeting there.
struct CreaseSample {
  Eigen::Vector3d point{0, 0, 0};
  Eigen::Vector3d normal_a{0, 0, 1}, normal_b{0, 0, 1};  //!< unit normals of the two sides
  double angle = 0.0;                                    //!< radians between normal_a and normal_b
};

//! \brief Creases of a labelled truth (as `generate` writes it: points, true normals, `label`):
//! every pair of points of different labels that are each other's nearest point of another label,
//! closer than `max_gap` and with normals more than `min_angle` apart, gives one sample at its
//! midpoint, within half a spacing of the crease: one a spacing along it on a regular grid, one
//! every 1.7 spacings on the panel's striped truth. Tangent boundaries (a fillet meeting a plane)
//! give none. normal_a is the normal of the pair's lower index. Ordered by that index.
//! \param max_gap model units, > 0: the widest gap across a crease (a few spacings)
//! \param min_angle radians, 0 to pi
//! \throw InputError when the spans differ in size or are empty, or for a parameter out of range.
std::vector<CreaseSample> truth_creases(std::span<const Eigen::Vector3f> truth_points,
                                        std::span<const Eigen::Vector3f> truth_normals,
                                        std::span<const std::int32_t> labels, double max_gap, double min_angle);

//! \brief Creases of a reference mesh: one sample at the midpoint of every edge of exactly two
//! non-degenerate triangles whose normals (from the winding) are more than `min_angle` apart,
//! normal_a that of the lower triangle index. Ordered by edge (lower vertex index, then higher).
//! \param min_angle radians, 0 to pi (fandisk's feature edges: 30 degrees)
//! \throw InputError for no triangles or min_angle out of range; TopologyError for a corner out of range.
std::vector<CreaseSample> mesh_creases(const Shape& mesh, double min_angle);

//! \brief How well `mesh` keeps each true crease: its dihedral angle measured at the sample minus
//! the true angle, radians (negative where the mesh rounds the crease). Measured over the triangles
//! with a corner or the centroid within `radius` of the sample: each is classed by whether its
//! normal is closer to normal_a or to normal_b, and the angle is the one between the area-weighted
//! mean normals of the two classes. A rounded crease thus measures less than a sharp one, the more
//! so the larger the rounded part is within the ball. The mesh must be oriented as the truth
//! normals. NaN where a class is empty (no mesh on one side, or none at all). Parallel.
//! \param radius model units, > 0: a few triangle sizes, wider than the rounding one wants to see
//! \throw InputError for no triangles or radius <= 0; TopologyError for a corner out of range.
std::vector<double> crease_angle_errors(const Shape& mesh, std::span<const CreaseSample> creases, double radius);

//! \brief Exact (double) distance of every point to the nearest triangle of `mesh`, model units,
//! the points' order; through an AabbTree, in parallel.
//! \throw InputError for no triangles; TopologyError for a corner out of range.
std::vector<double> distances_to_mesh(std::span<const Eigen::Vector3f> points, const Shape& mesh);

//! \brief Symmetric Hausdorff distance between two meshes, model units, sampled: the largest exact
//! distance from the vertices of either mesh and the centroid and edge midpoints of each of its
//! triangles to the other mesh. A lower bound of the continuous distance, equal to it where the
//! farthest point is one of those (as for two offset boxes); O((n_a + n_b) log n), parallel.
//! \throw InputError when either has no triangles; TopologyError for a corner out of range.
double hausdorff_distance(const Shape& a, const Shape& b);

}  // namespace scanfit
