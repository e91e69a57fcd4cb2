#pragma once
//! \file
//! \brief Vertex normals: angle-weighted for meshes, PCA with consistent orientation for clouds.

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "scanfit/geometry/shape.h"

namespace scanfit {

class KdTree;
class NeighborGraph;
struct Neighbor;

//! \brief Principal components of a neighbourhood: the normal (eigenvector of the smallest
//! eigenvalue of the covariance, arbitrary sign) and the surface variation l0 / (l0 + l1 + l2).
struct NeighborhoodPca {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double variation = 1.0;
  bool valid = false;  //!< false when the points coincide
};

//! \brief PCA of `found` (which normally holds point `i` itself), centred at point i in double.
NeighborhoodPca neighborhood_pca(std::span<const Eigen::Vector3f> positions, std::uint32_t i,
                                 std::span<const Neighbor> found);

//! \brief Angle-weighted vertex normals (Thürmer and Wüthrich): each incident triangle contributes
//! its unit normal times its corner angle at the vertex. Vertices in no non-degenerate triangle get
//! (0, 0, 0).
std::vector<Eigen::Vector3f> angle_weighted_normals(std::span<const Eigen::Vector3f> positions,
                                                    std::span<const Triangle> triangles);

//! \brief True when every edge shared by two triangles is traversed in opposite directions by them
//! (the faces are wound consistently, so their normals are oriented consistently).
bool consistently_wound(std::span<const Triangle> triangles);

struct PcaNormalParams {
  std::size_t k = 16;       //!< neighbours in each covariance (the point itself included)
  bool orient = true;       //!< make orientation consistent (see below)
  std::size_t orient_k = 8; //!< neighbours per point in the orientation graph (fewer is faster; 8 suffices on scans)
};

//! \brief PCA normals of a point cloud: the eigenvector of the smallest eigenvalue of the k-NN
//! covariance. Orientation is made consistent by propagation over a minimum spanning tree of the
//! symmetric `orient_k`-NN graph weighted by the angle between neighbouring normals (Hoppe et al. 1992);
//! each connected component
//! starts from its highest point (largest z) with its normal turned to +z, so a scan seen from above
//! gets outward normals. Points whose neighbours are all coincident get (0, 0, 0).
std::vector<Eigen::Vector3f> pca_normals(std::span<const Eigen::Vector3f> positions, const KdTree& tree,
                                         const PcaNormalParams& params = {});

//! \brief PCA normals over the neighbours each point has in `graph` (with the point itself), then
//! oriented by orient_normals() over the same graph. With the symmetric k-NN graph of a cloud this
//! is pca_normals() without a second neighbour search.
std::vector<Eigen::Vector3f> graph_pca_normals(std::span<const Eigen::Vector3f> positions, const NeighborGraph& graph);

//! \brief The same PCA normals with the eigenvectors' arbitrary signs, for a caller that orients
//! them otherwise (the orientation is a serial pass over the whole graph).
std::vector<Eigen::Vector3f> unoriented_pca_normals(std::span<const Eigen::Vector3f> positions,
                                                    const NeighborGraph& graph);

//! \brief Flips normals so that neighbours in `graph` agree, by the same minimum-spanning-tree
//! propagation (used after PCA, and for meshes with inconsistently wound faces). The tree is grown
//! with a bucket queue over 256 angle classes, so it is O(edges) and deterministic; within a class
//! edges are taken first come, first served. Vertices with a zero normal are skipped.
void orient_normals(std::span<const Eigen::Vector3f> positions, const NeighborGraph& graph,
                    std::span<Eigen::Vector3f> normals);

//! \brief A unit normal in 32 bits (octahedral, 16 bits a coordinate: within 0.01 degrees), for
//! per-point state that must stay small; a zero normal stays zero.
std::uint32_t pack_normal(const Eigen::Vector3f& normal);
Eigen::Vector3d unpack_normal(std::uint32_t code);

}  // namespace scanfit
