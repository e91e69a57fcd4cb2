#include "scanfit/fitting/surface_json.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "scanfit/core/errors.h"

namespace scanfit {
namespace {

nlohmann::json vector_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

template <class Points>
nlohmann::json points_json(const Points& points) {
  nlohmann::json out = nlohmann::json::array();
  for (const Eigen::Vector3d& p : points) out.push_back(vector_json(p));
  return out;
}

// The knot vector of a bicubic B-spline with `spans` uniform spans, ends clamped.
std::vector<double> uniform_knots(int spans) {
  std::vector<double> knots;
  for (int k = 0; k < spans + 7; ++k) knots.push_back(std::clamp(k - 3, 0, spans) / static_cast<double>(spans));
  return knots;
}

struct EntryReader {
  const nlohmann::json& json;
  const std::string& file;
  std::string where;

  [[noreturn]] void fail(const std::string& what) const { throw InputError::at(file, where, what); }
  const nlohmann::json& field(const char* name) const {
    if (!json.contains(name)) fail(std::string("missing \"") + name + "\"");
    return json.at(name);
  }
  double number(const char* name) const {
    const nlohmann::json& v = field(name);
    if (!v.is_number() || !std::isfinite(v.get<double>())) fail(std::string("\"") + name + "\" is not a finite number");
    return v.get<double>();
  }
  Eigen::Vector3d vector(const char* name, bool unit) const {
    const nlohmann::json& v = field(name);
    if (!v.is_array() || v.size() != 3) fail(std::string("\"") + name + "\" is not [x, y, z]");
    Eigen::Vector3d out;
    for (int i = 0; i < 3; ++i) {
      if (!v[i].is_number() || !std::isfinite(v[i].get<double>())) fail(std::string("\"") + name + "\" is not [x, y, z]");
      out[i] = v[i].get<double>();
    }
    if (unit) {
      if (!(out.norm() > 0.0)) fail(std::string("\"") + name + "\" is a zero vector");
      out.normalize();
    }
    return out;
  }
  // `count` points [x, y, z] in the array `name`.
  std::vector<Eigen::Vector3d> points(const char* name, std::size_t count) const {
    const nlohmann::json& array = field(name);
    if (!array.is_array() || array.size() != count)
      fail(std::string("\"") + name + "\" is not " + std::to_string(count) + " points [x, y, z]");
    std::vector<Eigen::Vector3d> out;
    for (std::size_t i = 0; i < count; ++i) {
      const std::string item = "control point " + std::to_string(i);
      const nlohmann::json holder{{item, array[i]}};
      out.push_back(EntryReader{holder, file, where}.vector(item.c_str(), false));
    }
    return out;
  }
  // A positive integer field.
  int count(const char* name) const {
    const nlohmann::json& v = field(name);
    if (!v.is_number_integer() || v.get<std::int64_t>() < 1 || v.get<std::int64_t>() > 1000)
      fail(std::string("\"") + name + "\" is not an integer from 1 to 1000");
    return v.get<int>();
  }
  // Every freeform surface here is bicubic.
  void check_cubic() const {
    if (json.contains("degree_u") && json["degree_u"] != 3) fail("\"degree_u\" must be 3 (bicubic)");
    if (json.contains("degree_v") && json["degree_v"] != 3) fail("\"degree_v\" must be 3 (bicubic)");
  }
  // Optional knot vectors must be the clamped uniform ones of `spans` spans.
  void check_knots(const char* name, int spans) const {
    if (!json.contains(name)) return;
    const nlohmann::json& knots = json[name];
    const std::vector<double> expected = uniform_knots(spans);
    bool same = knots.is_array() && knots.size() == expected.size();
    for (std::size_t k = 0; same && k < expected.size(); ++k)
      same = knots[k].is_number() && std::abs(knots[k].get<double>() - expected[k]) <= 1e-9;
    if (!same) fail(std::string("\"") + name + "\" must be the clamped uniform knots 0, 0, 0, 0, 1/n, ..., 1, 1, 1, 1");
  }
  double positive(const char* name) const {
    const double v = number(name);
    if (!(v > 0.0)) fail(std::string("\"") + name + "\" must be positive");
    return v;
  }
};

}  // namespace

nlohmann::json surface_to_json(const SurfaceEntry& entry, const Eigen::Vector3d& origin) {
  nlohmann::json out{{"id", entry.id}, {"region", entry.region}, {"type", surface_kind_name(entry.surface.kind())}};
  const Surface s = entry.surface.translated(origin);
  switch (s.kind()) {
    case SurfaceKind::Plane:
      out["normal"] = vector_json(s.as<Plane>().normal);
      out["offset"] = s.as<Plane>().offset;
      break;
    case SurfaceKind::Sphere:
      out["center"] = vector_json(s.as<Sphere>().center);
      out["radius"] = s.as<Sphere>().radius;
      break;
    case SurfaceKind::Cylinder:
      out["point"] = vector_json(s.as<Cylinder>().point);
      out["axis"] = vector_json(s.as<Cylinder>().axis);
      out["radius"] = s.as<Cylinder>().radius;
      break;
    case SurfaceKind::Cone:
      out["apex"] = vector_json(s.as<Cone>().apex);
      out["axis"] = vector_json(s.as<Cone>().axis);
      out["half_angle"] = s.as<Cone>().half_angle;
      break;
    case SurfaceKind::Bezier: {
      out["degree_u"] = 3;
      out["degree_v"] = 3;
      out["control_points"] = points_json(s.as<BezierPatch>().control);
      break;
    }
    case SurfaceKind::Spline: {
      const SplineSurface& spline = s.as<SplineSurface>();
      out["degree_u"] = 3;
      out["degree_v"] = 3;
      out["spans_u"] = spline.spans_u();
      out["spans_v"] = spline.spans_v();
      out["knots_u"] = uniform_knots(spline.spans_u());
      out["knots_v"] = uniform_knots(spline.spans_v());
      out["control_points"] = points_json(spline.control());
      break;
    }
  }
  out["points"] = entry.points;
  out["rms"] = entry.rms;
  out["max_error"] = entry.max_error;
  if (entry.tolerance > 0.0) out["tolerance"] = entry.tolerance;
  return out;
}

SurfaceEntry surface_from_json(const nlohmann::json& json, const std::string& file, const Eigen::Vector3d& origin) {
  const std::string where = json.is_object() && json.contains("id") && json["id"].is_number_integer()
                                ? "surface " + std::to_string(json["id"].get<std::int64_t>())
                                : "surface";
  const EntryReader read{json, file, where};
  if (!json.is_object()) read.fail("not an object");
  SurfaceEntry entry;
  if (!read.field("id").is_number_integer()) read.fail("\"id\" is not an integer");
  entry.id = json["id"].get<std::int64_t>();
  if (json.contains("region")) {
    if (!json["region"].is_number_integer()) read.fail("\"region\" is not an integer");
    entry.region = json["region"].get<std::int64_t>();
  }
  if (!read.field("type").is_string()) read.fail("\"type\" is not a string");
  const std::string type = json["type"].get<std::string>();
  if (type == "plane") {
    const Eigen::Vector3d raw = read.vector("normal", false);
    if (!(raw.norm() > 0.0)) read.fail("\"normal\" is a zero vector");
    entry.surface = Plane{raw.normalized(), read.number("offset") / raw.norm()};
  } else if (type == "sphere") {
    entry.surface = Sphere{read.vector("center", false), read.positive("radius")};
  } else if (type == "cylinder") {
    entry.surface = Cylinder{read.vector("point", false), read.vector("axis", true), read.positive("radius")};
  } else if (type == "cone") {
    const double angle = read.number("half_angle");
    if (!(angle > 0.0 && angle < std::numbers::pi / 2)) read.fail("\"half_angle\" must be in (0, pi/2) radians");
    entry.surface = Cone{read.vector("apex", false), read.vector("axis", true), angle};
  } else if (type == "bezier") {
    read.check_cubic();
    const std::vector<Eigen::Vector3d> control = read.points("control_points", 16);
    BezierPatch patch;
    std::copy(control.begin(), control.end(), patch.control.begin());
    entry.surface = patch;
  } else if (type == "spline") {
    read.check_cubic();
    const int spans_u = read.count("spans_u"), spans_v = read.count("spans_v");
    read.check_knots("knots_u", spans_u);
    read.check_knots("knots_v", spans_v);
    const std::size_t size = static_cast<std::size_t>(spans_u + 3) * static_cast<std::size_t>(spans_v + 3);
    entry.surface = SplineSurface(spans_u, spans_v, read.points("control_points", size));
  } else {
    read.fail("type \"" + type + "\" is not supported (plane, sphere, cylinder, cone, bezier, spline)");
  }
  if (json.contains("points") && json["points"].is_number_unsigned()) entry.points = json["points"].get<std::size_t>();
  if (json.contains("rms") && json["rms"].is_number()) entry.rms = json["rms"].get<double>();
  if (json.contains("max_error") && json["max_error"].is_number()) entry.max_error = json["max_error"].get<double>();
  if (json.contains("tolerance") && json["tolerance"].is_number()) entry.tolerance = json["tolerance"].get<double>();
  if (!origin.isZero()) entry.surface = entry.surface.translated(-origin);
  return entry;
}

SurfaceModel read_surface_model_json(const std::filesystem::path& path, const Eigen::Vector3d& origin) {
  const std::string file = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError::at(file, "", "cannot open");
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError::at(file, "byte " + std::to_string(e.byte), "not valid JSON");
  }
  return surface_model_from_json(doc, file, origin);
}

SurfaceModel surface_model_from_json(const nlohmann::json& doc, const std::string& file, const Eigen::Vector3d& origin) {
  if (!doc.is_object() || !doc.contains("surfaces") || !doc["surfaces"].is_array())
    throw InputError::at(file, "", "no \"surfaces\" array");
  SurfaceModel out;
  for (const nlohmann::json& entry : doc["surfaces"]) out.surfaces.push_back(surface_from_json(entry, file, origin));
  for (const auto& [key, value] :
       {std::pair{"noise_g0_threshold", &out.distance}, std::pair{"noise_g1_threshold", &out.angle}}) {
    if (!doc.contains(key)) continue;
    if (!doc[key].is_number() || !(doc[key].get<double>() >= 0.0) || !std::isfinite(doc[key].get<double>()))
      throw InputError::at(file, std::string("\"") + key + "\"", "must be a finite number >= 0");
    *value = doc[key].get<double>();
  }
  return out;
}

std::vector<SurfaceEntry> read_surfaces_json(const std::filesystem::path& path, const Eigen::Vector3d& origin) {
  return read_surface_model_json(path, origin).surfaces;
}

namespace {

nlohmann::json continuity_json(const Continuity& c) {
  return {{"gap_max", c.gap_max}, {"gap_mean", c.gap_mean}, {"angle_max", c.angle_max}, {"angle_mean", c.angle_mean}};
}

}  // namespace

nlohmann::json surface_model_json(const SurfaceModel& model, const Eigen::Vector3d& origin) {
  nlohmann::json doc{{"units", "model"}, {"surfaces", nlohmann::json::array()}};
  for (const SurfaceEntry& e : model.surfaces) doc["surfaces"].push_back(surface_to_json(e, origin));
  if (model.distance > 0.0) {
    doc["noise_g0_threshold"] = model.distance;
    doc["noise_g1_threshold"] = model.angle;
  }
  if (!model.seams.empty()) {
    nlohmann::json& continuity = doc["continuity"] = nlohmann::json::array();
    for (const Seam& seam : model.seams) {
      const SurfaceEntry& a = model.surfaces.at(seam.a);
      const SurfaceEntry& b = model.surfaces.at(seam.b);
      continuity.push_back({{"a", a.id},
                            {"b", b.id},
                            {"region_a", a.region},
                            {"region_b", b.region},
                            {"boundary_points", seam.before.boundary_points},
                            {"before", continuity_json(seam.before)},
                            {"after", continuity_json(seam.after)},
                            {"points_added", seam.points_added}});
    }
  }
  return doc;
}

}  // namespace scanfit
