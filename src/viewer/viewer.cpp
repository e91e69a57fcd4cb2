#include "scanfit/viewer/viewer.h"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <set>
#include <sstream>

#include <tiny_gltf.h>
#include <nlohmann/json.hpp>

#include "render/colormap.h"
#include "render/defaults.h"
#include "scanfit/core/errors.h"
#include "scanfit/io/write.h"
#include "scanfit/neighbors/kdtree.h"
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

// One per-vertex channel of a geometry's packed scalars (a value or region map of a layer).
struct Channel {
  std::size_t layer = 0;
  std::vector<std::uint16_t> values;  // in the shape's vertex order
};

// A shape with its normals: its own, else with_normals()' estimate.
struct Drawn {
  const Shape* shape = nullptr;
  std::unique_ptr<Shape> copy;
  const Shape* with_normals = nullptr;
};

Drawn drawn(const Shape& shape) {
  Drawn out{&shape, std::make_unique<Shape>(), nullptr};
  out.with_normals = &render_detail::with_normals(shape, *out.copy);
  return out;
}

// What the page draws of one shape: its geometry once, the shapes that move its vertices (morph
// targets), and the channels of the layers on any of them.
struct Geometry {
  Drawn base;
  std::vector<Drawn> targets;
  double splat_radius = 0.0;
  std::vector<Channel> channels;
  std::vector<std::uint32_t> order;  // vertex of rank r in the page: a cloud's Morton order, else r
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

// Positions as int16 normalized about the centre of the box of the base and its targets, one
// scale for all axes (so the normals need no rescaling), padded to 8 bytes for glTF's 4-byte
// alignment; the node's translation and scale put them back in model units (KHR_mesh_quantization).
// A target's positions are int16 deltas from the base's (a morph target), small numbers that take
// a fraction of the room once compressed.
class Quantizer {
 public:
  explicit Quantizer(const Geometry& geometry) : order_(geometry.order) {
    BoundingBox box = bounding_box(geometry.base.shape->positions);
    for (const Drawn& target : geometry.targets) {
      const BoundingBox more = bounding_box(target.shape->positions);
      box.extend(more.min), box.extend(more.max);
    }
    centre_ = 0.5 * (box.min + box.max);
    half_ = std::max(0.5 * box.extent().maxCoeff(), 1e-30);
  }
  std::vector<std::int16_t> positions(const Shape& shape) const {
    std::vector<std::int16_t> out(4 * order_.size(), 0);
    for (std::size_t r = 0; r < order_.size(); ++r)
      for (int k = 0; k < 3; ++k)
        out[4 * r + k] = static_cast<std::int16_t>(
            std::clamp(std::round((shape.positions[order_[r]][k] - centre_[k]) / half_ * 32767.0), -32767.0, 32767.0));
    return out;
  }
  const Eigen::Vector3d& centre() const { return centre_; }
  double half() const { return half_; }

 private:
  const std::vector<std::uint32_t>& order_;
  Eigen::Vector3d centre_;
  double half_ = 1.0;
};

// The least and greatest of each of the first three of four int16 per vertex: glTF bounds of a
// normalized accessor are its stored integers (a reader divides them by 32767).
void extremes(const std::vector<std::int16_t>& values, std::vector<double>& min, std::vector<double>& max) {
  min.assign(3, 32767.0), max.assign(3, -32767.0);
  for (std::size_t i = 0; i < values.size(); i += 4)
    for (int k = 0; k < 3; ++k)
      min[k] = std::min<double>(min[k], values[i + k]), max[k] = std::max<double>(max[k], values[i + k]);
}

int add_vectors(SceneBuilder& scene, const std::vector<std::int16_t>& values, bool with_extremes) {
  const int view = scene.view(values.data(), values.size() * 2, 8, TINYGLTF_TARGET_ARRAY_BUFFER);
  std::vector<double> min, max;
  if (with_extremes) extremes(values, min, max);
  return scene.accessor(view, TINYGLTF_COMPONENT_TYPE_SHORT, TINYGLTF_TYPE_VEC3, values.size() / 4, true, std::move(min),
                        std::move(max));
}

// Normals as int16 normalized rounded to 1/511 (10 bits): int8's steps of 1/127 turn a reflected
// ray by up to a degree, which wiggles a mesh's reflection lines of 9 degrees visibly, and the six
// bits more than 10 are noise that does not compress (on the 1M-point panel's smoothed normals:
// 5.1 MB gzip'd at 16 bits, 1.2 MB at 10).
std::vector<std::int16_t> normals(const Shape& shape, const std::vector<std::uint32_t>& order) {
  constexpr int k_steps = 511, k_scale = 64;  // 511 x 64 = 32704: the unit vector a little short
  std::vector<std::int16_t> out(4 * order.size(), 0);
  for (std::size_t r = 0; r < order.size(); ++r) {
    const Eigen::Vector3f& raw = shape.normals[order[r]];
    const Eigen::Vector3f n = raw.allFinite() ? raw : Eigen::Vector3f::UnitZ();
    for (int k = 0; k < 3; ++k)
      out[4 * r + k] = static_cast<std::int16_t>(std::lround(std::clamp(n[k], -1.0f, 1.0f) * k_steps) * k_scale);
  }
  return out;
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
  const std::vector<std::uint32_t>& order = geometry.order;
  for (std::size_t first = 0; first < geometry.channels.size(); first += 4) {
    const std::size_t used = std::min<std::size_t>(4, geometry.channels.size() - first);
    const std::size_t width = used <= 2 ? 2 : 4;
    std::vector<std::uint16_t> packed(width * order.size(), 0);
    for (std::size_t c = 0; c < used; ++c) {
      const std::vector<std::uint16_t>& values = geometry.channels[first + c].values;
      for (std::size_t r = 0; r < order.size(); ++r) packed[width * r + c] = values[order[r]];
    }
    const std::string name = "_scalars" + std::to_string(first / 4);
    const int view = scene.view(packed.data(), packed.size() * 2, width * 2, TINYGLTF_TARGET_ARRAY_BUFFER);
    primitive.attributes[name] = scene.accessor(view, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                                width == 2 ? TINYGLTF_TYPE_VEC2 : TINYGLTF_TYPE_VEC4, order.size(), true);
    for (std::size_t c = 0; c < used; ++c) where.emplace_back(name, static_cast<int>(c));
  }
  return where;
}

// One geometry as a node and a mesh of one primitive: the base's positions and normals, its
// triangles (renumbered by the order), each target's position deltas as a morph target (named in
// the mesh's extras.targetNames, as Blender and three.js read them) and its normals as
// `_normals<k>`, and the packed channels.
void add_geometry(SceneBuilder& scene, const Geometry& geometry, std::size_t index,
                  const std::vector<std::string>& target_names, nlohmann::json& layer_settings) {
  const Shape& base = *geometry.base.with_normals;
  const Quantizer quantizer(geometry);
  tinygltf::Node node;
  node.name = "geometry" + std::to_string(index);
  node.translation = {quantizer.centre().x(), quantizer.centre().y(), quantizer.centre().z()};
  node.scale = {quantizer.half(), quantizer.half(), quantizer.half()};
  tinygltf::Primitive primitive;
  primitive.mode = base.is_mesh() ? TINYGLTF_MODE_TRIANGLES : TINYGLTF_MODE_POINTS;
  const std::vector<std::int16_t> positions = quantizer.positions(base);
  primitive.attributes["POSITION"] = add_vectors(scene, positions, true);
  primitive.attributes["NORMAL"] = add_vectors(scene, normals(base, geometry.order), false);
  if (base.is_mesh()) add_indices(scene, primitive, base);  // meshes keep their order
  tinygltf::Value::Array names;
  for (std::size_t t = 0; t < geometry.targets.size(); ++t) {
    std::vector<std::int16_t> delta = quantizer.positions(*geometry.targets[t].shape);
    for (std::size_t i = 0; i < delta.size(); ++i) delta[i] = static_cast<std::int16_t>(delta[i] - positions[i]);
    primitive.targets.push_back({{"POSITION", add_vectors(scene, delta, true)}});
    primitive.attributes["_normals" + std::to_string(t)] =
        add_vectors(scene, normals(*geometry.targets[t].with_normals, geometry.order), false);
    names.emplace_back(target_names[t]);
  }
  const auto where = add_channels(scene, primitive, geometry);
  for (std::size_t c = 0; c < where.size(); ++c) {
    nlohmann::json& entry = layer_settings[geometry.channels[c].layer];
    entry["attribute"] = where[c].first;
    entry["channel"] = where[c].second;
  }
  tinygltf::Mesh mesh;
  if (!names.empty()) mesh.extras = tinygltf::Value(tinygltf::Value::Object{{"targetNames", tinygltf::Value(names)}});
  mesh.primitives.push_back(std::move(primitive));
  scene.model().meshes.push_back(std::move(mesh));
  node.mesh = static_cast<int>(scene.model().meshes.size()) - 1;
  scene.model().nodes.push_back(std::move(node));
}

// Whether `moved` can be a morph target of `base`: the same vertices (count and triangles) and no
// vertex moved by more than a quarter of the base's box, so every delta fits int16 with room.
bool fits_as_target(const Shape& moved, const Shape& base) {
  if (moved.size() != base.size() || moved.triangles != base.triangles) return false;
  const double quarter = 0.25 * bounding_box(base.positions).extent().maxCoeff();
  for (std::size_t i = 0; i < base.size(); ++i)
    if ((moved.positions[i] - base.positions[i]).cwiseAbs().maxCoeff() > quarter) return false;
  return true;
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

// Regions have no scale: the legend names the first ids' colours (labels at the blocks' middles).
nlohmann::json region_legend(std::int32_t largest) {
  constexpr std::int32_t k_shown = 12;
  nlohmann::json out = {{"title", std::to_string(largest + 1) + " ids"},
                        {"centred", true},
                        {"blocks", {rgb(region_colour(-1))}},
                        {"labels", {"unassigned"}}};
  for (std::int32_t r = 0; r <= std::min(largest, k_shown - 1); ++r) {
    out["blocks"].push_back(rgb(region_colour(r)));
    out["labels"].push_back(std::to_string(r));
  }
  if (largest >= k_shown) out["labels"].back() = std::to_string(k_shown - 1) + " ...";
  return out;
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

}  // namespace

bool viewer_available() { return !viewer_detail::k_page_template.empty(); }

void check_viewer_layers(std::span<const ViewerLayer> layers) {
  if (layers.empty()) throw InputError("viewer: no layers to show");
  std::set<std::string> names;
  for (const ViewerLayer& layer : layers) {
    if (layer.name.empty()) throw InputError("viewer: a layer without a name");
    if (!names.insert(layer.name).second) throw InputError("viewer: two layers named '" + layer.name + "'");
    if (!layer.shape) throw InputError("viewer: layer '" + layer.name + "' has no shape");
    if (layer.shape->size() == 0) throw InputError("viewer: layer '" + layer.name + "' has no points");
    if (layer.colouring.mode == RenderMode::Reflection)
      throw InputError("viewer: layer '" + layer.name + "': reflection lines are the page's, not a layer's colouring");
    ColourMap map;
    try {
      map = colour_map(*layer.shape, layer.colouring);
    } catch (const InputError& e) {
      throw InputError("viewer: layer '" + layer.name + "': " + e.what());
    }
    for (const std::int32_t r : map.regions)
      if (r > k_max_region)
        throw InputError("viewer: layer '" + layer.name + "': region id " + std::to_string(r) + " over " +
                         std::to_string(k_max_region));
  }
}

namespace {

// How layer `l` is coloured, for its settings entry; its per-vertex values or region ids go into
// the geometry as a channel.
nlohmann::json colouring(const ColourMap& map, std::size_t l, Geometry& geometry) {
  if (map.by_value()) {
    double low = 0, high = 0;
    geometry.channels.push_back({l, quantize(map.values, low, high)});
    const auto [from, to] = table_domain(map);
    std::vector<Colour> table(k_table_size);
    for (int i = 0; i < k_table_size; ++i) table[i] = map.colour(from + (to - from) * (i + 0.5) / k_table_size);
    return {{"colour", "values"},
            {"quantized", {low, high}},
            {"domain", {from, to}},
            {"lut", base64(table)},
            {"legend", legend_json(map)}};
  }
  if (map.mode != RenderMode::Regions) return {{"colour", "plain"}};
  std::int32_t largest = -1;
  std::vector<std::uint16_t> ids(map.regions.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const std::int32_t r = std::max(map.regions[i], -1);
    largest = std::max(largest, r);
    ids[i] = static_cast<std::uint16_t>(r + 1);
  }
  geometry.channels.push_back({l, std::move(ids)});
  std::vector<Colour> palette;
  for (std::int32_t r = -1; r <= largest; ++r) palette.push_back(region_colour(r));
  return {{"colour", "regions"}, {"palette", base64(palette)}, {"legend", region_legend(largest)}};
}

// The embedded page with its settings and scene put in their places.
std::string page_html(const nlohmann::json& settings, const std::string& glb, bool compress) {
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
  const std::string scene_text = base64(compress ? gzip(glb) : glb);
  html.reserve(page.size() + settings_text.size() + scene_text.size());
  html.append(page.substr(0, settings_at));
  html.append(settings_text);
  html.append(page.substr(settings_at + viewer_detail::k_settings_marker.size(),
                          scene_at - settings_at - viewer_detail::k_settings_marker.size()));
  html.append(scene_text);
  html.append(page.substr(scene_at + viewer_detail::k_scene_marker.size()));
  return html;
}

}  // namespace

ViewerResult write_viewer(std::span<const ViewerLayer> layers, const std::filesystem::path& path,
                          const ViewerParams& params) {
  if (!viewer_available()) throw Error("this scanfit was built without the viewer (configured with -DSCANFIT_VIEWER=OFF)");
  check_viewer_layers(layers);

  // Geometries: one per distinct shape, but a shape that moves another layer's vertices becomes a
  // morph target of that shape's geometry when it fits as one.
  std::vector<Geometry> geometries;
  struct Place {
    std::size_t geometry = 0;
    int target = -1;  // the base itself
  };
  std::map<const Shape*, Place> place_of;
  auto add_base = [&](const Shape& shape) {
    place_of[&shape] = Place{geometries.size(), -1};
    Geometry& g = geometries.emplace_back();
    g.base = drawn(shape);
    if (!shape.is_mesh()) g.splat_radius = splat_radius(shape, params.splat_radius, params.spacing);
    g.order = shape.is_mesh() ? std::vector<std::uint32_t>() : morton_order(shape.positions);
    if (shape.is_mesh()) {
      g.order.resize(shape.size());
      std::iota(g.order.begin(), g.order.end(), 0u);
    }
  };
  for (const ViewerLayer& layer : layers)
    if (!layer.base && !place_of.contains(layer.shape)) add_base(*layer.shape);
  std::vector<std::vector<std::string>> target_names;
  for (const ViewerLayer& layer : layers) {
    if (!layer.base || place_of.contains(layer.shape)) continue;
    const auto base = place_of.find(layer.base);
    if (base == place_of.end() || base->second.target >= 0)
      throw InputError("viewer: layer '" + layer.name + "' moves a shape that no layer shows as itself");
    if (fits_as_target(*layer.shape, *layer.base)) {
      Geometry& g = geometries[base->second.geometry];
      place_of[layer.shape] = Place{base->second.geometry, static_cast<int>(g.targets.size())};
      g.targets.push_back(drawn(*layer.shape));
    } else {
      add_base(*layer.shape);
    }
  }

  nlohmann::json layer_settings = nlohmann::json::array();
  target_names.resize(geometries.size());
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const ViewerLayer& layer = layers[l];
    const ColourMap map = colour_map(*layer.shape, layer.colouring);
    const Place place = place_of.at(layer.shape);
    nlohmann::json entry = {
        {"name", layer.name}, {"geometry", place.geometry}, {"visible", layer.visible}, {"quantity", map.quantity}};
    if (place.target >= 0) {
      entry["target"] = place.target;
      std::vector<std::string>& names = target_names[place.geometry];
      if (names.size() <= static_cast<std::size_t>(place.target)) names.push_back(layer.name);
    }
    entry.update(colouring(map, l, geometries[place.geometry]));
    layer_settings.push_back(entry);
  }

  SceneBuilder scene;
  tinygltf::Scene root;
  nlohmann::json geometry_settings = nlohmann::json::array();
  ViewerResult result;
  for (std::size_t g = 0; g < geometries.size(); ++g) {
    const Shape& shape = *geometries[g].base.with_normals;
    add_geometry(scene, geometries[g], g, target_names[g], layer_settings);
    root.nodes.push_back(static_cast<int>(g));
    geometry_settings.push_back({{"node", "geometry" + std::to_string(g)},
                                 {"kind", shape.is_mesh() ? "triangles" : "points"},
                                 {"points", shape.size()},
                                 {"triangles", shape.triangles.size()},
                                 {"splat_radius", geometries[g].splat_radius}});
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
  const std::string html = page_html(settings, glb, params.compress);
  write_text_file(path, html);
  result.page_bytes = html.size();
  return result;
}

}  // namespace scanfit
