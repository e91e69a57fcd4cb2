// Pictures checked against geometry, not against stored images: a sphere's curvature is one
// hue, a plane's deviation from itself is all green, colour maps are lit as the shaded picture is,
// splats cover a cloud, regions get their own colours, PNG files round-trip.

#include <algorithm>
#include <filesystem>
#include <limits>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "render/colormap.h"
#include "render/test_shapes.h"
#include "scanfit/analysis/curvature.h"
#include "scanfit/compare/compare.h"
#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/geometry/property_names.h"
#include "scanfit/io/read.h"
#include "scanfit/render/picture.h"
#include "scanfit/synthetic/generate.h"

namespace scanfit {
namespace {

std::set<std::array<std::uint8_t, 3>> colours(const RenderResult& r) {
  std::set<std::array<std::uint8_t, 3>> seen;
  for (int y = 0; y < r.frame.height; ++y)
    for (int x = 0; x < r.frame.width; ++x)
      if (r.frame.covered[r.frame.index(x, y)]) {
        const std::uint8_t* p = r.image.at(x, y);
        seen.insert({p[0], p[1], p[2]});
      }
  return seen;
}

// The unlit colours of a picture's covered pixels, after checking that each pixel is its unlit
// colour (the colour map's at the pixel's value) lit by the headlight at the pixel's normal.
std::set<std::array<std::uint8_t, 3>> unlit_colours(const Shape& shape, const RenderParams& params, const RenderResult& r) {
  const render_detail::ColourMap map = render_detail::colour_map(shape, params);
  const render_detail::HeadLight light(r.camera);
  std::set<std::array<std::uint8_t, 3>> seen;
  int wrong = 0;
  for (int y = 0; y < r.frame.height; ++y)
    for (int x = 0; x < r.frame.width; ++x) {
      const std::size_t i = r.frame.index(x, y);
      if (!r.frame.covered[i]) continue;
      const render_detail::Colour unlit = map.colour(r.frame.scalar[i]);
      const render_detail::Colour lit = render_detail::shade(unlit, light.brightness(r.frame.normal[i]));
      const std::uint8_t* p = r.image.at(x, y);
      wrong += p[0] != lit[0] || p[1] != lit[1] || p[2] != lit[2];
      seen.insert(unlit);
    }
  EXPECT_EQ(wrong, 0);
  return seen;
}

std::size_t covered(const Frame& frame) { return std::count(frame.covered.begin(), frame.covered.end(), 1); }

void set_column(Shape& shape, std::string_view name, const std::vector<float>& values) {
  Attribute& column = shape.attributes.add(name, ScalarType::Float32, shape.size());
  std::copy(values.begin(), values.end(), column.values<float>().begin());
}

TEST(View, PresetsAndDirections) {
  EXPECT_TRUE(view_direction("top").isApprox(Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE(view_direction("front").isApprox(-Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(view_direction("1,2,2").isApprox(Eigen::Vector3d(1, 2, 2) / 3.0));
  EXPECT_THROW(view_direction("sideways"), InputError);
  EXPECT_THROW(view_direction("1,2"), InputError);
  EXPECT_THROW(view_direction("0,0,0"), InputError);
}

TEST(View, FitsTheModelIntoThePicture) {
  const Shape sphere = test::icosphere(10.0, 3);
  const Camera camera = fit_camera(sphere.positions, view_direction("iso"), 400, 300, 0.05);
  for (const Eigen::Vector3f& p : sphere.positions) {
    const Eigen::Vector2d s = camera.project(p.cast<double>());
    EXPECT_GE(s.y(), 0.05 * 300 - 1e-6);
    EXPECT_LE(s.y(), 0.95 * 300 + 1e-6);
  }
  EXPECT_NEAR(camera.scale, 0.9 * 300 / 20.0, 0.2);  // the sphere's outline fills the height
}

// One colour, and a red: the sphere is convex (mean curvature and k1 k2 negative with outward
// normals, red as in analyze's vertex colours), its Gaussian curvature and max |k| positive.
TEST(Render, SphereCurvatureIsOneColour) {
  Shape sphere = test::icosphere(50.0, 5);
  const CurvatureResult curvature = estimate_curvature(sphere);
  set_column(sphere, prop::k_k1, curvature.k1);
  set_column(sphere, prop::k_k2, curvature.k2);
  for (const CurvatureKind kind :
       {CurvatureKind::Mean, CurvatureKind::K1, CurvatureKind::Gaussian, CurvatureKind::MaxAbs}) {
    RenderParams params;
    params.mode = RenderMode::Curvature;
    params.curvature = kind;
    params.width = 640;
    params.height = 480;
    const RenderResult r = render(sphere, params);
    EXPECT_GT(covered(r.frame), 100000u);
    const auto unlit = unlit_colours(sphere, params, r);
    ASSERT_EQ(unlit.size(), 1u) << r.quantity;
    EXPECT_GT(int(unlit.begin()->at(0)), int(unlit.begin()->at(2)) + 50) << r.quantity;
    EXPECT_GT(colours(r).size(), 50u) << r.quantity;  // lit: the sphere reads as round
    const double expected = kind == CurvatureKind::Gaussian ? 1.0 / 2500 : 1.0 / 50;
    EXPECT_NEAR(r.range, expected, 0.02 * expected) << r.quantity;  // legend range in real units
  }
}

TEST(Render, PlaneDeviationFromItselfIsZero) {
  Shape plane = test::grid_plane(60, 100.0);
  const CompareResult self = compare(plane, plane);
  EXPECT_EQ(self.max, 0.0);
  EXPECT_EQ(self.hausdorff, 0.0);
  set_column(plane, prop::k_deviation, self.deviation);
  RenderParams params;
  params.mode = RenderMode::Deviation;
  params.eye = view_direction("1,-1,2");
  params.width = 640;
  params.height = 480;
  const RenderResult r = render(plane, params);
  EXPECT_GT(covered(r.frame), 50000u);
  const auto seen = unlit_colours(plane, params, r);
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(*seen.begin(), (std::array<std::uint8_t, 3>{64, 170, 72}));  // the tolerance band's green
  // One normal, one brightness.
  EXPECT_EQ(colours(r).size(), 1u);
}

// The case: on the machined block (generate primitives: planes, a cylindrical boss, a
// spherical cap) a deviation map must show the boss and the cap as the shaded picture does. With
// every deviation inside the green band, each pixel's green must be the shaded picture's grey
// scaled by green / grey (the ground truth of "lit alike"); an unlit map would be one flat green,
// so the brightness must also spread over the boss and the cap. With the real deviation of the
// noisy scan from its truth (several bands), every pixel is its band's colour lit the same way.
TEST(Render, ColourMapsAreLitLikeTheShadedPicture) {
  GenerateParams generate_params;
  generate_params.points = 60000;
  generate_params.mesh = true;
  GenerateResult block = generate("primitives", generate_params);
  Shape& scan = block.scan;
  set_column(scan, prop::k_deviation, std::vector<float>(scan.size(), 0.0f));
  std::vector<std::int32_t> labels_of(scan.size());
  for (std::size_t i = 0; i < scan.size(); ++i)
    labels_of[i] = static_cast<std::int32_t>(scan.attributes.find(prop::k_label)->get(i));
  Attribute& region = scan.attributes.add(prop::k_region, ScalarType::Int32, scan.size());
  std::copy(labels_of.begin(), labels_of.end(), region.values<std::int32_t>().begin());

  RenderParams params{.width = 800, .height = 600, .tolerance = 1.0, .legend = false};
  const RenderResult shaded = render(scan, params);
  params.mode = RenderMode::Deviation;
  const RenderResult deviation = render(scan, params);
  params.mode = RenderMode::Regions;
  const RenderResult labels = render(scan, params);
  ASSERT_EQ(shaded.frame.covered, deviation.frame.covered);

  const render_detail::Colour grey = render_detail::k_shaded_grey, green = render_detail::k_tolerance_green;
  double worst = 0.0;
  std::map<std::int32_t, std::vector<int>> brightness;  // green channel per label
  for (std::size_t i = 0; i < shaded.frame.covered.size(); ++i) {
    if (!shaded.frame.covered[i]) continue;
    const std::uint8_t* s = shaded.image.rgb.data() + 3 * i;
    const std::uint8_t* d = deviation.image.rgb.data() + 3 * i;
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(d[c] - double(s[c]) * green[c] / grey[c]));
    brightness[labels.frame.region[i]].push_back(d[1]);
  }
  EXPECT_LE(worst, 1.5);  // truncation of both pictures to whole levels
  auto spread = [](std::vector<int> v) {
    std::sort(v.begin(), v.end());
    return v.size() < 100 ? 0 : v[v.size() * 95 / 100] - v[v.size() * 5 / 100];
  };
  const std::int32_t boss = 5, cap = 9;  // src/synthetic/primitives.cpp
  EXPECT_GE(spread(brightness[boss]), 40) << "the boss's green spread (p5 to p95)";
  EXPECT_GE(spread(brightness[cap]), 40) << "the cap's green spread (p5 to p95)";

  const CompareResult truth = compare(scan, block.truth);
  set_column(scan, prop::k_deviation, truth.deviation);
  params.mode = RenderMode::Deviation;
  params.tolerance = 0.0;
  const RenderResult banded = render(scan, params);
  EXPECT_GE(unlit_colours(scan, params, banded).size(), 5u);
}

// A 400 x 300 picture of `mode` seen from above, with the green band's half-width.
RenderParams from_above(RenderMode mode, double tolerance) {
  RenderParams params;
  params.mode = mode;
  params.eye = view_direction("top");
  params.width = 400;
  params.height = 300;
  params.tolerance = tolerance;
  return params;
}

TEST(Render, DeviationColoursBySignAndTolerance) {
  Shape plane = test::grid_plane(40, 100.0);
  std::vector<float> deviation(plane.size());
  for (std::size_t i = 0; i < plane.size(); ++i) deviation[i] = plane.positions[i].x() < 50 ? -1.0f : 1.0f;
  set_column(plane, prop::k_deviation, deviation);
  const RenderParams params = from_above(RenderMode::Deviation, 0.5);
  const RenderResult r = render(plane, params);
  // Left reads blue (below), right red (above).
  const std::uint8_t* left = r.image.at(r.frame.width / 2 - 60, 150);
  const std::uint8_t* right = r.image.at(r.frame.width / 2 + 60, 150);
  EXPECT_GT(left[2], left[0]);
  EXPECT_GT(right[0], right[2]);
}

// Off the seams (NaN) the plate is grey; a seam within the tolerance green, one beyond it red; the
// legend runs from 0 to past the tolerance.
TEST(Render, ContinuityGreyOffTheSeamsGreenWithinTheTolerance) {
  Shape plane = test::grid_plane(40, 100.0);
  std::vector<float> gap(plane.size(), std::numeric_limits<float>::quiet_NaN());
  for (std::size_t i = 0; i < plane.size(); ++i) {
    const float x = plane.positions[i].x();
    if (std::abs(x - 25.0f) < 6.0f) gap[i] = 0.01f;
    if (std::abs(x - 75.0f) < 6.0f) gap[i] = 2.0f;
  }
  set_column(plane, prop::k_seam_gap, gap);
  const RenderParams params = from_above(RenderMode::Continuity, 0.1);
  const RenderResult r = render(plane, params);
  const auto seen = unlit_colours(plane, params, r);
  EXPECT_TRUE(seen.count(render_detail::k_shaded_grey));
  EXPECT_TRUE(seen.count(render_detail::k_tolerance_green));
  EXPECT_TRUE(std::any_of(seen.begin(), seen.end(), [](const auto& c) { return c[0] > c[1] + 60 && c[0] > c[2] + 60; }));
  EXPECT_EQ(r.tolerance, 0.1);
  EXPECT_GE(r.range, 0.4);  // bands above the tolerance, though the gaps alone would give less
  const auto legend = render_detail::colour_map(plane, params).legend();
  ASSERT_TRUE(legend.has_value());
  EXPECT_EQ(legend->title, "seam gap");
  EXPECT_EQ(legend->blocks.back(), render_detail::k_tolerance_green);
  EXPECT_EQ(legend->labels.back(), "0");
  EXPECT_THROW(render(test::grid_plane(4, 1.0), params), InputError);  // no seam_gap
}

TEST(Render, SplatsCoverACloud) {
  Shape cloud = test::grid_plane(200, 100.0);
  cloud.triangles.clear();
  RenderParams params;
  params.eye = view_direction("top");
  params.width = 300;
  params.height = 300;
  const RenderResult r = render(cloud, params);
  // The square spans the middle 92% of the picture (margins of 4%); all of it must be covered.
  std::size_t holes = 0, inside = 0;
  for (int y = 20; y < 280; ++y)
    for (int x = 20; x < 280; ++x, ++inside) holes += !r.frame.covered[r.frame.index(x, y)];
  EXPECT_EQ(holes, 0u) << "of " << inside;
  // Without normals the cloud's are estimated.
  cloud.normals.clear();
  EXPECT_GT(covered(render(cloud, params).frame), 60000u);
}

TEST(Render, RegionsGetTheirOwnColoursAndBoundaries) {
  Shape plane = test::grid_plane(40, 100.0);
  Attribute& region = plane.attributes.add(prop::k_region, ScalarType::Int32, plane.size());
  for (std::size_t i = 0; i < plane.size(); ++i)
    region.values<std::int32_t>()[i] = plane.positions[i].x() < 30 ? -1 : plane.positions[i].y() < 50 ? 0 : 1;
  RenderParams params;
  params.mode = RenderMode::Regions;
  params.eye = view_direction("top");
  params.width = 400;
  params.height = 400;
  const RenderResult r = render(plane, params);
  std::set<std::int32_t> ids(r.frame.region.begin(), r.frame.region.end());
  EXPECT_EQ(ids, (std::set<std::int32_t>{-1, 0, 1}));
  // A dark boundary runs across the middle (y = 50) right of x = 30.
  int dark = 0;
  for (int y = 190; y < 210; ++y) dark += r.image.at(300, y)[0] < 60;
  EXPECT_GE(dark, 1);
  EXPECT_LE(dark, 4);
}

TEST(Render, MissingPropertiesSaySo) {
  const Shape plane = test::grid_plane(4, 1.0);
  RenderParams params;
  params.mode = RenderMode::Curvature;
  try {
    render(plane, params);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("analyze"), std::string::npos) << e.what();
  }
  params.mode = RenderMode::Deviation;
  EXPECT_THROW(render(plane, params), InputError);
  params.mode = RenderMode::Scalar;
  params.scalar = "no_such";
  EXPECT_THROW(render(plane, params), InputError);
}

TEST(Render, ScalarLegendAndPngRoundTrip) {
  Shape plane = test::grid_plane(20, 10.0);
  std::vector<float> height(plane.size());
  for (std::size_t i = 0; i < plane.size(); ++i) height[i] = plane.positions[i].x();
  set_column(plane, "height", height);
  RenderParams params;
  params.mode = RenderMode::Scalar;
  params.scalar = "height";
  params.width = 500;
  params.height = 300;
  const RenderResult r = render(plane, params);
  EXPECT_EQ(r.minimum, 0.0);
  EXPECT_EQ(r.maximum, 10.0);
  EXPECT_LT(r.frame.width, 500);  // the legend takes the right side
  const auto dir = std::filesystem::temp_directory_path() / ("scanfit-render-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / "scalar.png";
  write_png(r.image, path);
  const Image back = read_png(path);
  EXPECT_EQ(back.width, 500);
  EXPECT_EQ(back.height, 300);
  EXPECT_EQ(back.rgb, r.image.rgb);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1);  // no temporary left
  EXPECT_THROW(write_png(r.image, dir / "missing" / "x.png"), InputError);
  std::filesystem::remove_all(dir);
}

TEST(Render, SameFrameForAnyThreadCount) {
  Shape sphere = test::icosphere(1.0, 4);
  RenderParams params;
  params.mode = RenderMode::Reflection;
  params.width = 320;
  params.height = 240;
  const RenderResult all = render(sphere, params);
  const ThreadLimit one(1);
  const RenderResult single = render(sphere, params);
  EXPECT_EQ(all.image.rgb, single.image.rgb);
}

// The README's pictures of shared data: a CAD mesh with sharp edges and a real range scan as splats.
TEST(RenderRealData, FandiskAndBun000) {
  const std::filesystem::path data = SCANFIT_SHARED_DATA;
  const auto fandisk = data / "cad_meshes/fandisk.off", bunny = data / "real_scans/stanford_bunny/bun000.ply";
  if (!std::filesystem::exists(fandisk) || !std::filesystem::exists(bunny)) GTEST_SKIP() << "no " << data;
  RenderParams params;
  params.mode = RenderMode::Reflection;
  params.width = 400;
  params.height = 300;
  const RenderResult mesh = render(read_shape(fandisk).shape, params);
  EXPECT_GT(covered(mesh.frame), 20000u);
  // Stripes on both sides: lit and dark pixels each cover a good part of the part.
  std::size_t lit = 0;
  for (int y = 0; y < mesh.frame.height; ++y)
    for (int x = 0; x < mesh.frame.width; ++x) lit += mesh.frame.covered[mesh.frame.index(x, y)] && mesh.image.at(x, y)[0] > 128;
  EXPECT_GT(lit, covered(mesh.frame) / 5);
  EXPECT_LT(lit, covered(mesh.frame) * 4 / 5);
  params.mode = RenderMode::Shaded;
  params.eye = view_direction("top");
  EXPECT_GT(covered(render(read_shape(bunny).shape, params).frame), 20000u);
}

TEST(Legend, ZeroRangeShowsTheValueOnceNotATickOfZeroEach) {
  render_detail::ColourMap deviation;
  deviation.mode = RenderMode::Deviation;
  EXPECT_EQ(deviation.legend()->labels, std::vector<std::string>{"0"});
  EXPECT_EQ(deviation.legend()->blocks.size(), 1u);
  deviation.tolerance = 0.5;  // every deviation inside the band: the band and its two edges
  EXPECT_EQ(deviation.legend()->labels, (std::vector<std::string>{"0.5", "-0.5"}));
  render_detail::ColourMap curvature;
  curvature.mode = RenderMode::Curvature;
  EXPECT_EQ(curvature.legend()->labels, std::vector<std::string>{"0"});
  render_detail::ColourMap scalar;
  scalar.mode = RenderMode::Scalar;
  scalar.minimum = scalar.maximum = 2.5;
  EXPECT_EQ(scalar.legend()->labels, std::vector<std::string>{"2.5"});
}

}  // namespace
}  // namespace scanfit
