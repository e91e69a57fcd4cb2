#pragma once
//! \file
//! \brief Off-screen rasterization (Mesa OSMesa, software llvmpipe) of a mesh or a cloud of
//! oriented splats into per-pixel geometry: the picture modes colour it afterwards.

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "scanfit/geometry/shape.h"
#include "scanfit/render/view.h"

namespace scanfit {

//! \brief Per-pixel geometry of a rendered view, row-major from the top-left pixel.
struct Frame {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> covered;    //!< 1 where the model is seen
  std::vector<Eigen::Vector3f> normal;  //!< interpolated unit normal, turned toward the viewer
  std::vector<float> scalar;            //!< interpolated per-vertex value (0 without one)
  std::vector<std::int32_t> region;     //!< per-vertex id of the triangle's first corner (-1 without one)
  std::vector<float> depth;             //!< Camera::depth() of the surface seen, model units (larger is nearer)
  double scale = 1.0;                   //!< pixels per model unit (the camera's)

  std::size_t index(int x, int y) const { return static_cast<std::size_t>(y) * width + x; }
};

struct RasterInputs {
  std::span<const float> scalar;          //!< one per vertex, or empty
  std::span<const std::int32_t> region;   //!< one per vertex, or empty
  double splat_radius = 0.0;              //!< clouds: disc radius, model units (> 0 required for a cloud)
};

//! \brief Rasterizes `shape` as the camera sees it: triangles with normals and values interpolated
//! per pixel (so reflection lines are as smooth as the surface), or, for a cloud, one disc of
//! `splat_radius` per point in the plane of its normal. Depth-tested; deterministic.
//! \param shape  positions and unit normals (required)
//! \throw InputError when normals or the splat radius are missing or an input has the wrong length;
//! Error when no off-screen GL context can be made.
Frame rasterize(const Shape& shape, const Camera& camera, const RasterInputs& inputs = {});

}  // namespace scanfit
