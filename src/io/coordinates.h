#pragma once
//! \file
//! \brief Private: turning the coordinates a reader parsed into Shape's origin, float offsets and,
//! where those do not hold them, the input's own coordinates (shape.h).

#include <string>

#include "scanfit/geometry/shape.h"

namespace scanfit::io {

//! How the file stored its coordinates, which says where the reader left them.
enum class CoordinateStorage {
  Float,   //!< float: in shape.positions
  Double,  //!< double: in shape.input_coordinates, positions empty
  Text,    //!< decimal text: in shape.input_coordinates as parsed doubles, positions empty
};

//! \brief Sets shape.origin (choose_origin()) and positions relative to it; keeps
//! input_coordinates only where offsets from the origin do not give the file's values back exactly
//! and the file held more than float (double, or text far from 0: text near 0 is read at float
//! precision, as float text has always been); sets double_coordinates for those.
//! \throw InputError naming file `name` and the vertex whose offset from the origin is beyond float
//! (a finite double such as 1e90 that no float position holds).
void place_coordinates(Shape& shape, CoordinateStorage storage, const std::string& name);

}  // namespace scanfit::io
