#pragma once
//! \file
//! \brief The `analyze` stage (ARCHITECTURE.md): curvature, G0/G1 noise and their percentile
//! thresholds, sharp edges, filtered HK surface-type labels, and their vertex properties (CLI.md).

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "scanfit/analysis/curvature.h"
#include "scanfit/analysis/sharp_edges.h"
#include "scanfit/analysis/surface_type.h"
#include "scanfit/geometry/shape.h"

namespace scanfit {

class ScanContext;

struct AnalyzeParams {
  CurvatureParams curvature;  //!< ball radius (0 = from the noise, see CurvatureParams) and order
  double percentile = 90.0;   //!< G0/G1 thresholds: the value above this percentage of the vertices, 0 to 100
  SharpEdgeParams sharp;      //!< c = 10, band 1.5 local spacings
  int median_passes = 1;      //!< median filter passes over the graph before the mean filter, >= 0
  int mean_passes = 2;        //!< mean filter passes, >= 0
  //! HK zero band in multiples of the curvature noise (the standard deviation of a single fit's H,
  //! AnalyzeResult::curvature_noise); 5 keeps the filtered noise of flat and cylindrical parts out of
  //! the signs. >= 0.
  double zero_band = 5.0;
  std::function<void(double)> progress;  //!< called with the fraction done, from the calling thread
};

//! \brief Wall time of the stages of analyze(), seconds.
struct AnalyzeSeconds {
  double tree = 0.0;       //!< mean spacing and the kd-tree
  double normals = 0.0;    //!< starting normals (analysis_normals())
  double curvature = 0.0;  //!< estimate_curvature(), see CurvatureResult for its parts
  double sharp = 0.0;      //!< G0/G1 thresholds, local spacing, detect_sharp_edges()
  double labels = 0.0;     //!< filters and HK labels
};

struct AnalyzeResult {
  CurvatureResult curvature;
  std::vector<Eigen::Vector3f> normals;  //!< fitted normals, the starting ones where no fit; one orientation per part
  std::vector<float> spacing;            //!< l_avg per vertex
  SharpEdges sharp;
  std::vector<float> mean_filtered, gaussian_filtered;  //!< H and K after the filters
  std::vector<std::int32_t> hk_label;                   //!< SurfaceType codes; unfitted vertices are flat
  std::array<std::size_t, 8> label_counts{};            //!< vertices per hk_label code
  double noise_g0_threshold = 0.0;  //!< model units
  double noise_g1_threshold = 0.0;  //!< radians
  double curvature_noise = 0.0;     //!< expected standard deviation of one fit's H, 1/model units
  double zero_band = 0.0;           //!< the HK zero band used, 1/model units
  double mean_spacing = 0.0;        //!< model units
  AnalyzeSeconds seconds;
};

//! \brief Runs the analysis (seed 000, "Noise and Curvature Estimation", "Sharp Edge Detection",
//! "Surface-Type Labeling"): quadric fits over a ball at every vertex; G0 and G1 thresholds as
//! percentiles over the fitted vertices; sharp edges (detect_sharp_edges()); H and K median- then
//! mean-filtered over `graph` (sharp and smooth vertices filtered apart, so a crease does not bleed
//! into its neighbours); HK labels with a zero band of `zero_band` times the curvature noise,
//! 7 sigma / (sqrt(N) r^2) for noise sigma, N points per ball (median) and radius r (the standard
//! deviation of H of a quadric fitted to N noisy points spread over a disc, with these weights).
//! Starting normals are the context's normals(), except for a cloud that has none: its PCA normals
//! are oriented through the fits (CurvatureParams::orient_centres), to the same convention.
//! Uses the context's graph, kd-tree and spacing.
//! \throw InputError for parameters out of range.
AnalyzeResult analyze(ScanContext& context, const AnalyzeParams& params = {});

//! \brief Writes the results into the context as CLI.md's vertex properties: k1 k2 mean_curvature
//! gaussian_curvature noise_g0 noise_g1 (float), sharp (uchar), hk_label (int), and
//! red green blue (uchar): mean curvature on a diverging map, red where convex (H < 0), blue where
//! concave, white at zero, saturated at the 95th percentile of |H| over the smooth vertices.
//! The context's normals stay: a caller that wants the fitted ones sets them
//! (ScanContext::set_normals(result.normals, NormalSource::Analysis)).
void store_analysis(const AnalyzeResult& result, ScanContext& context);

//! \brief The display colour of a mean curvature `mean` on the map above with saturation `range`.
std::array<std::uint8_t, 3> curvature_color(double mean, double range);

}  // namespace scanfit
