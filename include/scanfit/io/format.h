#pragma once
//! \file
//! \brief File formats and their detection by content, then extension.

#include <filesystem>
#include <optional>
#include <span>
#include <string_view>

namespace scanfit {

enum class Format { Ply, Stl, Obj, Off, Xyz, Pcd };

//! \brief Lower-case name: ply, stl, obj, off, xyz, pcd.
std::string_view format_name(Format format);

//! \brief Format from the extension alone (.ply .stl .obj .off .xyz .pts .asc .txt .pcd, any case).
std::optional<Format> format_from_extension(const std::filesystem::path& path);

//! \brief Format from the first bytes of a file (magic words and the shape of the first lines);
//! falls back to the extension when the content is ambiguous (e.g. plain numbers).
//! Checked in order: "ply" magic; the binary STL size formula 84 + 50 n (this takes `head.size()`
//! as the file size, so pass the whole file to detect binary STL by content); then the first lines
//! that are not blank or comments: "# .PCD", VERSION or FIELDS (PCD), OFF/NOFF/COFF..., "solid" with
//! "facet" somewhere in `head` (ascii STL), OBJ statements (v, vn, f after optional o/g/mtllib...).
//! \return nullopt when neither tells.
std::optional<Format> detect_format(std::span<const char> head, const std::filesystem::path& path);

}  // namespace scanfit
