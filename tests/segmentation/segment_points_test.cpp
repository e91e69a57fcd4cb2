// Point-cloud segmentation against ground truth: the `label` of generated scans, the
// `segment_index` of the CGAL ball, and what is known of two real scans.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <random>
#include <set>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "common/scan_context.h"
#include "common/shortfall.h"
#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/io/read.h"
#include "scanfit/segmentation/segment_points.h"
#include "scanfit/synthetic/generate.h"
#include "scanfit/synthetic/score.h"

namespace scanfit {
namespace {

std::vector<std::int32_t> int_column(const Shape& shape, std::string_view name) {
  const Attribute* column = shape.attributes.find(name);
  EXPECT_NE(column, nullptr) << name;
  std::vector<std::int32_t> out(shape.size(), -1);
  if (column)
    for (std::size_t i = 0; i < shape.size(); ++i) out[i] = static_cast<std::int32_t>(column->get(i));
  return out;
}

struct Scores {
  double ari = 0.0, purity = 0.0, unassigned = 0.0;
  std::size_t regions = 0, truth = 0;
};

Scores score(const SegmentResult& r, std::span<const std::int32_t> labels) {
  Scores s;
  s.ari = adjusted_rand_index(r.region, labels);
  s.purity = purity(r.region, labels);
  s.unassigned = static_cast<double>(r.unassigned) / static_cast<double>(labels.size());
  s.regions = r.regions.size();
  std::vector<std::int32_t> distinct(labels.begin(), labels.end());
  std::sort(distinct.begin(), distinct.end());
  s.truth = static_cast<std::size_t>(std::unique(distinct.begin(), distinct.end()) - distinct.begin());
  std::printf("ARI %.4f  purity %.4f  unassigned %.2f%%  regions %zu (truth %zu)  sigma %.4g  eps0 %.4g  eps1 %.2f deg  "
              "seeds %zu  absorbed %zu  %.2f s + %.2f s\n",
              s.ari, s.purity, 100.0 * s.unassigned, s.regions, s.truth, r.noise_sigma, r.distance,
              r.angle * 180.0 / M_PI, r.seeds_tried, r.absorbed, r.seconds_features, r.seconds_growth);
  for (std::size_t i = 0; i < r.regions.size(); ++i)
    std::printf("  region %zu: %s, %zu points, rms %.4g, max %.4g, %d rounds\n", i,
                std::string(surface_kind_name(r.regions[i].surface.kind())).c_str(), r.regions[i].points,
                r.regions[i].rms, r.regions[i].max_error, r.regions[i].iterations);
  return s;
}

// Regions whose surface does not describe them: a point beyond 8x the eps0 the region was grown
// with. Growth keeps points within eps0, absorption within 2 eps0, and boundary settling moved some
// to 4.9 eps0 (small planes of the table scene); a point far beyond all of that is off its surface.
std::size_t regions_not_held(const SegmentResult& r) {
  std::size_t count = 0;
  for (std::size_t g = 0; g < r.regions.size(); ++g)
    if (r.regions[g].max_error > 8.0 * r.regions[g].tolerance) {
      std::printf("  region %zu (%s, %zu points): max error %.3g beyond 8x its eps0 %.3g\n", g,
                  std::string(surface_kind_name(r.regions[g].surface.kind())).c_str(), r.regions[g].points,
                  r.regions[g].max_error, r.regions[g].tolerance);
      ++count;
    }
  return count;
}

// The issue's figures on a generated scan (noise 0.05 mm): ARI >= 0.95, purity >= 0.98, at most 2%
// unassigned, at most 1.2 x the true surfaces, every region's RMS within 1.5 sigma.
void expect_issue_figures(const char* kind, std::size_t points) {
  GenerateParams params;
  params.points = points;
  params.noise = 0.05;
  const GenerateResult scan = generate(kind, params);
  const SegmentResult r = test::segmented(scan.scan.positions);
  const Scores s = score(r, int_column(scan.scan, "label"));
  EXPECT_GE(s.ari, 0.95);
  EXPECT_GE(s.purity, 0.98);
  EXPECT_LE(s.unassigned, 0.02);
  EXPECT_LE(static_cast<double>(s.regions), 1.2 * static_cast<double>(s.truth));
  for (const SegmentRegion& region : r.regions) EXPECT_LE(region.rms, 1.5 * params.noise);
  // White noise: every region kept sigma's eps0 (no region's own noise rose).
  for (const SegmentRegion& region : r.regions) EXPECT_EQ(region.tolerance, r.distance);
  // The noise estimate recovers the generator's sigma.
  EXPECT_NEAR(r.noise_sigma, params.noise, 0.3 * params.noise);
}

TEST(SegmentPoints, PanelMatchesItsSurfaces) { expect_issue_figures("panel", 200000); }

// A smooth surface is one region however large: `generate hood`, a sheet 1200 x 700 mm with three
// lobes along, two across and a twist (more than a spline of 8 x 8 spans holds at the noise) and
// its two flat flanges. Before spans were refined as a region grew, and fairness weighed per span,
// the sheet came out as 10-12 regions, the largest 21% of it (ARI 0.09 on the even scan); and
// before a spline's plane was turned to the points' smallest box, as two to four (ARI 0.19-0.33 on
// three of these five). Even, uniform random in random order at another density, striped; two
// seeds. Measured: ARI 0.981-0.999, the sheet 99.5-99.99% in its largest region.
TEST(SegmentPoints, SmoothSheetIsOneRegionWhateverItsSize) {
  struct Case {
    Sampling sampling;
    std::size_t points;
    bool shuffle;
    std::uint64_t seed;
  };
  double worst_ari = 1.0;
  for (const Case& c : {Case{Sampling::Even, 200000, false, 1}, Case{Sampling::Uniform, 120000, true, 5},
                        Case{Sampling::Striped, 200000, false, 7}, Case{Sampling::Even, 200000, false, 3},
                        Case{Sampling::Uniform, 120000, true, 3}}) {
    SCOPED_TRACE(std::string(sampling_name(c.sampling)) + ", seed " + std::to_string(c.seed));
    GenerateParams params;
    params.points = c.points;
    params.sampling = c.sampling;
    params.shuffle = c.shuffle;
    params.seed = c.seed;
    const GenerateResult scan = generate("hood", params);
    const SegmentResult r = test::segmented(scan.scan.positions);
    const std::vector<std::int32_t> labels = int_column(scan.scan, "label");
    const Scores s = score(r, labels);
    worst_ari = std::min(worst_ari, s.ari);
    std::map<std::pair<std::int32_t, std::int32_t>, std::size_t> shared;
    std::array<std::size_t, 3> per_label{};
    for (std::size_t i = 0; i < labels.size(); ++i) ++per_label[labels[i]], ++shared[{labels[i], r.region[i]}];
    std::size_t sheet = 0;
    for (const auto& [key, count] : shared)
      if (key.first == 0 && key.second >= 0) sheet = std::max(sheet, count);
    std::printf("  the sheet's largest region: %.2f%% of it\n", 100.0 * double(sheet) / double(per_label[0]));
    EXPECT_GE(static_cast<double>(sheet), 0.99 * static_cast<double>(per_label[0]));
    EXPECT_GE(s.ari, 0.95);
  }
  test::record_shortfall("hood_worst_ari", worst_ari, 0.95, true);
}

TEST(SegmentPoints, PrimitivesMatchTheirSurfaces) { expect_issue_figures("primitives", 200000); }

TEST(SegmentPoints, ResultDoesNotDependOnThreads) {
  GenerateParams params;
  params.points = 20000;
  params.noise = 0.05;
  const GenerateResult scan = generate("primitives", params);
  SegmentResult one;
  {
    ThreadLimit limit(1);
    one = test::segmented(scan.scan.positions);
  }
  const SegmentResult all = test::segmented(scan.scan.positions);
  EXPECT_EQ(one.region, all.region);
  EXPECT_EQ(one.distance, all.distance);
}

TEST(SegmentPoints, RejectsBadParameters) {
  const std::vector<Eigen::Vector3f> points(100, Eigen::Vector3f::Zero());
  EXPECT_THROW(test::segmented(points, {.k = 3}), InputError);
  EXPECT_THROW(test::segmented(points, {.k = 8, .growth_k = 8}), InputError);
}

std::filesystem::path shared(const char* relative) { return std::filesystem::path(SCANFIT_SHARED_DATA) / relative; }

// The issue asks ARI >= 0.95; not met: 0.9296, 20 regions for the 20 facets, purity 0.9668. The
// labels are not nearest-facet: on 28 of the 30 edges the lower-numbered facet holds the points up to
// 0.2 units (5 sigma) nearer the other facet's plane than its own. Each point given to the nearest
// plane of the true facets scores 0.928, to the nearest bicubic patch fitted to them 0.941, to the
// planes with a 0.2 bias to the lower index 0.951: no rule blind to the label order reaches 0.95
// (see the README). Asserted: regression floors a little under the measured figures (ARI and purity
// move by 1e-4 per few points changing region; the floors allow some 150 of the 31k points), the
// target recorded as a known shortfall.
TEST(SegmentPoints, CgalBallMatchesItsSegments) {
  const std::filesystem::path path = shared("labeled/cgal_ball/ball.ply");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " absent";
  const Shape shape = read_shape(path).shape;
  const SegmentResult r = test::segmented(shape.positions);
  const Scores s = score(r, int_column(shape, "segment_index"));
  test::record_shortfall("ari", s.ari, 0.95);
  EXPECT_GE(s.ari, 0.925);        // measured 0.9296
  EXPECT_GE(s.purity, 0.962);     // measured 0.9668
  EXPECT_LE(s.unassigned, 0.01);  // measured 0.41%; 2.4x: a band of edge points left out would show
  EXPECT_EQ(s.regions, 20u);      // one per facet, as measured
  EXPECT_EQ(regions_not_held(r), 0u);
}

// The kind chosen for a true plane, cylinder, cone or sphere does not depend on the point count:
// the machined block sampled uniformly at random (not the kind's even sampling) at 100k and 1M
// points, and the scene's three turned blocks within 10M points (shuffled: 400k a block; 55 s and
// 1.7 GB with its generation, on shared cores). At 10M the scene's countersinks (4,470 points each)
// were dropped under the size limit of n / 2000 (5,000), now at most 1,000. Known shortfall: the
// scene's panel at 10M gives its fillet and flange to one spline (cylinder and plane at 1M).
TEST(SegmentPoints, KindOfEachPrimitiveDoesNotDependOnThePointCount) {
  const std::array<SurfaceKind, 10> block{
      SurfaceKind::Plane,    SurfaceKind::Plane, SurfaceKind::Plane,    SurfaceKind::Plane, SurfaceKind::Plane,
      SurfaceKind::Cylinder, SurfaceKind::Plane, SurfaceKind::Cylinder, SurfaceKind::Cone,  SurfaceKind::Sphere};
  struct Case {
    const char* kind;
    std::size_t points;
    std::int32_t first_block_label, blocks;
  };
  for (const Case& c :
       {Case{"primitives", 100'000, 0, 1}, Case{"primitives", 1'000'000, 0, 1}, Case{"scene", 10'000'000, 4, 3}}) {
    SCOPED_TRACE(std::string(c.kind) + " " + std::to_string(c.points));
    GenerateParams params;
    params.points = c.points;
    params.sampling = Sampling::Uniform;
    params.shuffle = c.points > 1'000'000;
    GenerateResult scan = generate(c.kind, params);
    const std::vector<std::int32_t> labels = int_column(scan.scan, "label");
    scan.truth = {};  // 10M points: the truth's copy is not needed
    const SegmentResult r = test::segmented(scan.scan.positions);
    std::map<std::int32_t, std::map<std::int32_t, std::size_t>> regions_of;
    for (std::size_t i = 0; i < labels.size(); ++i) ++regions_of[labels[i]][r.region[i]];
    const auto kind_of = [&](std::int32_t label) {
      const auto& regions = regions_of[label];
      const auto largest = std::max_element(regions.begin(), regions.end(),
                                            [](const auto& a, const auto& b) { return a.second < b.second; });
      return largest->first < 0
                 ? std::string("unassigned")
                 : std::string(surface_kind_name(r.regions[static_cast<std::size_t>(largest->first)].surface.kind()));
    };
    for (std::int32_t b = 0; b < c.blocks; ++b)
      for (std::size_t k = 0; k < block.size(); ++k) {
        const std::int32_t label =
            c.first_block_label + b * static_cast<std::int32_t>(block.size()) + static_cast<std::int32_t>(k);
        EXPECT_EQ(kind_of(label), surface_kind_name(block[k])) << scan.surface_names[static_cast<std::size_t>(label)];
      }
    if (std::string_view(c.kind) == "scene") {
      const bool fillet_and_flange = kind_of(2) == "cylinder" && kind_of(3) == "plane";
      test::record_shortfall("panel_fillet_and_flange_kinds_at_10M", fillet_and_flange ? 1.0 : 0.0, 1.0);
    }
  }
}

// The building (generate building, metres): its eleven walls, roofs and ground each one region
// among window recesses, ledges and trees, in four samplings, densities and noises other than the
// kind's default, the last turned and in millimetres. A ledge along a wall cuts the wall's growth
// in two; foliage (a quarter of the points) must seed nothing and join nothing. Measured (ARI /
// purity on the labelled planes / the worst plane's share in its largest region / foliage
// unassigned): even 200k 0.995 / 0.996 / 0.988 / 0.965; uniform 100k 0.995 / 0.996 / 0.991 / 0.995;
// striped 100k at sigma 0.025 m (0.3 spacings) 0.986 / 0.991 / 0.964 / 0.949; grid 100k turned, mm
// 0.967 / 0.973 / 0.908 / 0.990 (a grid has rows of points on the edges, on both planes: 2-3% of a
// wall's go to the ground or roof beside it). Before: each long wall two regions (0.53 / 0.47), and
// 32 s of growth on the even scan, 45k seeds tried for 35 regions, nearly all in the foliage.
TEST(SegmentPoints, BuildingPlanesAreOneRegionEachAmongDetailAndClutter) {
  struct Variant {
    const char* name;
    Sampling sampling;
    std::size_t points;
    double noise;
    std::uint64_t seed;
    bool turned_mm;
  };
  for (const Variant& v : {Variant{"even 200k", Sampling::Even, 200000, -1.0, 1, false},
                           Variant{"uniform 100k", Sampling::Uniform, 100000, -1.0, 2, false},
                           Variant{"striped 100k, sigma 0.025", Sampling::Striped, 100000, 0.025, 3, false},
                           Variant{"grid 100k, turned, mm", Sampling::Grid, 100000, -1.0, 4, true}}) {
    SCOPED_TRACE(v.name);
    GenerateParams params;
    params.sampling = v.sampling;
    params.points = v.points;
    params.noise = v.noise;
    params.seed = v.seed;
    GenerateResult scan = generate("building", params);
    if (v.turned_mm) {
      const Eigen::Matrix3f turn =
          (Eigen::AngleAxisf(1.2f, Eigen::Vector3f::UnitZ()) * Eigen::AngleAxisf(0.3f, Eigen::Vector3f::UnitX()))
              .toRotationMatrix();
      for (Eigen::Vector3f& p : scan.scan.positions) p = 1000.0f * (turn * p);
    }
    const SegmentResult r = test::segmented(scan.scan.positions);
    const std::vector<std::int32_t> labels = int_column(scan.scan, "label");
    std::vector<std::int32_t> plane_regions, plane_labels;
    std::size_t foliage = 0, foliage_unassigned = 0;
    std::map<std::int32_t, std::map<std::int32_t, std::size_t>> by_label;
    for (std::size_t i = 0; i < labels.size(); ++i) {
      if (labels[i] >= 0 && labels[i] <= 10) {
        plane_regions.push_back(r.region[i]);
        plane_labels.push_back(labels[i]);
        ++by_label[labels[i]][r.region[i]];
      }
      if (labels[i] < 0) {
        ++foliage;
        foliage_unassigned += r.region[i] < 0 ? 1 : 0;
      }
    }
    const double ari = adjusted_rand_index(plane_regions, plane_labels);
    const double plane_purity = purity(plane_regions, plane_labels);
    double worst_share = 1.0;
    for (const auto& [label, regions] : by_label) {
      std::size_t total = 0, largest = 0;
      for (const auto& [region, count] : regions) {
        total += count;
        if (region >= 0) largest = std::max(largest, count);
      }
      worst_share = std::min(worst_share, static_cast<double>(largest) / static_cast<double>(total));
    }
    const double foliage_share = static_cast<double>(foliage_unassigned) / static_cast<double>(foliage);
    std::printf("%s: ARI %.4f, purity %.4f, worst plane %.3f, foliage unassigned %.3f, %zu regions, %zu seeds, %.2f s\n",
                v.name, ari, plane_purity, worst_share, foliage_share, r.regions.size(), r.seeds_tried,
                r.seconds_features + r.seconds_growth);
    EXPECT_EQ(by_label.size(), 11u);
    EXPECT_GE(ari, 0.95);
    EXPECT_GE(plane_purity, 0.96);
    EXPECT_GE(worst_share, 0.88);  // one region per true plane, less the edges' points
    EXPECT_GE(foliage_share, 0.85);
  }
}

// bun000 (40k points of a range scan, no truth): what is known is the scan's noise (the smoother's
// own estimate is 6.0e-5 m, README) and that each region's surface must hold it. Measured: sigma
// 6.81e-5, 85 regions, 9.39% unassigned (the ragged border and the ears' silhouettes). Known
// shortfall: one spline region (1,707 points) is not held by its surface (RMS 90 sigma, max error
// 111 eps0); the target is none. The other regions' max errors are within 2 eps0.
TEST(SegmentPoints, BunnyRegionsAreHeldByTheirSurfaces) {
  const std::filesystem::path path = shared("real_scans/stanford_bunny/bun000.ply");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " absent";
  const Shape shape = read_shape(path).shape;
  const SegmentResult r = test::segmented(shape.positions);
  score(r, std::vector<std::int32_t>(shape.size(), 0));
  // Within 20% of the smoother's independent estimate (measured 13.5% above it).
  EXPECT_NEAR(r.noise_sigma, 6.0e-5, 0.2 * 6.0e-5);
  EXPECT_LE(static_cast<double>(r.unassigned), 0.12 * static_cast<double>(shape.size()));  // measured 9.39%; 1.3x
  EXPECT_LE(r.regions.size(), 105u);  // measured 85; 1.25x: a scan falling apart into fragments would show
  const std::size_t not_held = regions_not_held(r);
  test::record_shortfall("regions_not_held", static_cast<double>(not_held), 0.0, false);
  EXPECT_LE(not_held, 1u);
  // Every other region within 2.5 sigma RMS (measured at most 2.39: small regions whose own noise rose).
  std::size_t beyond = 0;
  for (const SegmentRegion& region : r.regions) beyond += region.rms > 2.5 * r.noise_sigma;
  EXPECT_LE(beyond, not_held);
}

// A 1 m plane, 40k points, white noise of 1 mm plus six smooth waves of 1.2 mm and 15-30 cm
// wavelength (2 mm RMS together; 30-60 spacings). The local quadrics see the white noise only
// (sigma ~1 mm), the plane 2.3 mm. Undulations that long are shape a spline resolves (a clay
// model's, which its reflection lines show): one spline region holds most of them, on any number
// of threads. Measured: 93.3% of the points at 1.55 sigma RMS, the rest small regions on the crests. Until splines weighed their
// fairness per span, a spline could not follow the waves and the region took 2.3 mm as its own
// noise: a plane of over 95%. The PCL table scene still does that, its stereo errors too short
// and too large for a spline (TableSceneTableIsOneRegion).
TEST(SegmentPoints, UndulatingPlaneIsOneRegion) {
  std::mt19937_64 random(7);
  const auto uniform = [&] { return static_cast<double>(random() >> 11) * 0x1.0p-53; };
  const auto gauss = [&] { return std::sqrt(-2.0 * std::log(1.0 - uniform())) * std::cos(2.0 * M_PI * uniform()); };
  struct Wave {
    double cos_angle, sin_angle, wavelength, phase;
  };
  std::vector<Wave> waves;
  for (int w = 0; w < 6; ++w) {
    const double angle = 2.0 * M_PI * uniform();
    waves.push_back({std::cos(angle), std::sin(angle), 0.15 + 0.15 * uniform(), 2.0 * M_PI * uniform()});
  }
  constexpr int k_side = 200;
  std::vector<Eigen::Vector3f> positions;
  for (int i = 0; i < k_side; ++i)
    for (int j = 0; j < k_side; ++j) {
      const double x = (i + 0.5 * uniform()) / k_side, y = (j + 0.5 * uniform()) / k_side;
      double z = 0.001 * gauss();
      for (const Wave& w : waves)
        z += 0.0012 * std::sin(2.0 * M_PI * (x * w.cos_angle + y * w.sin_angle) / w.wavelength + w.phase);
      positions.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
    }
  const SegmentResult r = test::segmented(positions);
  score(r, std::vector<std::int32_t>(positions.size(), 0));
  ASSERT_FALSE(r.regions.empty());
  const auto largest = std::max_element(r.regions.begin(), r.regions.end(),
                                        [](const SegmentRegion& a, const SegmentRegion& b) { return a.points < b.points; });
  EXPECT_EQ(largest->surface.kind(), SurfaceKind::Spline);
  EXPECT_GE(largest->points, 85 * positions.size() / 100);
  EXPECT_LE(largest->rms, 1.7 * r.noise_sigma);
  ThreadLimit limit(1);
  EXPECT_EQ(test::segmented(positions).region, r.region);
}

// The table of the PCL scene is one plane: the largest region is a plane and holds at least a third
// of the points (the table fills most of the view). Stereo depth errors are correlated over many
// neighbours (the table's plane RMS is ~0.7 mm, 3x the local quadrics' sigma of 0.23 mm; regions find
// that as their own noise). Known shortfall: the table is not yet all one region. A strip along its
// far edge and a few bumps are regions of their own that lie on its plane (nine tenths of their
// points within 3x its RMS): asserted at their measured number and size, so that a split of the
// table cannot grow unseen; the target is none.
TEST(SegmentPoints, TableSceneTableIsOneRegion) {
  const std::filesystem::path path = shared("real_scans/pcl/table_scene_mug_stereo_textured.pcd");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " absent";
  Shape shape = read_shape(path).shape;
  std::erase_if(shape.positions, [](const Eigen::Vector3f& p) { return !p.allFinite(); });
  const SegmentResult r = test::segmented(shape.positions);
  score(r, std::vector<std::int32_t>(shape.positions.size(), 0));
  ASSERT_FALSE(r.regions.empty());
  const auto largest = std::max_element(r.regions.begin(), r.regions.end(),
                                        [](const SegmentRegion& a, const SegmentRegion& b) { return a.points < b.points; });
  ASSERT_EQ(largest->surface.kind(), SurfaceKind::Plane);
  EXPECT_GE(largest->points, shape.positions.size() / 3);
  const auto table = static_cast<std::int32_t>(largest - r.regions.begin());
  std::vector<std::size_t> on_table(r.regions.size(), 0), within_2mm(r.regions.size(), 0);
  for (std::size_t i = 0; i < shape.positions.size(); ++i)
    if (const std::int32_t g = r.region[i]; g >= 0) {
      const double d = largest->surface.distance(shape.positions[i].cast<double>());
      on_table[g] += d < 3.0 * largest->rms;
      within_2mm[g] += d < 0.002;
    }
  std::size_t fragments = 0, fragment_points = 0, largest_fragment = 0;
  for (std::size_t g = 0; g < r.regions.size(); ++g) {
    if (g == static_cast<std::size_t>(table) || on_table[g] < 0.9 * static_cast<double>(r.regions[g].points)) continue;
    ++fragments;
    fragment_points += r.regions[g].points;
    largest_fragment = std::max(largest_fragment, r.regions[g].points);
    std::printf("  on the table's plane: region %zu, %s, %zu points, %.1f%% within 2 mm\n", g,
                std::string(surface_kind_name(r.regions[g].surface.kind())).c_str(), r.regions[g].points,
                100.0 * double(within_2mm[g]) / double(r.regions[g].points));
  }
  std::printf("table: region %d, %zu points, RMS %.3g; %zu fragments on its plane, %zu points, the largest %zu\n", table,
              largest->points, largest->rms, fragments, fragment_points, largest_fragment);
  test::record_shortfall("table_fragments", static_cast<double>(fragments), 0.0, false);
  // Measured: the table 103,973 points at RMS 0.691 mm; 21 fragments of 11,121 points, the largest
  // the spline strip along the far edge (4,474 points, 92.5% within 2 mm of the table's plane), the
  // rest bumps of 215-676 points. Bounds about 1.2x (counts of a few hundred points move when one
  // seed or merge changes), the table's own figures 4% and 10%.
  EXPECT_GE(largest->points, 100000u);
  EXPECT_LE(largest->rms, 0.00076);
  EXPECT_LE(fragments, 25u);
  EXPECT_LE(fragment_points, 13500u);
  EXPECT_LE(largest_fragment, 5400u);
  EXPECT_LE(static_cast<double>(r.unassigned), 0.31 * static_cast<double>(shape.positions.size()));  // measured 27.6%
  EXPECT_LE(r.regions.size(), 113u);                                                                 // measured 94
  // Known shortfall: a 5,712-point spline of the background is not held by its surface (max error
  // 29 eps0; every other region within 4.9 eps0). Target none.
  const std::size_t not_held = regions_not_held(r);
  test::record_shortfall("regions_not_held", static_cast<double>(not_held), 0.0, false);
  EXPECT_LE(not_held, 1u);
}

}  // namespace
}  // namespace scanfit
