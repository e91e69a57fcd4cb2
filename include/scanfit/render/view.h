#pragma once
//! \file
//! \brief Where a picture is taken from: view directions (presets or a vector) and an orthographic
//! camera fitted to the model.

#include <span>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace scanfit {

//! \brief Orthographic camera. Pixel coordinates run right (x) and down (y) from the top-left
//! corner, pixel centres at half-integers. Orthographic so that straight lines stay straight and
//! reflection lines depend on the normal alone (the view vector is the same at every pixel).
struct Camera {
  Eigen::Vector3d eye{0, 0, 1};     //!< unit direction from the model toward the viewer
  Eigen::Vector3d right{1, 0, 0};   //!< unit, screen x in the world
  Eigen::Vector3d up{0, 1, 0};      //!< unit, screen -y in the world
  Eigen::Vector3d center{0, 0, 0};  //!< world point at the middle of the viewport
  double scale = 1.0;               //!< pixels per model unit
  int width = 1;                    //!< viewport, pixels
  int height = 1;
  double near_depth = 1.0;          //!< depth() of the model's nearest and farthest points, padded
  double far_depth = -1.0;

  //! \brief Pixel coordinates of a world point.
  Eigen::Vector2d project(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - center;
    return {0.5 * width + d.dot(right) * scale, 0.5 * height - d.dot(up) * scale};
  }
  //! \brief Distance toward the viewer, model units from `center`: larger is nearer.
  double depth(const Eigen::Vector3d& p) const { return (p - center).dot(eye); }
};

//! \brief The eye direction of a view: iso (from +x -y +z), top (+z), bottom (-z), front (-y),
//! back (+y), left (-x), right (+x), or a vector "x,y,z" pointing from the model to the viewer.
//! \throw InputError for anything else (or a zero vector).
Eigen::Vector3d view_direction(std::string_view text);

//! \brief Camera looking along -eye that fits every point into a width x height viewport with
//! `margin` (fraction of the smaller side) left free on each side. Screen up is world +z projected,
//! or +y when looking along z.
//! \throw InputError for a zero eye vector or a viewport under 8 pixels.
Camera fit_camera(std::span<const Eigen::Vector3f> positions, const Eigen::Vector3d& eye, int width, int height,
                  double margin = 0.04);

}  // namespace scanfit
