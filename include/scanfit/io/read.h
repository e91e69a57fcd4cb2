#pragma once
//! \file
//! \brief Reading scans and meshes in any supported format.

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "scanfit/geometry/shape.h"
#include "scanfit/io/format.h"

namespace scanfit {

//! \brief What a reader saw besides the shape: format details and what it dropped or changed.
struct ReadInfo {
  Format format = Format::Ply;
  std::string encoding;                 //!< "ascii", "binary_little_endian", "binary_big_endian", "binary", "binary_compressed"
  std::size_t degenerate_faces = 0;     //!< faces dropped because a vertex index repeats (zero-area faces
                                        //!< with distinct indices are kept: that is topology's business)
  std::size_t polygons_triangulated = 0;//!< faces with more than 3 corners, fan-triangulated
  std::size_t nonfinite_points = 0;     //!< NaN/inf points dropped (PCD, organised clouds)
  std::size_t welded_vertices = 0;      //!< duplicate corners merged (STL)
  std::vector<std::string> warnings;    //!< one line each, e.g. an ignored element
  std::string empty_reason;             //!< why a file read without error holds no points, where the
                                        //!< reader can say more than that (e.g. "the file holds only comments")
};

//! \brief A shape and what the reader saw.
struct ReadResult {
  Shape shape;
  ReadInfo info;
};

//! \brief Reads a file, choosing the reader by content, then extension.
//!
//! Positions, normals where the format has them (PLY nx ny nz, OBJ vn, PCD normal_x/y/z, six XYZ
//! columns), triangles, and the other per-vertex values as attributes: every PLY vertex scalar with
//! its exact type, COFF and PCD colours as red green blue, extra XYZ columns as column_4..., PCD
//! fields of COUNT k as name_0..name_k-1. Faces of more than 3 corners are fan-triangulated, faces
//! repeating a vertex dropped, identical STL corners welded, non-finite PCD points dropped; ReadInfo
//! counts each. The rules of each format: the top of src/io/<format>.cpp.
//! \throw InputError naming the file and the place ("line N" for text, "byte N" for binary) for
//! anything malformed: truncated data, counts the file cannot hold, NaN/inf coordinates (but PCD),
//! non-numeric tokens, face indices out of range, faces under 3 corners, empty or unknown files.
ReadResult read_shape(const std::filesystem::path& path);

//! \brief Reads from bytes already in memory; `name` is used in error messages only. Used by the
//! fuzz targets and by read_shape.
ReadResult read_shape(std::span<const char> bytes, Format format, const std::string& name);

}  // namespace scanfit
