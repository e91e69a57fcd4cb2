// `scanfit view` end to end: the page it writes holds its settings and a glTF scene that tinygltf
// reads back (quantized geometry that dequantizes onto the scan, the surface model as a morph
// target), and bad inputs are one-line errors that leave nothing behind. The page in a browser is
// tests/viewer/viewer_test.mjs.

#include <zlib.h>

#include <cstring>

#include <tiny_gltf.h>
#include <nlohmann/json.hpp>

#include "cli/cli_fixture.h"
#include "scanfit/io/read.h"

namespace scanfit::test {
namespace {

std::string between(const std::string& text, const std::string& open, const std::string& close) {
  const std::size_t start = text.find(open);
  if (start == std::string::npos) return {};
  const std::size_t end = text.find(close, start + open.size());
  return end == std::string::npos ? std::string() : text.substr(start + open.size(), end - start - open.size());
}

std::string from_base64(const std::string& text) {
  std::string out;
  std::uint32_t bits = 0;
  int count = 0;
  for (const char c : text) {
    const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    const char* at = std::strchr(alphabet, c);
    if (c == '=' || !at || c == '\0') continue;
    bits = bits << 6 | static_cast<std::uint32_t>(at - alphabet);
    if ((count += 6) >= 8) out += static_cast<char>((bits >> (count -= 8)) & 0xff);
  }
  return out;
}

std::string gunzip(const std::string& bytes) {
  z_stream stream{};
  EXPECT_EQ(inflateInit2(&stream, 15 + 16), Z_OK);
  std::string out;
  char buffer[1 << 16];
  stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
  stream.avail_in = static_cast<uInt>(bytes.size());
  int status = Z_OK;
  while (status == Z_OK) {
    stream.next_out = reinterpret_cast<Bytef*>(buffer);
    stream.avail_out = sizeof(buffer);
    status = inflate(&stream, Z_NO_FLUSH);
    out.append(buffer, sizeof(buffer) - stream.avail_out);
  }
  inflateEnd(&stream);
  EXPECT_EQ(status, Z_STREAM_END);
  return out;
}

TEST_F(Cli, ViewWritesOneSelfContainedPageWhoseSceneReadsBack) {
  const std::string cloud = (dir_ / "block.ply").string(), analyzed = (dir_ / "analyzed.ply").string();
  const std::string segmented = (dir_ / "segmented.ply").string(), surfaces = (dir_ / "surfaces.json").string();
  const std::string mesh = (dir_ / "mesh.ply").string(), page = (dir_ / "block.html").string();
  ASSERT_EQ(run("generate primitives " + cloud + " --n 6000 -q").status, 0);
  ASSERT_EQ(run("analyze " + cloud + " " + analyzed + " -q").status, 0);
  ASSERT_EQ(run("segment " + analyzed + " " + segmented + " --surfaces " + surfaces + " -q").status, 0);
  ASSERT_EQ(run("reconstruct " + segmented + " " + mesh + " -q").status, 0);
  const Outcome o = run("view " + segmented + " " + page + " --surfaces " + surfaces + " --reconstruction " + mesh +
                        " --report " + (dir_ / "view.json").string() + " -q");
  ASSERT_EQ(o.status, 0) << o.err;

  const std::string html = slurp(page);
  EXPECT_EQ(html.rfind("<!doctype html>", 0), 0u);
  EXPECT_EQ(html.find("<!--scanfit:"), std::string::npos) << "a marker left unfilled";
  EXPECT_EQ(html.find("src=\""), std::string::npos) << "the page must load nothing from outside";
  const auto settings =
      nlohmann::json::parse(between(html, "<script type=\"application/json\" id=\"scanfit-settings\">", "</script>"));
  std::vector<std::string> names;
  for (const auto& layer : settings["layers"]) names.push_back(layer["name"]);
  EXPECT_EQ(names, (std::vector<std::string>{"scan", "regions", "curvature", "surface model", "reconstruction"}));
  EXPECT_EQ(settings["layers"][2]["legend"]["blocks"].size(), 12u);  // the picture's banded map
  EXPECT_EQ(settings["layers"][3]["target"], 0);                     // the model moves the scan's points
  EXPECT_EQ(settings["geometries"].size(), 2u);
  EXPECT_EQ(settings["geometries"][0]["kind"], "points");
  EXPECT_EQ(settings["geometries"][1]["kind"], "triangles");
  const auto report = nlohmann::json::parse(slurp(dir_ / "view.json"));
  EXPECT_EQ(report["page_bytes"].get<std::size_t>(), html.size());

  // The scene, as any glTF reader sees it.
  const std::string glb =
      gunzip(from_base64(between(html, "<script type=\"application/octet-stream\" id=\"scanfit-scene\">", "</script>")));
  ASSERT_EQ(glb.size(), settings["scene"]["bytes"].get<std::size_t>());
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string error, warning;
  ASSERT_TRUE(loader.LoadBinaryFromMemory(&model, &error, &warning, reinterpret_cast<const unsigned char*>(glb.data()),
                                          static_cast<unsigned>(glb.size())))
      << error;
  EXPECT_EQ(model.extensionsRequired, std::vector<std::string>{"KHR_mesh_quantization"});
  ASSERT_EQ(model.meshes.size(), 2u);
  const tinygltf::Primitive& points = model.meshes[0].primitives.at(0);
  EXPECT_EQ(points.mode, TINYGLTF_MODE_POINTS);
  ASSERT_EQ(points.targets.size(), 1u);
  EXPECT_EQ(model.meshes[0].extras.Get("targetNames").Get(0).Get<std::string>(), "surface model");
  // The quantized positions' box, dequantized by the node, is the scan's to within a step.
  const Shape scan = read_shape(segmented).shape;
  const BoundingBox box = bounding_box(scan.positions);
  const tinygltf::Accessor& position = model.accessors[points.attributes.at("POSITION")];
  const tinygltf::Node& node = model.nodes[0];
  EXPECT_EQ(position.count, scan.size());
  EXPECT_TRUE(position.normalized);
  EXPECT_EQ(position.componentType, TINYGLTF_COMPONENT_TYPE_SHORT);
  const double step = node.scale[0] / 32767.0;
  for (int k = 0; k < 3; ++k) {  // bounds of a normalized accessor are its stored integers
    EXPECT_NEAR(node.translation[k] + step * position.minValues[k], box.min[k], step) << k;
    EXPECT_NEAR(node.translation[k] + step * position.maxValues[k], box.max[k], step) << k;
  }
  EXPECT_EQ(model.accessors[model.meshes[1].primitives[0].indices].count, 3 * read_shape(mesh).shape.triangles.size());
}

TEST_F(Cli, ViewSaysWhatIsWrongInOneLineAndWritesNothing) {
  const std::string cloud = (dir_ / "block.ply").string(), page = (dir_ / "page.html").string();
  ASSERT_EQ(run("generate primitives " + cloud + " --n 3000 -q").status, 0);
  auto expect_error = [&](const std::string& args, const std::string& names) {
    const Outcome o = run("view " + args);
    EXPECT_EQ(o.status, 1) << args << ": " << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
    EXPECT_NE(o.err.find("error: " + names), std::string::npos) << o.err;
    EXPECT_FALSE(fs::exists(page)) << args;
  };
  expect_error((dir_ / "missing.ply").string() + " " + page, (dir_ / "missing.ply").string());
  const std::string surfaces = file("surfaces.json", R"({"surfaces": [{"id": 0, "region": 0, "type": "plane",
      "normal": [0, 0, 1], "offset": 0, "points": 1, "rms": 0, "max_error": 0}]})")
                                   .string();
  expect_error(cloud + " " + page + " --surfaces " + (dir_ / "none.json").string(), (dir_ / "none.json").string());
  // The scan has no `region`, only the generator's `label`: its regions are taken from the labels.
  EXPECT_EQ(run("view " + cloud + " " + page + " --surfaces " + surfaces + " -q").status, 0);
  fs::remove(page);
  expect_error(cloud + " " + page + " --reconstruction " + cloud, cloud);  // a cloud is no reconstruction
  const std::string elsewhere = (dir_ / "no-dir" / "page.html").string();
  const Outcome o = run("view " + cloud + " " + elsewhere + " -q");
  EXPECT_EQ(o.status, 1);
  EXPECT_NE(o.err.find(elsewhere), std::string::npos) << o.err;
  EXPECT_EQ(run("view " + cloud + " " + page + " --curvature sideways").status, 2);
  for (const auto& entry : fs::directory_iterator(dir_))
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
}

}  // namespace
}  // namespace scanfit::test
