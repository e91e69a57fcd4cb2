#include "scanfit/viewer/viewer.h"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include <tiny_gltf.h>
#include <nlohmann/json.hpp>

#include "render/colormap.h"
#include "render/defaults.h"
#include "scanfit/core/errors.h"
#include "scanfit/io/write.h"
#include "viewer/page.h"

namespace scanfit {
namespace {

using namespace render_detail;

// Colour tables are looked up by the nearest texel: 1024 of them put a band edge within 1/2048 of
// the map's domain of where the pictures put it.
constexpr int k_table_size = 1024;
// Region ids travel as id + 1 in a normalized uint16 (0 = unassigned).
constexpr std::int32_t k_max_region = 65534;

std::string base64(std::string_view bytes) {
  static constexpr char k_alphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const std::uint32_t v = std::uint32_t(std::uint8_t(bytes[i])) << 16 | std::uint32_t(std::uint8_t(bytes[i + 1])) << 8 |
                            std::uint8_t(bytes[i + 2]);
    for (const int shift : {18, 12, 6, 0}) out += k_alphabet[(v >> shift) & 63];
  }
  if (i < bytes.size()) {
    std::uint32_t v = std::uint32_t(std::uint8_t(bytes[i])) << 16;
    if (i + 1 < bytes.size()) v |= std::uint32_t(std::uint8_t(bytes[i + 1])) << 8;
    out += k_alphabet[(v >> 18) & 63];
    out += k_alphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? k_alphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string base64(const std::vector<Colour>& colours) {
  return base64(std::string_view(reinterpret_cast<const char*>(colours.data()), colours.size() * sizeof(Colour)));
}

// gzip (RFC 1952), which the browser's DecompressionStream inflates.
std::string gzip(std::string_view bytes) {
  z_stream stream{};
  constexpr int k_gzip_window = 15 + 16;  // 2^15 bytes, with the gzip header and trailer
  if (deflateInit2(&stream, Z_DEFAULT_COMPRESSION, Z_DEFLATED, k_gzip_window, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    throw Error("viewer: cannot start zlib");
  std::string out(deflateBound(&stream, bytes.size()), '\0');
  stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
  stream.avail_in = static_cast<uInt>(bytes.size());
  stream.next_out = reinterpret_cast<Bytef*>(out.data());
  stream.avail_out = static_cast<uInt>(out.size());
  const int status = deflate(&stream, Z_FINISH);
  out.resize(stream.total_out);
  deflateEnd(&stream);
  if (status != Z_STREAM_END) throw Error("viewer: zlib could not compress the scene");
  return out;
}

nlohmann::json rgb(const Colour& c) { return {c[0], c[1], c[2]}; }

// A layer's channel in its geometry's packed scalars: attribute `_scalars<group>`, component `channel`.
struct Channel {
  std::size_t layer = 0;
  std::vector<std::uint16_t> values;
};

// What the page draws of one shape: its geometry once, and the channels of the layers on it.
struct Geometry {
  const Shape* shape = nullptr;
  std::unique_ptr<Shape> normals_copy;  // with_normals()' estimate, when the shape has none
  const Shape* drawn = nullptr;         // the shape, or its copy with normals
  double splat_radius = 0.0;
  std::vector<Channel> channels;
};

// The binary chunk and the glTF objects over it.
class SceneBuilder {
 public:
  int view(const void* data, std::size_t bytes, std::size_t stride, int target) {
    while (bin_.size() % 4) bin_.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = bin_.size();
    view.byteLength = bytes;
    view.byteStride = stride;
    view.target = target;
    const auto* begin = static_cast<const std::uint8_t*>(data);
    bin_.insert(bin_.end(), begin, begin + bytes);
    model_.bufferViews.push_back(view);
    return static_cast<int>(model_.bufferViews.size()) - 1;
  }
  int accessor(int view, int component, int type, std::size_t count, bool normalized, std::vector<double> min = {},
               std::vector<double> max = {}) {
    tinygltf::Accessor accessor;
    accessor.bufferView = view;
    accessor.componentType = component;
    accessor.type = type;
    accessor.count = count;
    accessor.normalized = normalized;
    accessor.minValues = std::move(min);
    accessor.maxValues = std::move(max);
    model_.accessors.push_back(accessor);
    return static_cast<int>(model_.accessors.size()) - 1;
  }
  tinygltf::Model& model() { return model_; }
  std::string glb() {
    model_.asset.version = "2.0";
    model_.asset.generator = std::string("scanfit ") + SCANFIT_VERSION;
    model_.extensionsUsed = {"KHR_mesh_quantization"};
    model_.extensionsRequired = {"KHR_mesh_quantization"};
    tinygltf::Buffer buffer;
    buffer.data = std::move(bin_);
    model_.buffers = {std::move(buffer)};
    std::ostringstream out;
    tinygltf::TinyGLTF writer;
    if (!writer.WriteGltfSceneToStream(&model_, out, false, true))
      throw Error("viewer: tinygltf could not write the scene");
    return std::move(out).str();
  }

 private:
  tinygltf::Model model_;
  std::vector<std::uint8_t> bin_;
};

// Positions as int16 normalized about the box's centre, one scale for all axes (so the normals need
// no rescaling), padded to 8 bytes for glTF's 4-byte alignment; the node's translation and scale
// put them back in model units (KHR_mesh_quantization).
void add_positions(SceneBuilder& scene, tinygltf::Node& node, tinygltf::Primitive& primitive, const Shape& shape) {
  const BoundingBox box = bounding_box(shape.positions);
  const Eigen::Vector3d centre = 0.5 * (box.min + box.max);
  const double half = std::max(0.5 * box.extent().maxCoeff(), 1e-30);
  std::vector<std::int16_t> quantized(4 * shape.size(), 0);
  Eigen::Vector3d low = Eigen::Vector3d::Constant(32767), high = -low;
  for (std::size_t i = 0; i < shape.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const double q = std::clamp(std::round((shape.positions[i][k] - centre[k]) / half * 32767.0), -32767.0, 32767.0);
      quantized[4 * i + k] = static_cast<std::int16_t>(q);
      low[k] = std::min(low[k], q), high[k] = std::max(high[k], q);
    }
  const int view = scene.view(quantized.data(), quantized.size() * 2, 8, TINYGLTF_TARGET_ARRAY_BUFFER);
  std::vector<double> min(3), max(3);
  for (int k = 0; k < 3; ++k) min[k] = low[k] / 32767.0, max[k] = high[k] / 32767.0;
  primitive.attributes["POSITION"] = scene.accessor(view, TINYGLTF_COMPONENT_TYPE_SHORT, TINYGLTF_TYPE_VEC3, shape.size(),
                                                    true, std::move(min), std::move(max));
  node.translation = {centre.x(), centre.y(), centre.z()};
  node.scale = {half, half, half};
}

// Normals as int16 normalized: int8's steps of 1/127 turn the reflected ray by up to a degree,
// which wiggles reflection lines of 9 degrees visibly; int16's do not.
void add_normals(SceneBuilder& scene, tinygltf::Primitive& primitive, const Shape& shape) {
  std::vector<std::int16_t> quantized(4 * shape.size(), 0);
  for (std::size_t i = 0; i < shape.size(); ++i) {
    const Eigen::Vector3f n = shape.normals[i].allFinite() ? shape.normals[i] : Eigen::Vector3f::UnitZ();
    for (int k = 0; k < 3; ++k)
      quantized[4 * i + k] = static_cast<std::int16_t>(std::lround(std::clamp(n[k], -1.0f, 1.0f) * 32767));
  }
  const int view = scene.view(quantized.data(), quantized.size() * 2, 8, TINYGLTF_TARGET_ARRAY_BUFFER);
  primitive.attributes["NORMAL"] =
      scene.accessor(view, TINYGLTF_COMPONENT_TYPE_SHORT, TINYGLTF_TYPE_VEC3, shape.size(), true);
}

void add_indices(SceneBuilder& scene, tinygltf::Primitive& primitive, const Shape& shape) {
  const std::size_t count = 3 * shape.triangles.size();
  if (shape.size() <= std::numeric_limits<std::uint16_t>::max()) {
    std::vector<std::uint16_t> indices;
    indices.reserve(count);
    for (const Triangle& t : shape.triangles)
      for (const std::uint32_t v : t) indices.push_back(static_cast<std::uint16_t>(v));
    const int view = scene.view(indices.data(), indices.size() * 2, 0, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    primitive.indices = scene.accessor(view, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_SCALAR, count, false);
  } else {
    const int view = scene.view(shape.triangles.data(), count * 4, 0, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    primitive.indices = scene.accessor(view, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, count, false);
  }
}

// The channels of a geometry, four to an attribute `_scalars<k>` (two when fewer remain: glTF
// aligns every vertex's element to 4 bytes); returns each channel's (attribute, component).
std::vector<std::pair<std::string, int>> add_channels(SceneBuilder& scene, tinygltf::Primitive& primitive,
                                                      const Geometry& geometry) {
  std::vector<std::pair<std::string, int>> where;
  const std::size_t n = geometry.drawn->size();
  for (std::size_t first = 0; first < geometry.channels.size(); first += 4) {
    const std::size_t used = std::min<std::size_t>(4, geometry.channels.size() - first);
    const std::size_t width = used <= 2 ? 2 : 4;
    std::vector<std::uint16_t> packed(width * n, 0);
    for (std::size_t c = 0; c < used; ++c) {
      const std::vector<std::uint16_t>& values = geometry.channels[first + c].values;
      for (std::size_t i = 0; i < n; ++i) packed[width * i + c] = values[i];
    }
    const std::string name = "_scalars" + std::to_string(first / 4);
    const int view = scene.view(packed.data(), packed.size() * 2, width * 2, TINYGLTF_TARGET_ARRAY_BUFFER);
    primitive.attributes[name] = scene.accessor(view, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                                width == 2 ? TINYGLTF_TYPE_VEC2 : TINYGLTF_TYPE_VEC4, n, true);
    for (std::size_t c = 0; c < used; ++c) where.emplace_back(name, static_cast<int>(c));
  }
  return where;
}

// A map's values as normalized uint16 over [low, high] of its finite values (non-finite ones at
// low), and that range.
std::vector<std::uint16_t> quantize(const std::vector<float>& values, double& low, double& high) {
  low = std::numeric_limits<double>::infinity(), high = -low;
  for (const float v : values)
    if (std::isfinite(v)) low = std::min<double>(low, v), high = std::max<double>(high, v);
  if (!(low <= high)) low = high = 0.0;
  const double step = high > low ? (high - low) / 65535.0 : 1.0;
  std::vector<std::uint16_t> out(values.size(), 0);
  for (std::size_t i = 0; i < values.size(); ++i)
    if (std::isfinite(values[i]))
      out[i] = static_cast<std::uint16_t>(std::lround(std::clamp((values[i] - low) / step, 0.0, 65535.0)));
  return out;
}

// The domain a value map's colour table spans: beyond it the maps saturate.
std::pair<double, double> table_domain(const ColourMap& map) {
  if (map.mode == RenderMode::Scalar) {
    if (map.maximum > map.minimum) return {map.minimum, map.maximum};
    return {map.minimum - 1.0, map.maximum + 1.0};
  }
  const double outer = std::max({map.range, map.tolerance, 1e-30});
  return {-outer, outer};
}

nlohmann::json legend_json(const ColourMap& map) {
  const std::optional<Legend> legend = map.legend();
  nlohmann::json out = {{"title", legend->title}, {"labels", legend->labels}, {"blocks", nlohmann::json::array()}};
  for (const Colour& c : legend->blocks) out["blocks"].push_back(rgb(c));
  if (legend->blocks.empty()) {
    out["gradient"] = nlohmann::json::array();
    for (int i = 0; i <= 8; ++i) out["gradient"].push_back(rgb(sequential(i / 8.0)));
  }
  return out;
}

void check_layers(std::span<const ViewerLayer> layers) {
  if (layers.empty()) throw InputError("viewer: no layers to show");
  std::set<std::string> names;
  for (const ViewerLayer& layer : layers) {
    if (layer.name.empty()) throw InputError("viewer: a layer without a name");
    if (!names.insert(layer.name).second) throw InputError("viewer: two layers named '" + layer.name + "'");
    if (!layer.shape) throw InputError("viewer: layer '" + layer.name + "' has no shape");
    if (layer.shape->size() == 0) throw InputError("viewer: layer '" + layer.name + "' has no points");
    const RenderMode mode = layer.colouring.mode;
    if (mode == RenderMode::Reflection)
      throw InputError("viewer: layer '" + layer.name + "': reflection lines are the page's, not a layer's colouring");
  }
}

}  // namespace

bool viewer_available() { return !viewer_detail::k_page_template.empty(); }

ViewerResult write_viewer(std::span<const ViewerLayer> layers, const std::filesystem::path& path,
                          const ViewerParams& params) {
  if (!viewer_available()) throw Error("this scanfit was built without the viewer (configured with -DSCANFIT_VIEWER=OFF)");
  check_layers(layers);

  std::vector<Geometry> geometries;
  std::map<const Shape*, std::size_t> geometry_of;
  for (const ViewerLayer& layer : layers) {
    if (geometry_of.contains(layer.shape)) continue;
    geometry_of[layer.shape] = geometries.size();
    Geometry& g = geometries.emplace_back();
    g.shape = layer.shape;
    g.normals_copy = std::make_unique<Shape>();
    g.drawn = &with_normals(*layer.shape, *g.normals_copy);
    if (!g.shape->is_mesh()) g.splat_radius = splat_radius(*g.shape, params.splat_radius, params.spacing);
  }

  nlohmann::json layer_settings = nlohmann::json::array();
  std::vector<std::pair<std::size_t, std::size_t>> channel_of;  // layer -> (geometry, channel), for value and region maps
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const ViewerLayer& layer = layers[l];
    ColourMap map;
    try {
      map = colour_map(*layer.shape, layer.colouring);
    } catch (const InputError& e) {
      throw InputError("viewer: layer '" + layer.name + "': " + e.what());
    }
    const std::size_t g = geometry_of.at(layer.shape);
    nlohmann::json entry = {{"name", layer.name}, {"geometry", g}, {"visible", layer.visible}, {"quantity", map.quantity}};
    if (map.by_value()) {
      double low = 0, high = 0;
      geometries[g].channels.push_back({l, quantize(map.values, low, high)});
      const auto [from, to] = table_domain(map);
      std::vector<Colour> table(k_table_size);
      for (int i = 0; i < k_table_size; ++i) table[i] = map.colour(from + (to - from) * (i + 0.5) / k_table_size);
      entry.update({{"colour", "values"},
                    {"quantized", {low, high}},
                    {"domain", {from, to}},
                    {"lut", base64(table)},
                    {"legend", legend_json(map)}});
    } else if (map.mode == RenderMode::Regions) {
      std::int32_t largest = -1;
      std::vector<std::uint16_t> ids(map.regions.size());
      for (std::size_t i = 0; i < ids.size(); ++i) {
        const std::int32_t r = std::max(map.regions[i], -1);
        if (r > k_max_region)
          throw InputError("viewer: layer '" + layer.name + "': region id " + std::to_string(r) + " over " +
                           std::to_string(k_max_region));
        largest = std::max(largest, r);
        ids[i] = static_cast<std::uint16_t>(r + 1);
      }
      geometries[g].channels.push_back({l, std::move(ids)});
      std::vector<Colour> palette;
      for (std::int32_t r = -1; r <= largest; ++r) palette.push_back(region_colour(r));
      entry.update({{"colour", "regions"}, {"palette", base64(palette)}});
    } else {
      entry["colour"] = "plain";
    }
    layer_settings.push_back(entry);
  }

  SceneBuilder scene;
  tinygltf::Scene root;
  nlohmann::json geometry_settings = nlohmann::json::array();
  ViewerResult result;
  for (std::size_t g = 0; g < geometries.size(); ++g) {
    const Geometry& geometry = geometries[g];
    const Shape& shape = *geometry.drawn;
    tinygltf::Node node;
    node.name = "geometry" + std::to_string(g);
    tinygltf::Primitive primitive;
    primitive.mode = shape.is_mesh() ? TINYGLTF_MODE_TRIANGLES : TINYGLTF_MODE_POINTS;
    add_positions(scene, node, primitive, shape);
    add_normals(scene, primitive, shape);
    if (shape.is_mesh()) add_indices(scene, primitive, shape);
    const auto where = add_channels(scene, primitive, geometry);
    for (std::size_t c = 0; c < where.size(); ++c) {
      nlohmann::json& entry = layer_settings[geometry.channels[c].layer];
      entry["attribute"] = where[c].first;
      entry["channel"] = where[c].second;
    }
    tinygltf::Mesh mesh;
    mesh.primitives.push_back(std::move(primitive));
    scene.model().meshes.push_back(std::move(mesh));
    node.mesh = static_cast<int>(scene.model().meshes.size()) - 1;
    scene.model().nodes.push_back(std::move(node));
    root.nodes.push_back(static_cast<int>(g));
    geometry_settings.push_back({{"node", "geometry" + std::to_string(g)},
                                 {"kind", shape.is_mesh() ? "triangles" : "points"},
                                 {"points", shape.size()},
                                 {"triangles", shape.triangles.size()},
                                 {"splat_radius", geometry.splat_radius}});
    result.vertices += shape.size();
    result.triangles += shape.triangles.size();
  }
  scene.model().scenes.push_back(std::move(root));
  scene.model().defaultScene = 0;
  const std::string glb = scene.glb();
  result.scene_bytes = glb.size();
  result.geometries = geometries.size();

  const LineLights lights = resolved_lights(*layers.front().shape, params.lights);
  const nlohmann::json settings = {{"title", params.title},
                                   {"generator", std::string("scanfit ") + SCANFIT_VERSION},
                                   {"scene", {{"encoding", params.compress ? "gzip" : "none"}, {"bytes", glb.size()}}},
                                   {"lighting",
                                    {{"ambient", Lighting::ambient},
                                     {"diffuse", Lighting::diffuse},
                                     {"specular", Lighting::specular},
                                     {"shininess", Lighting::shininess},
                                     {"light", {Lighting::light_right, Lighting::light_up, Lighting::light_eye}}}},
                                   {"colours",
                                    {{"background", rgb(k_background)},
                                     {"grey", rgb(k_shaded_grey)},
                                     {"stripe_dark", k_stripe_dark},
                                     {"stripe_lit", k_stripe_lit}}},
                                   {"lights",
                                    {{"direction", {lights.direction.x(), lights.direction.y(), lights.direction.z()}},
                                     {"stripes", std::max(1.0, std::round(2.0 * M_PI / lights.spacing))}}},
                                   {"view", {{"eye", {params.eye.x(), params.eye.y(), params.eye.z()}}}},
                                   {"geometries", geometry_settings},
                                   {"layers", layer_settings}};
  // Inside a <script> element "</" could end it early; JSON may write it "<\/".
  std::string settings_text = settings.dump();
  for (std::size_t at = 0; (at = settings_text.find("</", at)) != std::string::npos; at += 3)
    settings_text.replace(at, 2, "<\\/");

  const std::string_view page = viewer_detail::k_page_template;
  const std::size_t settings_at = page.find(viewer_detail::k_settings_marker);
  const std::size_t scene_at = page.find(viewer_detail::k_scene_marker);
  if (settings_at == page.npos || scene_at == page.npos || scene_at < settings_at)
    throw Error("viewer: the embedded page has no place for its settings and scene");
  std::string html;
  const std::string scene_text = base64(params.compress ? gzip(glb) : glb);
  html.reserve(page.size() + settings_text.size() + scene_text.size());
  html.append(page.substr(0, settings_at));
  html.append(settings_text);
  html.append(page.substr(settings_at + viewer_detail::k_settings_marker.size(),
                          scene_at - settings_at - viewer_detail::k_settings_marker.size()));
  html.append(scene_text);
  html.append(page.substr(scene_at + viewer_detail::k_scene_marker.size()));
  write_text_file(path, html);
  result.page_bytes = html.size();
  return result;
}

}  // namespace scanfit
