#pragma once
// Private: one B-rep face triangulated by OpenCASCADE's mesher in a child process, within a time
// limit (cad_model.cpp's tessellate()).

#include <array>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include <TopoDS_Face.hxx>

namespace scanfit::cad {

//! A face's triangulation as plain arrays: nodes in the shell's frame, their (u, v) on the face's
//! surface (empty when the mesher gave none), triangles by 0-based node index.
struct FaceMesh {
  std::vector<Eigen::Vector3d> nodes;
  std::vector<Eigen::Vector2d> uv;
  std::vector<std::array<int, 3>> triangles;
};

//! \brief `face` meshed within `deflection` (BRepMesh), in a child process given up on after
//! `seconds`: OCCT's mesher can spend hours on one face (a border of a thousand edges on a 10M-point
//! scan) and polls no progress indicator there, so nothing in this process could stop it.
//! nullopt when the mesher gave no triangulation, or did not finish in time. Where no child
//! process can be made, the face is meshed here, without the limit.
std::optional<FaceMesh> mesh_face_within(const TopoDS_Face& face, double deflection, double seconds);

}  // namespace scanfit::cad
