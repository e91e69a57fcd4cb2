#pragma once
//! \file
//! \brief The surface model as a CAD model: each region's surface trimmed by its boundary, adjacent
//! faces sharing one edge (the curve where their surfaces meet), the scan's border left free, all
//! in one shell; written as STEP or IGES and tessellated, through OpenCASCADE. The OCCT types stay
//! behind this header.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "scanfit/geometry/shape.h"

namespace scanfit {

class ScanContext;
struct SurfaceModel;

struct CadParams {
  //! model units; a seam edge farther than this from either surface is a failure to report, and the
  //! edges are approximated to a tenth of it; 0 = the model's G0 threshold (its `distance`), else
  //! 3 times the context's noise sigma
  double tolerance = 0.0;
  //! mean spacings: the cell of the mesh a point cloud's regions are laid on (meshes use their own)
  double cell_spacings = 3.0;
  //! faces (of that mesh) below which a patch of one label is absorbed by its neighbours: speckle
  //! in the labels is neither a face nor a hole
  std::size_t min_faces = 30;
  std::function<void(double)> progress;  //!< fraction done, from the calling thread, or empty
};

//! \brief What the B-rep holds (the `export` report's keys).
struct CadSummary {
  std::size_t faces = 0;
  std::size_t shared_edges = 0;  //!< edges of two faces (seams)
  std::size_t free_edges = 0;    //!< edges of one face: the scan's border
  double max_seam_gap = 0.0;     //!< largest |d_a| + |d_b| of the two surfaces along a seam's points, model units
  double max_edge_tolerance = 0.0;  //!< largest OCCT edge tolerance (edge curve to its faces), model units
  double tolerance = 0.0;           //!< the one used, model units
  bool valid = false;               //!< BRepCheck_Analyzer found the shell valid
};

class CadModel {
 public:
  CadModel();
  ~CadModel();
  CadModel(CadModel&&) noexcept;
  CadModel& operator=(CadModel&&) noexcept;

  const CadSummary& summary() const;
  //! \brief Per face of the B-rep, in its order: the region (SurfaceModel::region id) it trims.
  const std::vector<std::int64_t>& face_regions() const;

  struct Impl;
  Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

//! \brief The trimmed B-rep of `model` over the context's points (the region of every point).
//! The regions are laid on a mesh (the scan's own, or a cloud's reconstruction at `cell_spacings`):
//! its faces take their points' regions, and where two regions' faces meet the mesh vertices are
//! moved to where the two surfaces meet (three at a corner), which gives the shared edges' curves.
//! \throw InputError when the model is not over the context's points or has no surfaces
CadModel build_cad_model(ScanContext& context, const SurfaceModel& model, const CadParams& params = {});

//! \brief Writes STEP (.step, .stp) or IGES (.igs, .iges), by the extension, atomically, in the
//! scan's input frame (the model is built in its local frame, Shape::origin added on writing).
//! \param units the model's length unit ("mm", "m", "inch", ...: what STEP and IGES name)
//! \throw InputError for another extension or when the file cannot be written
void write_cad(const CadModel& cad, const std::filesystem::path& path, const std::string& units = "mm");

//! \brief The trimmed faces as triangles, and the faces OCCT's mesher could not triangulate.
struct Tessellation {
  Shape mesh;
  std::vector<std::int64_t> unmeshed_regions;  //!< the regions of faces with no triangle
};

//! \brief The faces tessellated within `deflection` (model units, chordal; 0 = a tenth of the
//! model's tolerance), with the surfaces' normals and a `region` attribute per vertex; in the scan's local frame, with its origin. A face
//! the mesher fails on (its discretised border crosses itself at that deflection) is meshed up to
//! 1000 times coarser; one that fails even so is listed, not dropped unsaid. Each attempt at a
//! face has `face_seconds`: OCCT's mesher, which cannot be interrupted, runs in a child process
//! that is stopped then, and the face counts as failed at that deflection.
//! \throw InputError for a negative deflection or face_seconds <= 0.
Tessellation tessellate(const CadModel& cad, double deflection = 0.0, double face_seconds = 60.0);

}  // namespace scanfit
