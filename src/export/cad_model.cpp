#include "scanfit/export/cad_model.h"

#include "export/face_mesh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <string>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <BRepBuilderAPI_MakeEdge.hxx>
#include <BRepBuilderAPI_MakeWire.hxx>
#include <BRepBuilderAPI_Sewing.hxx>
#include <BRepBuilderAPI_Transform.hxx>
#include <BRepCheck_Analyzer.hxx>
#include <BRepLib.hxx>
#include <BRep_Builder.hxx>
#include <BRep_Tool.hxx>
#include <BSplCLib.hxx>
#include <GC_MakeSegment.hxx>
#include <GeomAPI_Interpolate.hxx>
#include <GeomAPI_PointsToBSpline.hxx>
#include <GeomAPI_ProjectPointOnCurve.hxx>
#include <GeomLProp_SLProps.hxx>
#include <Geom_BSplineCurve.hxx>
#include <Geom_BSplineSurface.hxx>
#include <Geom_ConicalSurface.hxx>
#include <Geom_CylindricalSurface.hxx>
#include <Geom_Plane.hxx>
#include <Geom_SphericalSurface.hxx>
#include <IGESControl_Controller.hxx>
#include <IGESControl_Writer.hxx>
#include <Interface_Static.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_Printer.hxx>
#include <STEPControl_Writer.hxx>
#include <ShapeFix_Face.hxx>
#include <Standard_Failure.hxx>
#include <TColStd_Array1OfInteger.hxx>
#include <TColStd_Array1OfReal.hxx>
#include <TColgp_Array1OfPnt.hxx>
#include <TColgp_Array2OfPnt.hxx>
#include <TColgp_HArray1OfPnt.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopTools_IndexedDataMapOfShapeListOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Edge.hxx>
#include <TopoDS_Face.hxx>
#include <TopoDS_Shell.hxx>
#include <TopoDS_Vertex.hxx>
#include <TopoDS_Wire.hxx>
#include <gp_Trsf.hxx>
#include <gp_Vec.hxx>
#include <math_Matrix.hxx>

#include "export/partition.h"
#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"
#include "scanfit/fitting/surface_model.h"
#include "scanfit/geometry/property_names.h"
#include "scanfit/io/write.h"
#include "scanfit/neighbors/kdtree.h"
#include "scanfit/neighbors/scan_context.h"
#include "scanfit/reconstruction/reconstruct.h"

namespace scanfit {

struct CadModel::Impl {
  TopoDS_Shell shell;  //!< in the scan's local frame, where OCCT's tolerances suit the numbers
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  //!< the scan's Shape::origin: files are written from it
  CadSummary summary;
  std::vector<std::int64_t> face_regions;
};

CadModel::CadModel() : impl_(std::make_unique<Impl>()) {}
CadModel::~CadModel() = default;
CadModel::CadModel(CadModel&&) noexcept = default;
CadModel& CadModel::operator=(CadModel&&) noexcept = default;
const CadSummary& CadModel::summary() const { return impl_->summary; }
const std::vector<std::int64_t>& CadModel::face_regions() const { return impl_->face_regions; }

namespace {

gp_Pnt point(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }
gp_Dir direction(const Eigen::Vector3d& d) { return {d.x(), d.y(), d.z()}; }
Eigen::Vector3d vector(const gp_XYZ& p) { return {p.X(), p.Y(), p.Z()}; }

// A frame whose x axis points away from `toward` in the plane normal to z: the parameter seam of a
// periodic surface (u = 0) then lies opposite the region's points, outside any face not wrapping
// all the way round.
gp_Ax3 frame(const Eigen::Vector3d& origin, const Eigen::Vector3d& z, const Eigen::Vector3d& toward) {
  Eigen::Vector3d x = -(toward - toward.dot(z) * z);
  x = x.norm() > 1e-9 ? Eigen::Vector3d(x.normalized()) : z.unitOrthogonal();
  return {point(origin), direction(z), direction(x)};
}

// The parameter box a freeform surface is written over: [0, 1]^2 and the feet of its region's border
// (where its seams run), 2% wider, within the box that project() keeps to.
std::pair<Eigen::Vector2d, Eigen::Vector2d> parameter_box(const SplineSurface& s, std::span<const Eigen::Vector3d> border) {
  Eigen::Vector2d lo = Eigen::Vector2d::Zero(), hi = Eigen::Vector2d::Ones();
  for (const Eigen::Vector3d& x : border) {
    const Eigen::Vector2d uv = project(s, x, s.coarse_start(x)).uv;
    lo = lo.cwiseMin(uv);
    hi = hi.cwiseMax(uv);
  }
  const Eigen::Vector2d pad = 0.02 * (hi - lo);
  return {(lo - pad).cwiseMax(s.min_parameter()), (hi + pad).cwiseMin(s.max_parameter())};
}

// The spline as one OCCT B-spline over parameter_box(): the same polynomial
// pieces, the end ones extended as spline.h extrapolates them, since seams run where two surfaces
// meet, beyond the points a spline was fitted to, and OCCT does not extrapolate. On the knots lo (x4),
// 1/n, ..., (n-1)/n, hi (x4) this is still a spline of n + 3 poles a direction, so interpolating ours
// at the Greville points gives it exactly.
Handle(Geom_BSplineSurface) extended_spline(const SplineSurface& s, std::span<const Eigen::Vector3d> border) {
  const auto [lo, hi] = parameter_box(s, border);
  struct Direction {
    TColStd_Array1OfReal knots, flat;
    TColStd_Array1OfInteger mults;
    std::vector<double> greville;
    Eigen::MatrixXd basis;  // basis(i, k): pole k's B-spline at greville[i]
  };
  const auto direction = [](int spans, double first, double last) {
    Direction d{TColStd_Array1OfReal(1, spans + 1),
                TColStd_Array1OfReal(1, spans + 7),
                TColStd_Array1OfInteger(1, spans + 1),
                {},
                Eigen::MatrixXd::Zero(spans + 3, spans + 3)};
    for (int k = 0; k <= spans; ++k) {
      d.knots(k + 1) = k == 0 ? first : k == spans ? last : static_cast<double>(k) / spans;
      d.mults(k + 1) = k == 0 || k == spans ? 4 : 1;
    }
    for (int k = 0; k < spans + 7; ++k) d.flat(k + 1) = d.knots(std::clamp(k - 3, 0, spans) + 1);
    for (int i = 0; i < spans + 3; ++i) {
      d.greville.push_back((d.flat(i + 2) + d.flat(i + 3) + d.flat(i + 4)) / 3.0);
      math_Matrix values(1, 1, 1, 4);
      int first = 0;
      BSplCLib::EvalBsplineBasis(0, 4, d.flat, d.greville.back(), first, values);
      for (int k = 0; k < 4; ++k) d.basis(i, first - 1 + k) = values(1, k + 1);
    }
    return d;
  };
  const Direction u = direction(s.spans_u(), lo.x(), hi.x()), v = direction(s.spans_v(), lo.y(), hi.y());
  const int nu = s.spans_u() + 3, nv = s.spans_v() + 3;
  const Eigen::PartialPivLU<Eigen::MatrixXd> solve_u(u.basis), solve_v(v.basis);
  TColgp_Array2OfPnt poles(1, nu, 1, nv);
  std::array<Eigen::MatrixXd, 3> coordinate;
  for (int c = 0; c < 3; ++c) {
    Eigen::MatrixXd samples(nu, nv);
    for (int i = 0; i < nu; ++i)
      for (int j = 0; j < nv; ++j) samples(i, j) = s.point(u.greville[i], v.greville[j])[c];
    // samples = B_u P B_v^T
    coordinate[c] = solve_v.solve(solve_u.solve(samples).transpose()).transpose();
  }
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j)
      poles(i + 1, j + 1) = gp_Pnt(coordinate[0](i, j), coordinate[1](i, j), coordinate[2](i, j));
  return new Geom_BSplineSurface(poles, u.knots, v.knots, u.mults, v.mults, 3, 3);
}

// The OCCT form of a surface, exact: analytic kinds as themselves, the freeform ones as B-splines
// of their own polynomial pieces, extended over the feet of `border` (extended_spline()). `toward`: the mean direction of the region's points from the centre
// or axis, for where a periodic surface's seam goes.
Handle(Geom_Surface)
    occt_surface(const Surface& surface, const Eigen::Vector3d& toward, std::span<const Eigen::Vector3d> border) {
  switch (surface.kind()) {
    case SurfaceKind::Plane: {
      const Plane& p = surface.as<Plane>();
      return new Geom_Plane(gp_Ax3(point(p.offset * p.normal), direction(p.normal), direction(p.normal.unitOrthogonal())));
    }
    case SurfaceKind::Sphere: {  // the poles away from the region: its points about the equator
      const Sphere& s = surface.as<Sphere>();
      const Eigen::Vector3d m = toward.norm() > 1e-9 ? Eigen::Vector3d(toward.normalized()) : Eigen::Vector3d::UnitX();
      return new Geom_SphericalSurface(frame(s.center, m.unitOrthogonal(), m), s.radius);
    }
    case SurfaceKind::Cylinder: {
      const Cylinder& c = surface.as<Cylinder>();
      return new Geom_CylindricalSurface(frame(c.point, c.axis, toward), c.radius);
    }
    case SurfaceKind::Cone: {
      const Cone& c = surface.as<Cone>();
      return new Geom_ConicalSurface(frame(c.apex, c.axis, toward), c.half_angle, 0.0);
    }
    case SurfaceKind::Bezier: return extended_spline(SplineSurface(surface.as<BezierPatch>()), border);
    case SurfaceKind::Spline: return extended_spline(surface.as<SplineSurface>(), border);
  }
  throw InputError("export: unknown surface kind");
}

// Where the region's points lie seen from the surface's centre or axis (zero for a plane or patch).
Eigen::Vector3d mean_direction(const Surface& surface, std::span<const Eigen::Vector3d> points) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    switch (surface.kind()) {
      case SurfaceKind::Sphere: d = p - surface.as<Sphere>().center; break;
      case SurfaceKind::Cylinder: d = p - surface.as<Cylinder>().point; break;
      case SurfaceKind::Cone: d = p - surface.as<Cone>().apex; break;
      default: break;
    }
    if (d.norm() > 0.0) sum += d.normalized();
  }
  return sum;
}

class Builder {
 public:
  Builder(ScanContext& context, const SurfaceModel& model, const CadParams& params, CadModel::Impl& out)
      : context_(context), model_(model), params_(params), out_(out) {}

  void run();

 private:
  void lay_on_mesh();
  void make_surfaces();
  void make_vertices();
  void make_edges();
  void make_faces();
  void sew();
  void summarise();
  void progress(double fraction) const {
    if (params_.progress) params_.progress(fraction);
  }
  const Surface* surface_of(std::int32_t label) const {
    return label < 0 ? nullptr : &model_.surfaces[static_cast<std::size_t>(label)].surface;
  }

  ScanContext& context_;
  const SurfaceModel& model_;
  const CadParams& params_;
  CadModel::Impl& out_;
  double tolerance_ = 0.0;
  double reach_ = 0.0;  // how far a mesh vertex may move to where its surfaces meet
  Shape mesh_;          // labels are surface indices, -1 none
  cad::Partition partition_;
  std::vector<Handle(Geom_Surface)> surfaces_;
  std::vector<double> side_;  // per surface: +1 when its normal agrees with the mesh's winding, -1 when not
  std::map<std::uint32_t, TopoDS_Vertex> vertices_;
  std::vector<TopoDS_Edge> edges_;  // per chain
  std::vector<TopoDS_Face> faces_;  // per component, in face_regions' order
};

// The mesh the regions are laid on, its faces labelled with surface indices.
void Builder::lay_on_mesh() {
  std::map<std::int64_t, std::int32_t> surface_index;
  for (std::size_t s = 0; s < model_.surfaces.size(); ++s)
    surface_index.emplace(model_.surfaces[s].region, static_cast<std::int32_t>(s));
  std::vector<std::int32_t> label_of_point(context_.size(), -1);
  for (std::size_t i = 0; i < label_of_point.size(); ++i) {
    const auto found = model_.region[i] < 0 ? surface_index.end() : surface_index.find(model_.region[i]);
    if (found != surface_index.end()) label_of_point[i] = found->second;
  }
  std::vector<std::int32_t> face_label;
  if (context_.is_mesh()) {
    mesh_.positions = context_.shape().positions;
    mesh_.triangles = context_.shape().triangles;
    face_label.resize(mesh_.triangles.size());
    for (std::size_t f = 0; f < face_label.size(); ++f) {  // the majority of its corners, else the smallest
      std::array<std::int32_t, 3> l{};
      for (int k = 0; k < 3; ++k) l[k] = label_of_point[mesh_.triangles[f][k]];
      std::sort(l.begin(), l.end());
      face_label[f] = l[1] == l[0] || l[1] == l[2] ? l[1] : (l[0] >= 0 ? l[0] : l[1] >= 0 ? l[1] : l[2]);
    }
    reach_ = 1.5 * context_.spacing();
  } else {
    // A vertex lies within its cell, so the gap allowed grows with the cell: else the trim would cut
    // holes along the creases, where the vertices sit farthest from the points.
    ReconstructParams coarse{.cell_spacings = params_.cell_spacings,
                             .max_gap = std::max(ReconstructParams{}.max_gap, 1.5 * params_.cell_spacings)};
    mesh_ = reconstruct(context_, nullptr, coarse).mesh;
    const KdTree& tree = context_.kd_tree();
    face_label.resize(mesh_.triangles.size());
    parallel_for(face_label.size(), [&](std::size_t f) {
      const Triangle& t = mesh_.triangles[f];
      const Eigen::Vector3f centre = (mesh_.positions[t[0]] + mesh_.positions[t[1]] + mesh_.positions[t[2]]) / 3.0f;
      thread_local std::vector<Neighbor> nearest;
      tree.knn(centre, 1, nearest);
      face_label[f] = nearest.empty() ? -1 : label_of_point[nearest[0].index];
    });
    reach_ = 1.5 * params_.cell_spacings * context_.spacing();
  }
  partition_ = cad::partition_mesh(mesh_, std::move(face_label), params_.min_faces);
}

void Builder::make_surfaces() {
  const std::size_t n = model_.surfaces.size();
  std::vector<std::vector<Eigen::Vector3d>> points(n);
  std::vector<double> agree(n, 0.0);
  for (std::size_t f = 0; f < mesh_.triangles.size(); ++f) {
    const std::int32_t label = partition_.face_label[f];
    if (label < 0) continue;
    const Triangle& t = mesh_.triangles[f];
    const Eigen::Vector3d a = mesh_.positions[t[0]].cast<double>(), b = mesh_.positions[t[1]].cast<double>(),
                          c = mesh_.positions[t[2]].cast<double>();
    const Eigen::Vector3d centre = (a + b + c) / 3.0;
    agree[static_cast<std::size_t>(label)] += (b - a).cross(c - a).dot(surface_of(label)->normal(centre));
    points[static_cast<std::size_t>(label)].push_back(centre);
  }
  std::vector<std::vector<Eigen::Vector3d>> border(n);
  for (const cad::Chain& chain : partition_.chains)
    for (const std::uint32_t v : chain.vertices)
      for (const std::int32_t label : {chain.left, chain.right})
        if (label >= 0) border[static_cast<std::size_t>(label)].push_back(mesh_.positions[v].cast<double>());
  surfaces_.resize(n);
  side_.resize(n);
  for (std::size_t s = 0; s < n; ++s) {
    const Surface& surface = model_.surfaces[s].surface;
    surfaces_[s] = occt_surface(surface, mean_direction(surface, points[s]), border[s]);
    side_[s] = agree[s] >= 0.0 ? 1.0 : -1.0;
  }
}

// One vertex per chain end, where the surfaces of the faces about it meet.
void Builder::make_vertices() {
  std::map<std::uint32_t, std::vector<std::int32_t>> labels;
  for (const cad::Chain& chain : partition_.chains) labels[chain.vertices.front()], labels[chain.vertices.back()];
  for (std::size_t f = 0; f < mesh_.triangles.size(); ++f)
    for (const std::uint32_t v : mesh_.triangles[f]) {
      const auto found = labels.find(v);
      const std::int32_t label = partition_.face_label[f];
      if (found != labels.end() && label >= 0 &&
          std::find(found->second.begin(), found->second.end(), label) == found->second.end())
        found->second.push_back(label);
    }
  for (auto& [v, around] : labels) {
    std::sort(around.begin(), around.end());
    std::vector<const Surface*> meeting;
    for (const std::int32_t label : around) meeting.push_back(surface_of(label));
    const Eigen::Vector3d p = meeting_point(meeting, mesh_.positions[v].cast<double>(), reach_);
    BRep_Builder builder;
    TopoDS_Vertex vertex;
    builder.MakeVertex(vertex, point(p), 0.1 * tolerance_);
    vertices_.emplace(v, vertex);
  }
}

// The largest distance of `points` from `curve`.
double deviation(const Handle(Geom_Curve)& curve, std::span<const gp_Pnt> points) {
  double worst = 0.0;
  for (const gp_Pnt& p : points) {
    GeomAPI_ProjectPointOnCurve on(p, curve);
    worst = std::max(worst, on.NbPoints() > 0 ? on.LowerDistance() : p.Distance(curve->Value(curve->FirstParameter())));
  }
  return worst;
}

// A curve from the first point to the last within `tolerance` of every point: a C2 B-spline
// approximation of 64 points evenly along the chain (OCCT's approximation costs grow fast with the
// points, and most seams are smooth enough for 64) when it holds all of them, else the curve
// through an even selection of them, 64 first, then four times more until it holds them all.
// Through every point of a dense scan's seam, thousands, a curve wiggles with their last zigzag:
// a thousand poles, which OCCT's mesher took hours over (a 10M-point scene).
Handle(Geom_Curve) edge_curve(std::span<const gp_Pnt> points, double tolerance) {
  constexpr std::size_t k_first = 64;
  const std::size_t n = points.size();
  if (n == 2) return Handle(Geom_Curve)(GC_MakeSegment(points[0], points[1]).Value());
  const auto selected = [&](std::size_t used, std::size_t i) { return points[i * (n - 1) / (used - 1)]; };
  {
    const std::size_t used = std::min(n, k_first);
    TColgp_Array1OfPnt array(1, static_cast<int>(used));
    for (std::size_t i = 0; i < used; ++i) array(static_cast<int>(i) + 1) = selected(used, i);
    const GeomAPI_PointsToBSpline fit(array, Approx_Centripetal, used == 3 ? 2 : 3, 8, GeomAbs_C2, 0.1 * tolerance);
    if (fit.IsDone() && deviation(fit.Curve(), points) <= tolerance) return Handle(Geom_Curve)(fit.Curve());
  }
  for (std::size_t used = std::min(n, k_first);; used = std::min(n, 4 * used)) {
    Handle(TColgp_HArray1OfPnt) through = new TColgp_HArray1OfPnt(1, static_cast<int>(used));
    for (std::size_t i = 0; i < used; ++i) through->SetValue(static_cast<int>(i) + 1, selected(used, i));
    GeomAPI_Interpolate interpolate(through, Standard_False, 1e-9 * tolerance);
    interpolate.Perform();
    if (interpolate.IsDone() && (used == n || deviation(interpolate.Curve(), points) <= tolerance))
      return Handle(Geom_Curve)(interpolate.Curve());
    if (used == n) break;
  }
  throw TopologyError("export: no curve through a seam's points");
}

// The median distance between consecutive points of a chain.
double median_step(std::span<const gp_Pnt> points) {
  std::vector<double> steps;
  for (std::size_t i = 1; i < points.size(); ++i) steps.push_back(points[i - 1].Distance(points[i]));
  const auto middle = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
  std::nth_element(steps.begin(), middle, steps.end());
  return *middle;
}

// Each chain's points moved to where its two surfaces meet (onto its one surface at the border),
// approximated by a curve from end vertex to end vertex. A border is only known to within a mesh
// cell, and a seam's points come from vertices that zigzag about it, so the points are smoothed
// along the chain first, each round put back where the surfaces meet.
void Builder::make_edges() {
  const std::size_t count = partition_.chains.size();
  edges_.resize(count);
  std::vector<double> gaps(count, 0.0);
  for (std::size_t c = 0; c < count; ++c) {
    const cad::Chain& chain = partition_.chains[c];
    std::vector<const Surface*> meeting{surface_of(chain.left)};
    if (chain.right >= 0) meeting.push_back(surface_of(chain.right));
    const std::size_t n = chain.vertices.size();
    const TopoDS_Vertex &first = vertices_.at(chain.vertices.front()), &last = vertices_.at(chain.vertices.back());
    std::vector<Eigen::Vector3d> at(n);
    at.front() = vector(BRep_Tool::Pnt(first).XYZ());
    at.back() = vector(BRep_Tool::Pnt(last).XYZ());
    parallel_for(n - 2, [&](std::size_t i) {
      at[i + 1] = meeting_point(meeting, mesh_.positions[chain.vertices[i + 1]].cast<double>(), reach_);
    });
    for (int round = 0; round < 3; ++round) {
      const std::vector<Eigen::Vector3d> before = at;
      parallel_for(n - 2, [&](std::size_t i) {
        at[i + 1] = meeting_point(meeting, 0.25 * (before[i] + 2.0 * before[i + 1] + before[i + 2]), reach_);
      });
    }
    std::vector<gp_Pnt> points(n);
    for (std::size_t i = 0; i < n; ++i) {
      points[i] = point(at[i]);
      if (meeting.size() == 2) gaps[c] = std::max(gaps[c], meeting[0]->distance(at[i]) + meeting[1]->distance(at[i]));
    }
    // Where two surfaces meet, the points are on a curve, and where they pass apart, known to
    // within their gap; along the scan's border they step from mesh cell to mesh cell, and the
    // border is known to within a step. A curve through every point would follow the zigzag.
    const double within = std::max(0.1 * tolerance_, chain.right >= 0 ? gaps[c] : median_step(points));
    const Handle(Geom_Curve) curve = edge_curve(points, within);
    BRepBuilderAPI_MakeEdge edge(curve, first, last, curve->FirstParameter(), curve->LastParameter());
    if (!edge.IsDone())
      throw TopologyError("export: no edge along the seam of surfaces " + std::to_string(chain.left) + " and " +
                          std::to_string(chain.right) + " (OCCT error " + std::to_string(edge.Error()) + ")");
    edges_[c] = edge.Edge();
  }
  out_.summary.max_seam_gap = count > 0 ? *std::max_element(gaps.begin(), gaps.end()) : 0.0;
}

void Builder::make_faces() {
  std::map<std::uint32_t, std::vector<const cad::Loop*>> loops_of;  // by component
  for (const cad::Loop& loop : partition_.loops) loops_of[loop.component].push_back(&loop);
  BRep_Builder builder;
  for (const auto& [component, loops] : loops_of) {
    const std::int32_t label = partition_.components[component].region;
    const bool reversed = side_[static_cast<std::size_t>(label)] < 0.0;
    TopoDS_Face face;
    builder.MakeFace(face, surfaces_[static_cast<std::size_t>(label)], 0.1 * tolerance_);
    for (const cad::Loop* loop : loops) {
      BRepBuilderAPI_MakeWire wire;
      for (const auto& [chain, forward] : loop->chains) {
        wire.Add(forward ? edges_[chain] : TopoDS::Edge(edges_[chain].Reversed()));
        if (!wire.IsDone())
          throw TopologyError("export: the border of region " + std::to_string(model_.surfaces[label].region) +
                              " does not close (OCCT error " + std::to_string(wire.Error()) + ")");
      }
      // Walked with the faces on the left of the mesh's winding; against the surface's normal the
      // face is built with the wire the other way round, and then reversed itself.
      TopoDS_Wire w = wire.Wire();
      if (reversed) w.Reverse();
      builder.Add(face, w);
    }
    ShapeFix_Face fix(face);
    fix.SetPrecision(0.01 * tolerance_);
    fix.SetMaxTolerance(reach_);
    fix.Perform();
    TopoDS_Face fixed = fix.Face();
    BRepLib::SameParameter(fixed, 0.01 * tolerance_, Standard_True);
    if (reversed) fixed.Reverse();
    faces_.push_back(fixed);
    out_.face_regions.push_back(model_.surfaces[static_cast<std::size_t>(label)].region);
  }
}

// The faces share their edges already; sewing only matches them up where closing a periodic face
// split an edge at the surface's parameter seam, which its neighbour still has whole.
void Builder::sew() {
  BRepBuilderAPI_Sewing sewing(0.1 * tolerance_);
  for (const TopoDS_Face& face : faces_) sewing.Add(face);
  sewing.Perform();
  BRep_Builder builder;
  builder.MakeShell(out_.shell);
  for (const TopoDS_Face& face : faces_) builder.Add(out_.shell, sewing.Modified(face));
}

void Builder::summarise() {
  CadSummary& s = out_.summary;
  s.tolerance = tolerance_;
  TopTools_IndexedDataMapOfShapeListOfShape faces_of;
  TopExp::MapShapesAndAncestors(out_.shell, TopAbs_EDGE, TopAbs_FACE, faces_of);
  for (int e = 1; e <= faces_of.Extent(); ++e) {
    const TopoDS_Edge& edge = TopoDS::Edge(faces_of.FindKey(e));
    s.max_edge_tolerance = std::max(s.max_edge_tolerance, BRep_Tool::Tolerance(edge));
    if (BRep_Tool::Degenerated(edge)) continue;
    const TopTools_ListOfShape& around = faces_of(e);
    bool two = false;  // a periodic face's own seam lists that face twice: it is no free edge
    for (const TopoDS_Shape& f : around) two |= !f.IsSame(around.First());
    if (two) ++s.shared_edges;
    else if (!BRep_Tool::IsClosed(edge, TopoDS::Face(around.First()))) ++s.free_edges;
  }
  s.faces = out_.face_regions.size();
  s.valid = BRepCheck_Analyzer(out_.shell).IsValid();
}

void Builder::run() {
  if (model_.region.size() != context_.size())
    throw InputError("export: the surface model has " + std::to_string(model_.region.size()) + " points, the scan " +
                     std::to_string(context_.size()));
  if (model_.surfaces.empty()) throw InputError("export: the surface model has no surfaces");
  tolerance_ = params_.tolerance > 0.0 ? params_.tolerance
               : model_.distance > 0.0 ? model_.distance
                                       : 3.0 * context_.noise().sigma;
  if (!(tolerance_ > 0.0)) tolerance_ = 1e-3 * context_.spacing();
  lay_on_mesh();
  progress(0.4);
  make_surfaces();
  make_vertices();
  make_edges();
  progress(0.7);
  make_faces();
  sew();
  summarise();
  progress(1.0);
}

// OCCT's writers report to stdout, which holds the program's results: only its failures get through.
void quiet_occt() {
  for (const Handle(Message_Printer)& printer : Message::DefaultMessenger()->Printers()) printer->SetTraceLevel(Message_Fail);
}

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace

CadModel build_cad_model(ScanContext& context, const SurfaceModel& model, const CadParams& params) {
  CadModel cad;
  cad.impl().origin = context.shape().origin;
  try {
    Builder(context, model, params, cad.impl()).run();
  } catch (const Standard_Failure& failure) {
    throw TopologyError(std::string("export: OpenCASCADE failed: ") + failure.GetMessageString());
  }
  return cad;
}

void write_cad(const CadModel& cad, const std::filesystem::path& path, const std::string& units) {
  const std::string ext = lower_extension(path);
  const bool step = ext == ".step" || ext == ".stp", iges = ext == ".igs" || ext == ".iges";
  if (!step && !iges) throw InputError::at(path.string(), "", "cannot write: the extension is not .step, .stp, .igs or .iges");
  std::string unit = units;
  std::transform(unit.begin(), unit.end(), unit.begin(), [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  quiet_occt();
  // In the input's frame (a copy moved by the origin, its surfaces' own coordinates translated, not
  // a location the reading CAD system might drop).
  TopoDS_Shape shell = cad.impl().shell;
  if (const Eigen::Vector3d& o = cad.impl().origin; !o.isZero()) {
    gp_Trsf shift;
    shift.SetTranslation(gp_Vec(o.x(), o.y(), o.z()));
    shell = BRepBuilderAPI_Transform(shell, shift, Standard_True).Shape();
  }
  replace_file(path, [&](const std::filesystem::path& temporary) {
    bool written = false;
    if (step) {
      STEPControl_Writer writer;
      Interface_Static::SetCVal("write.step.unit", unit.c_str());
      written = writer.Transfer(shell, STEPControl_AsIs) == IFSelect_RetDone &&
                writer.Write(temporary.c_str()) == IFSelect_RetDone;
    } else {
      IGESControl_Controller::Init();
      IGESControl_Writer writer(unit.c_str(), 1);  // 1: B-rep entities (faces, shells), not bare surfaces
      written = writer.AddShape(shell) && (writer.ComputeModel(), writer.Write(temporary.c_str()));
    }
    if (!written) throw InputError::at(path.string(), "", "cannot write: OpenCASCADE's writer failed");
  });
}

Tessellation tessellate(const CadModel& cad, double deflection, double face_seconds) {
  if (deflection == 0.0) deflection = 0.1 * cad.summary().tolerance;
  if (!(deflection > 0.0)) throw InputError::parameter("tessellate", "deflection", ">= 0", deflection);
  if (!(face_seconds > 0.0)) throw InputError::parameter("tessellate", "face_seconds", "> 0", face_seconds);
  const TopoDS_Shell& shell = cad.impl().shell;
  Tessellation result;
  Shape& out = result.mesh;
  out.origin = cad.impl().origin;  // written in the input's frame like the scan
  std::vector<std::int32_t> region;
  std::size_t face_index = 0;
  // Face by face, each in a child process with a time limit: meshing the whole shell at once did
  // not finish in 30 minutes on a 10M-point scene whose ragged regions gave faces of over a
  // thousand edges.
  for (TopExp_Explorer it(shell, TopAbs_FACE); it.More(); it.Next(), ++face_index) {
    const TopoDS_Face& face = TopoDS::Face(it.Current());
    std::optional<cad::FaceMesh> mesh = cad::mesh_face_within(face, deflection, face_seconds);
    // Seen on a fillet strip next to a corner where three seams meet.
    for (double coarser = 10.0; !mesh && coarser <= 1000.0; coarser *= 10.0)
      mesh = cad::mesh_face_within(face, coarser * deflection, face_seconds);
    if (!mesh) {
      result.unmeshed_regions.push_back(cad.face_regions()[face_index]);
      continue;
    }
    const Handle(Geom_Surface) surface = BRep_Tool::Surface(face);
    const bool reversed = face.Orientation() == TopAbs_REVERSED;
    const auto base = static_cast<std::uint32_t>(out.positions.size());
    for (std::size_t i = 0; i < mesh->nodes.size(); ++i) {
      out.positions.push_back(mesh->nodes[i].cast<float>());
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      if (i < mesh->uv.size()) {
        GeomLProp_SLProps props(surface, mesh->uv[i].x(), mesh->uv[i].y(), 1, 1e-9);
        if (props.IsNormalDefined()) n = vector(props.Normal().XYZ());
      }
      out.normals.push_back((reversed ? -n : n).cast<float>());
      region.push_back(static_cast<std::int32_t>(cad.face_regions()[face_index]));
    }
    for (std::array<int, 3> t : mesh->triangles) {
      if (reversed) std::swap(t[1], t[2]);
      out.triangles.push_back({base + static_cast<std::uint32_t>(t[0]), base + static_cast<std::uint32_t>(t[1]),
                               base + static_cast<std::uint32_t>(t[2])});
    }
  }
  Attribute& column = out.attributes.add(prop::k_region, ScalarType::Int32, region.size());
  for (std::size_t i = 0; i < region.size(); ++i) column.set(i, region[i]);
  return result;
}

}  // namespace scanfit
