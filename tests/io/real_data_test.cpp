// Every file of ../shared/data reads with the counts its README gives.
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <string>

#include "scanfit/io/read.h"

namespace scanfit {
namespace {

struct Expected {
  const char* path;
  Format format;
  std::size_t points;
  std::size_t triangles;
  bool normals;
};

class RealData : public testing::TestWithParam<Expected> {};

TEST_P(RealData, ReadsWithReadmeCounts) {
  const std::filesystem::path root = SCANFIT_SHARED_DATA;
  if (!std::filesystem::is_directory(root)) GTEST_SKIP() << "shared test data not found at " << root;
  const Expected& e = GetParam();
  const ReadResult r = read_shape(root / e.path);
  EXPECT_EQ(r.info.format, e.format);
  EXPECT_EQ(r.shape.size(), e.points);
  EXPECT_EQ(r.shape.triangles.size(), e.triangles);
  EXPECT_EQ(r.shape.has_normals(), e.normals);
  EXPECT_EQ(r.info.degenerate_faces, 0u);
}

INSTANTIATE_TEST_SUITE_P(
    Readme, RealData,
    testing::Values(Expected{"real_scans/stanford_bunny/bun000.ply", Format::Ply, 40256, 0, false},
                    Expected{"real_scans/stanford_bunny/bun045.ply", Format::Ply, 40097, 0, false},
                    Expected{"real_scans/pcl/milk.pcd", Format::Pcd, 13704, 0, false},
                    Expected{"real_scans/pcl/bun0.pcd", Format::Pcd, 397, 0, true},
                    Expected{"real_scans/pcl/table_scene_mug_stereo_textured.pcd", Format::Pcd, 209280, 0, false},
                    Expected{"point_sets/kitten.xyz", Format::Xyz, 5210, 0, true},
                    Expected{"cad_meshes/fandisk.off", Format::Off, 6475, 12946, false},
                    Expected{"cad_meshes/couplingdown.off", Format::Off, 1841, 3714, false},
                    Expected{"cad_meshes/pinion.off", Format::Off, 650, 1300, false},
                    Expected{"cad_meshes/ALSTOM_TEST4.off", Format::Off, 1138, 2033, false},
                    Expected{"cad_meshes/cylinder.off", Format::Off, 1200, 2262, false},
                    Expected{"labeled/cgal_ball/ball.ply", Format::Ply, 31374, 0, true},
                    Expected{"labeled/abc_00000050/00000050_80d90bfdd2e74e709956122a_trimesh_000.stl", Format::Stl, 3795,
                             7614, false}),
    // Named after the file (letters and digits only, as GoogleTest wants), so that CTest's names
    // are stable and say which file failed.
    [](const testing::TestParamInfo<Expected>& info) {
      std::string name = std::filesystem::path(info.param.path).stem().string();
      std::erase_if(name, [](char c) { return !std::isalnum(static_cast<unsigned char>(c)); });
      return name;
    });

class RealDataDetails : public testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::is_directory(root_)) GTEST_SKIP() << "shared test data not found at " << root_;
  }
  std::filesystem::path root_ = SCANFIT_SHARED_DATA;
};

TEST_F(RealDataDetails, BunnyRangeGridIsSkippedWithWarning) {
  const ReadResult r = read_shape(root_ / "real_scans/stanford_bunny/bun000.ply");
  ASSERT_EQ(r.info.warnings.size(), 1u);
  EXPECT_NE(r.info.warnings[0].find("range_grid"), std::string::npos);
}

TEST_F(RealDataDetails, OrganisedCloudDropsNanCells) {
  const ReadResult r = read_shape(root_ / "real_scans/pcl/table_scene_mug_stereo_textured.pcd");
  EXPECT_EQ(r.info.encoding, "binary_compressed");
  EXPECT_EQ(r.info.nonfinite_points, 97920u);
  EXPECT_TRUE(r.shape.attributes.contains("red"));
}

TEST_F(RealDataDetails, Bun0CurvatureAndBallSegments) {
  const ReadResult bun = read_shape(root_ / "real_scans/pcl/bun0.pcd");
  ASSERT_NE(bun.shape.attributes.find("curvature"), nullptr);
  const ReadResult ball = read_shape(root_ / "labeled/cgal_ball/ball.ply");
  const Attribute* segment = ball.shape.attributes.find("segment_index");
  ASSERT_NE(segment, nullptr);
  EXPECT_EQ(segment->type(), ScalarType::Int32);
  std::size_t unassigned = 0;
  int largest = 0;
  for (const std::int32_t s : segment->values<std::int32_t>()) {
    unassigned += s == -1;
    largest = std::max(largest, static_cast<int>(s));
  }
  EXPECT_EQ(unassigned, 63u);
  EXPECT_EQ(largest, 19);
}

TEST_F(RealDataDetails, StlWelding) {
  const ReadResult r = read_shape(root_ / "labeled/abc_00000050/00000050_80d90bfdd2e74e709956122a_trimesh_000.stl");
  EXPECT_EQ(r.info.encoding, "binary");
  EXPECT_EQ(r.info.welded_vertices, 22842u - 3795u);
}

}  // namespace
}  // namespace scanfit
