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
};

//! \brief A shape and what the reader saw.
struct ReadResult {
  Shape shape;
  ReadInfo info;
};

//! \brief Reads a file, choosing the reader by content, then extension.
//!
//! What each format gives (details at the top of src/io/<format>.cpp):
//! - PLY: x y z -> positions, nx ny nz -> normals (all three present), every other vertex scalar an
//!   attribute of its exact type; the `face` element's vertex_indices/vertex_index list -> triangles;
//!   other elements and properties are skipped with a warning.
//! - STL: corners with identical float bits welded (ReadInfo::welded_vertices); facet normals ignored.
//! - OBJ: v, vn, f (every index form). Normals are kept when the faces give each vertex one vn, or when
//!   there are as many vn as v and no corner contradicts that order; otherwise skipped with a warning.
//! - OFF/NOFF/COFF/CNOFF: COFF colours -> red green blue uchar (integers as 0..255, decimals as 0..1).
//! - XYZ/PTS/ASC/TXT: the first data line fixes the column count (a lone integer first line is a point
//!   count and skipped); 3: x y z; 6: x y z nx ny nz; other n >= 4: extra float attributes column_4...
//! - PCD: normal_x/y/z -> normals, rgb/rgba -> red green blue, COUNT k <= 64 fields -> name_0..name_k-1
//!   (larger ones skipped with a warning), points with non-finite x y z dropped (nonfinite_points).
//! Faces of n > 3 corners are fan-triangulated; a face repeating a vertex index is dropped and counted.
//! \throw InputError naming the file and the place for anything malformed: truncated data, declared
//! counts the file cannot hold, NaN/inf coordinates (except PCD, where such points are dropped and
//! counted), non-numeric tokens, face indices out of range, faces with fewer than 3 corners, empty
//! or unknown files. The place is "line N" for text, "byte N" (with "vertex N"/"face N") for binary.
ReadResult read_shape(const std::filesystem::path& path);

//! \brief Reads from bytes already in memory; `name` is used in error messages only. Used by the
//! fuzz targets and by read_shape.
ReadResult read_shape(std::span<const char> bytes, Format format, const std::string& name);

}  // namespace scanfit
