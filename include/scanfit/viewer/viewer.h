#pragma once
//! \file
//! \brief `scanfit view`: one self-contained HTML page (three.js, bundled at build time) that shows
//! scans, meshes and their colour maps in a browser, opened from disk with no server, with
//! reflection lines computed in the shader as the user turns the part.

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>

#include <Eigen/Core>

#include "scanfit/geometry/shape.h"
#include "scanfit/render/picture.h"
#include "scanfit/render/reflection.h"

namespace scanfit {

//! \brief One entry of the page's layer list: a geometry and how it is coloured.
struct ViewerLayer {
  std::string name;              //!< shown in the layer list, e.g. "deviation"; unique in a page
  const Shape* shape = nullptr;  //!< positions, normals (estimated when absent), triangles; layers
                                 //!< with the same shape share its geometry in the page
  //! the colouring, as a picture's: mode Shaded (plain grey), Regions, Curvature, Deviation or
  //! Scalar, with that mode's scalar, curvature, range and tolerance; the other fields are unused
  RenderParams colouring;
  bool visible = false;  //!< shown when the page opens
  //! the shape of another layer whose vertices this shape's are, moved (the same count and
  //! triangles; e.g. the scan before smoothing and the surface model, both over the smoothed scan):
  //! stored as a morph target of it, position deltas that take a fraction of the room; when a
  //! vertex moved by more than a quarter of the box, the shape is stored on its own
  const Shape* base = nullptr;
};

struct ViewerParams {
  std::string title;              //!< the page's heading, e.g. the input file
  Eigen::Vector3d eye{1, -1, 1};  //!< the first view, from the model toward the viewer
  LineLights lights;              //!< reflection lines at the first view; zero direction = the
                                  //!< longest bounding-box axis of the first layer's shape
  double splat_radius = 0.0;      //!< clouds: disc radius, model units; 0 = 0.9 x mean spacing
  double spacing = 0.0;           //!< the clouds' mean spacing when the caller has it, model units;
                                  //!< 0 = measured for each cloud
  bool compress = true;           //!< gzip the scene inside the page (the browser inflates it)
};

struct ViewerResult {
  std::size_t page_bytes = 0;   //!< the HTML file
  std::size_t scene_bytes = 0;  //!< the glTF (GLB) before compression and base64
  std::size_t geometries = 0;   //!< distinct shapes in the scene
  std::size_t vertices = 0;     //!< over the geometries
  std::size_t triangles = 0;
};

//! \brief Whether this build embeds the viewer's page (built with SCANFIT_VIEWER, the default).
bool viewer_available();

//! \brief Checks what write_viewer() refuses in its layers, before it spends time on them.
//! \throw InputError naming a layer for a missing property (as render() does), an empty or repeated
//! name, no shape, a shape without points, a reflection colouring, more than 65534 regions.
void check_viewer_layers(std::span<const ViewerLayer> layers);

//! \brief Writes the page: the layers' geometry as one binary glTF (KHR_mesh_quantization: int16
//! positions dequantized by their node's uniform scale, int16 normals of 10 bits, per-vertex values
//! as normalized uint16 with their range in the page's settings, region ids as uint16 into a
//! palette; a layer's shape that moves another's vertices as a morph target; a cloud's points in
//! Morton order, which compresses better)
//! inside the page as base64 (gzip-compressed unless `params.compress` is false), with each
//! layer's colour table and legend from the pictures' colour maps (render_detail::ColourMap), so
//! a layer looks as its `render` picture does. Written to a temporary file, then renamed.
//! \throw InputError for what check_viewer_layers() refuses; naming `path` when it cannot be
//! written; Error when the build has no viewer.
ViewerResult write_viewer(std::span<const ViewerLayer> layers, const std::filesystem::path& path,
                          const ViewerParams& params = {});

}  // namespace scanfit
