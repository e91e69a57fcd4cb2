#pragma once
// The viewer's page, generated at build time (cmake/embed_viewer.cmake): web/viewer.html with the
// esbuild bundle of web/src (three.js and the viewer) inlined, and the markers where a written
// page gets its settings and its scene. Empty in a build without the viewer (SCANFIT_VIEWER=OFF).

#include <string_view>

namespace scanfit::viewer_detail {

extern const std::string_view k_page_template;

inline constexpr std::string_view k_settings_marker = "<!--scanfit:settings-->";
inline constexpr std::string_view k_scene_marker = "<!--scanfit:scene-->";

}  // namespace scanfit::viewer_detail
