// Sampling surfaces of any shape (docs/formats.md, "Surfaces"): a surface maps
// (u, v) in [0, 1]^2 to a point (x, y, t) in voxel index space, the space of
// planes. Output pixel (i, j) of a W x H frame samples S((i + 0.5) / W,
// (j + 0.5) / H) with the planes' interpolation, border and background
// rules. Kinds:
//   plane        S = O + u X U + v Y V (X, Y the volume's frame size: every
//                plane file keeps its meaning at the frame's own size)
//   heightfield  S = (u X - 0.5, v Y - 0.5, t_black + (t_white - t_black) m(u, v)),
//                m a map image in [0, 1] (bilinear at its own pixel centres)
//                or an expression in u and v
//   quadric      vtkQuadric's F(x, y, t) = a0 x^2 + a1 y^2 + a2 t^2 + a3 xy +
//                a4 yt + a5 xt + a6 x + a7 y + a8 t + a9 = value over the
//                heightfield's x, y, solved for t (the low or high root); no
//                real root: background
//   bezier/nurbs the (rational) tensor-product B-spline of an m x n control
//                net, u across x, v down y
//   mesh         triangles with a (u, v) per vertex, interpolated inside the
//                one that covers (u, v); outside every triangle: background
// A surface has no point where it says so (a quadric without a root, a mesh
// outside its triangles): those pixels get the background value.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "core/enum_names.h"
#include "geometry/plane.h"
#include "stv/grey_map.h"

namespace stfx {

// The volume a surface is evaluated for: heightfields and quadrics span its
// frame, planes scale with it, a quadric in unit space maps it to [-1, 1]^3.
struct VolumeExtent {
  int width = 0;
  int height = 0;
  int depth = 0;
};

// A function of (u, v): a heightfield's expression (geometry/expression.h
// compiles the text). Evaluated from several threads at once.
class ScalarField {
 public:
  virtual ~ScalarField() = default;
  [[nodiscard]] virtual double at(double u, double v) const = 0;
};

// A surface defined by a segmented object (thesis 3.2.4; surface files'
// kind = "object"): per pixel, the frame where the object's mask first
// covers it (leading edge) or last does (trailing), plus `offset`; where it
// never does, `outside` (default: the mask's first or last frame). It is
// read into a heightfield whose map holds those frames.
enum class ObjectEdge { Leading, Trailing };
inline constexpr std::array<EnumName<ObjectEdge>, 2> kObjectEdges{
    {{ObjectEdge::Leading, "leading"}, {ObjectEdge::Trailing, "trailing"}}};

struct ObjectEdgeSource {
  std::string mask_path;  // empty: not an object surface
  ObjectEdge edge = ObjectEdge::Leading;
  std::optional<double> outside;
  double offset = 0.0;
};

struct HeightfieldSurface {
  std::shared_ptr<const GreyMap> map;           // the map image, or
  std::shared_ptr<const ScalarField> function;  // the expression
  std::string map_path;                         // as the file names them (for saving)
  std::string expression;
  double t_black = 0.0;
  double t_white = 0.0;
  ObjectEdgeSource object;  // set when the map was made from an object's mask
};

enum class QuadricRoot { Low, High };
inline constexpr std::array<EnumName<QuadricRoot>, 2> kQuadricRoots{
    {{QuadricRoot::Low, "low"}, {QuadricRoot::High, "high"}}};
// Voxel: x, y, t as voxel indices. Unit: the volume's voxel centres mapped to
// [-1, 1] on each axis (vtkSampleFunction's default model bounds, the
// lattice the thesis's Code Sample 1 samples its quadric on).
enum class QuadricSpace { Voxel, Unit };
inline constexpr std::array<EnumName<QuadricSpace>, 2> kQuadricSpaces{
    {{QuadricSpace::Voxel, "voxel"}, {QuadricSpace::Unit, "unit"}}};

struct QuadricSurface {
  std::array<double, 10> coefficients{};
  double value = 0.0;  // the level F takes on the surface
  QuadricRoot root = QuadricRoot::Low;
  QuadricSpace space = QuadricSpace::Voxel;
};

// A bezier is the spline with degrees columns - 1, rows - 1 and no inner knots.
struct SplineSurface {
  int columns = 0;  // m, along u
  int rows = 0;     // n, along v
  int degree_u = 3;
  int degree_v = 3;
  std::vector<glm::dvec3> points;  // rows x columns, v outer, u inner
  std::vector<double> weights;     // empty: all 1 (not rational)
  std::vector<double> knots_u;     // columns + degree_u + 1, non-decreasing
  std::vector<double> knots_v;     // rows + degree_v + 1
};

struct MeshSurface {
  std::vector<glm::dvec3> positions;  // (x, y, t) per vertex
  std::vector<glm::dvec2> uvs;        // (u, v) per vertex
  std::vector<std::array<int, 3>> triangles;
  std::string path;  // as the file names it (for saving)
};

enum class SurfaceKind { Plane, Heightfield, Quadric, Bezier, Nurbs, Mesh };
inline constexpr std::array<EnumName<SurfaceKind>, 6> kSurfaceKinds{{{SurfaceKind::Plane, "plane"},
                                                                     {SurfaceKind::Heightfield, "heightfield"},
                                                                     {SurfaceKind::Quadric, "quadric"},
                                                                     {SurfaceKind::Bezier, "bezier"},
                                                                     {SurfaceKind::Nurbs, "nurbs"},
                                                                     {SurfaceKind::Mesh, "mesh"}}};

// One surface; only the member of its kind is used (bezier and nurbs share
// `spline`).
struct Surface {
  SurfaceKind kind = SurfaceKind::Plane;
  Plane plane;
  HeightfieldSurface heightfield;
  QuadricSurface quadric;
  SplineSurface spline;
  MeshSurface mesh;
};

Surface surface_of_plane(const Plane& plane);

// The clamped uniform knot vector of `count` control points of `degree`:
// degree + 1 zeros, count - degree - 1 evenly spaced inner knots, degree + 1 ones.
std::vector<double> clamped_uniform_knots(int count, int degree);

// S(u, v), or nothing where the surface has no point. Meshes search every
// triangle here (prepare_surface() rasterises them once for a whole grid).
std::optional<glm::dvec3> evaluate(const Surface& surface, const VolumeExtent& extent, double u, double v);

// The t of a quadric at (x, y) in voxel coordinates, or nothing.
std::optional<double> quadric_t(const QuadricSurface& quadric, const VolumeExtent& extent, double x, double y);

}  // namespace stfx
