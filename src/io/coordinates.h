#pragma once
//! \file
//! \brief Private: turning the coordinates a reader parsed into Shape's origin, float offsets and,
//! where those do not hold them, the input's own coordinates (shape.h).

#include <string>
#include <string_view>

#include "scanfit/geometry/property_names.h"
#include "scanfit/geometry/shape.h"

namespace scanfit::io {

//! How the file stored its coordinates, which says where the reader left them.
enum class CoordinateStorage {
  Float,   //!< float: in shape.positions
  Double,  //!< double: in shape.input_coordinates, positions empty
  Text,    //!< decimal text: in shape.input_coordinates as parsed doubles, positions empty
};

//! Double when the file stores any of x, y, z as a scalar double (its precision is kept); else Text
//! for a text body; else Float.
inline CoordinateStorage coordinate_storage(bool double_axis, bool text) {
  return double_axis ? CoordinateStorage::Double : text ? CoordinateStorage::Text : CoordinateStorage::Float;
}

inline bool is_position_axis(std::string_view name) { return name == prop::k_x || name == prop::k_y || name == prop::k_z; }

//! Where a reader writes axis `axis` (0-2) of point 0, stride 3: a float position or normal, or a
//! double input coordinate.
inline float* float_axis(Shape& shape, bool position, int axis) {
  return (position ? shape.positions.data() : shape.normals.data())->data() + axis;
}
inline double* coordinate_axis(Shape& shape, int axis) { return shape.input_coordinates.data()->data() + axis; }

//! \brief Sets shape.origin (choose_origin()) and positions relative to it; keeps
//! input_coordinates only where offsets from the origin do not give the file's values back exactly
//! and the file held more than float (double, or text far from 0: text near 0 is read at float
//! precision, as float text has always been); sets double_coordinates for those.
//! \throw InputError naming file `name` and the vertex whose offset from the origin is beyond float
//! (a finite double such as 1e90 that no float position holds).
void place_coordinates(Shape& shape, CoordinateStorage storage, const std::string& name);

}  // namespace scanfit::io
