#pragma once
//! \file
//! \brief `scanfit render`: pictures of a mesh or cloud for visual interrogation: shading,
//! reflection lines, curvature, regions, deviation and any vertex property, with legends in real units.

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "scanfit/geometry/shape.h"
#include "scanfit/render/frame.h"
#include "scanfit/render/image.h"
#include "scanfit/render/reflection.h"
#include "scanfit/render/view.h"

namespace scanfit {

enum class RenderMode { Shaded, Reflection, Curvature, Regions, Deviation, Scalar, Continuity };
//! \brief Which curvature a curvature picture shows (from the properties `analyze` writes).
enum class CurvatureKind { Mean, Gaussian, K1, K2, MaxAbs };

struct RenderParams {
  RenderMode mode = RenderMode::Shaded;
  std::string scalar;                   //!< Scalar mode: the vertex property shown
  CurvatureKind curvature = CurvatureKind::Mean;
  Eigen::Vector3d eye{1, -1, 1};        //!< from the model toward the viewer (view_direction())
  int width = 1200;                     //!< pixels, the legend included
  int height = 900;
  LineLights lights;                    //!< Reflection mode
  double range = 0.0;                   //!< half-range of the signed colour maps, property units;
                                        //!< 0 = the 98th percentile of |value| (outliers saturate)
  double tolerance = 0.0;               //!< Deviation mode: half-width of the green band, model units; 0 = range / 4
  double splat_radius = 0.0;            //!< clouds: disc radius, model units; 0 = 0.9 x mean spacing
  double spacing = 0.0;                 //!< the shape's mean spacing when the caller has it, model units; 0 = measured here
  bool legend = true;                   //!< colour bar with tick values beside the model
};

struct RenderResult {
  Image image;
  Frame frame;                //!< the model's pixels (the viewport left of the legend)
  Camera camera;
  LineLights lights;          //!< Reflection mode: the lights used (the default direction resolved)
  std::string quantity;       //!< what the colours show, e.g. "mean curvature"
  double range = 0.0;         //!< half-range used by signed maps
  double tolerance = 0.0;     //!< green band used by deviation
  double minimum = 0.0;       //!< smallest and largest value shown (Scalar mode)
  double maximum = 0.0;
};

//! \brief Renders a picture. Normals are the shape's, else estimated (angle-weighted on meshes,
//! PCA on clouds). Every mode but Reflection is lit alike: a headlight above and left of the eye
//! (ambient, diffuse and a highlight) scales the colour of each pixel, so a colour map shows the
//! shape under it as the shaded picture does; legends are unlit. Modes:
//! - Shaded: grey.
//! - Reflection: black and white stripes of `lights` (reflection_field()), anti-aliased, unlit.
//! - Curvature: `mean_curvature`, `gaussian_curvature`, `k1`, `k2` or max(|k1|, |k2|) on a banded
//!   symmetric diverging map (blue negative, red positive) of +-range: equal values get one hue.
//! - Regions: int `region`, one colour per id (-1 grey), boundaries dark.
//! - Deviation: float `deviation`, green within +-tolerance, blue below, red above, banded to +-range.
//! - Scalar: any vertex property, sequential map from its minimum to its maximum.
//! \throw InputError naming the missing property (e.g. "no k1/k2 properties: run `scanfit analyze`
//! first") or a parameter out of range; Error when GL is unavailable.
RenderResult render(const Shape& shape, const RenderParams& params = {});

//! \brief The modes by name, as `scanfit render --mode` spells them, alphabetical: curvature,
//! deviation, reflection, regions, scalar, shaded.
const std::vector<std::pair<std::string, RenderMode>>& render_modes();
//! \brief The curvatures by name, as `--curvature` spells them, alphabetical: gaussian, k1, k2, max
//! (max |k|), mean.
const std::vector<std::pair<std::string, CurvatureKind>>& curvature_kinds();
//! \brief The mode or curvature of `name` in one of the lists above.
//! \throw InputError naming `name` and the names there are.
RenderMode render_mode(std::string_view name);
CurvatureKind curvature_kind(std::string_view name);

}  // namespace scanfit
