#include <gtest/gtest.h>

#include "io/io_test_util.h"
#include "scanfit/io/format.h"
#include "scanfit/io/read.h"
#include "scanfit/io/write.h"

namespace scanfit {
namespace {

std::optional<Format> detect(std::string_view head, const char* path) {
  return detect_format(std::span<const char>(head.data(), head.size()), path);
}

TEST(Format, DetectedByContentBeforeExtension) {
  EXPECT_EQ(detect("ply\nformat ascii 1.0\n", "a.xyz"), Format::Ply);
  EXPECT_EQ(detect("ply\r\nformat ascii 1.0\r\n", "a"), Format::Ply);
  EXPECT_EQ(detect("OFF\n3 1 0\n", "a.txt"), Format::Off);
  EXPECT_EQ(detect("# made by hand\nNOFF\n", "a"), Format::Off);
  EXPECT_EQ(detect("COFF 1 0 0\n", "a"), Format::Off);
  EXPECT_EQ(detect("# .PCD v0.7\nVERSION 0.7\n", "a.ply"), Format::Pcd);
  EXPECT_EQ(detect("VERSION .7\nFIELDS x y z\n", "a"), Format::Pcd);
  EXPECT_EQ(detect("solid s\n facet normal 0 0 1\n", "a.obj"), Format::Stl);
  EXPECT_EQ(detect("# exported\nmtllib a.mtl\no part\nv 1 2 3\n", "a.txt"), Format::Obj);
}

TEST(Format, ExtensionWhenContentIsAmbiguous) {
  EXPECT_EQ(detect("1 2 3\n", "scan.XYZ"), Format::Xyz);
  EXPECT_EQ(detect("1 2 3\n", "scan.pts"), Format::Xyz);
  EXPECT_EQ(detect("1 2 3\n", "scan.Asc"), Format::Xyz);
  EXPECT_EQ(detect("1 2 3\n", "scan.txt"), Format::Xyz);
  EXPECT_EQ(detect("\x01\x02", "part.stl"), Format::Stl);
  EXPECT_EQ(detect("solid without facets\n", "x.stl"), Format::Stl);
  EXPECT_EQ(detect("1 2 3\n", "scan.las"), std::nullopt);
  EXPECT_EQ(format_from_extension("a.PCD"), Format::Pcd);
  EXPECT_EQ(format_name(Format::Off), "off");
}

TEST(ReadShape, FileProblems) {
  const test::TempDir dir;
  EXPECT_TRUE(test::fails_with([&] { read_shape(dir / "missing.ply"); }, {"missing.ply", "no such file"}));
  EXPECT_TRUE(test::fails_with([&] { read_shape(dir.path()); }, {dir.path().string(), "directory"}));
  test::write_file(dir / "empty.ply", "");
  EXPECT_TRUE(test::fails_with([&] { read_shape(dir / "empty.ply"); }, {"empty.ply: empty file"}));
  test::write_file(dir / "scan.las", "1 2 3\n");
  EXPECT_TRUE(test::fails_with([&] { read_shape(dir / "scan.las"); },
                               {"scan.las: unknown format (expected ply, stl, obj, off, xyz, pts, asc, txt, pcd)"}));
  EXPECT_TRUE(test::read_fails("", Format::Obj, "e.obj", {"e.obj: empty file"}));
}

TEST(ReadShape, ChoosesReaderByContent) {
  const test::TempDir dir;
  test::write_file(dir / "mesh.txt", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  const ReadResult r = read_shape(dir / "mesh.txt");
  EXPECT_EQ(r.info.format, Format::Off);
  EXPECT_EQ(r.shape.triangles.size(), 1u);
}

Shape triangle() {
  Shape s;
  s.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  s.triangles = {{0, 1, 2}};
  return s;
}

TEST(WriteShape, AtomicReplaceLeavesNoTemporary) {
  const test::TempDir dir;
  test::write_file(dir / "out.ply", "old content");
  write_shape(triangle(), dir / "out.ply");
  EXPECT_EQ(read_shape(dir / "out.ply").shape.triangles.size(), 1u);
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1u);
}

TEST(WriteShape, FailureNamesThePathAndLeavesNothing) {
  const test::TempDir dir;
  const auto path = dir / "no_such_folder" / "out.ply";
  EXPECT_TRUE(test::fails_with([&] { write_shape(triangle(), path); }, {path.string(), "cannot write"}));
  // Renaming onto a directory fails after the temporary was written: it must be removed.
  std::filesystem::create_directories(dir / "taken.ply" / "inside");
  EXPECT_TRUE(test::fails_with([&] { write_shape(triangle(), dir / "taken.ply"); }, {"taken.ply", "cannot write"}));
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1u);
}

TEST(WriteShape, FormatFromOptionsOrExtension) {
  const test::TempDir dir;
  WriteOptions options;
  options.format = Format::Off;
  write_shape(triangle(), dir / "mesh.dat", options);
  EXPECT_EQ(read_shape(dir / "mesh.dat").info.format, Format::Off);
  write_shape(triangle(), dir / "mesh.OBJ");
  EXPECT_EQ(read_shape(dir / "mesh.OBJ").info.format, Format::Obj);
  write_shape(triangle(), dir / "mesh.unknown");  // PLY when the extension tells nothing
  EXPECT_EQ(read_shape(dir / "mesh.unknown").info.format, Format::Ply);
}

TEST(WriteShape, BrokenShapesAndPcdAreRefused) {
  const test::TempDir dir;
  Shape s = triangle();
  s.normals.resize(1);
  EXPECT_TRUE(test::fails_with([&] { write_shape(s, dir / "b.ply"); }, {"b.ply", "normals"}));
  s = triangle();
  s.triangles[0][2] = 3;
  EXPECT_TRUE(test::fails_with([&] { write_shape(s, dir / "b.ply"); }, {"b.ply", "out of range"}));
  EXPECT_TRUE(test::fails_with([&] { write_shape(triangle(), dir / "b.pcd"); }, {"b.pcd", "PCD"}));
}

TEST(WriteTextFile, WritesAndReplaces) {
  const test::TempDir dir;
  write_text_file(dir / "r.json", "{\"a\": 1}\n");
  write_text_file(dir / "r.json", "{}\n");
  std::ifstream in(dir / "r.json");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "{}\n");
  EXPECT_TRUE(test::fails_with([&] { write_text_file(dir / "none" / "r.json", "x"); }, {"r.json", "cannot write"}));
}

}  // namespace
}  // namespace scanfit
