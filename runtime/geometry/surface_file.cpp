// Reading surface files with toml++ and the checked readers of
// core/toml_reader.h; toml++'s exceptions are caught here and nothing else
// escapes.
#include "geometry/surface_file.h"

#include <algorithm>
#include <filesystem>

#include <toml++/toml.h>

#include "core/atomic_output.h"
#include "core/text_file.h"
#include "core/toml_reader.h"
#include "geometry/expression.h"
#include "geometry/mesh_file.h"
#include "geometry/plane_file.h"
#include "geometry/spline_basis.h"
#include "io/format.h"
#include "io/load.h"
#include "io/map_image.h"

namespace stfx {

namespace {

using namespace toml_reading;  // NOLINT(google-build-using-namespace): this file is a reader of its kind

constexpr int kMaxNetSize = 1024;  // control points along one axis
constexpr int kMaxSlices = 1000000;

Result<glm::dvec3> triple(const Context& ctx, const toml::node& node, const std::string& path) {
  auto array = array_value(ctx, node, path);
  if (!array) return array.error();
  if ((*array)->size() != 3) {
    return error_at(ctx, node.source(), path,
                    "got " + std::to_string((*array)->size()) + " numbers (expected [x, y, t])");
  }
  glm::dvec3 out(0.0);
  for (int a = 0; a < 3; ++a) {
    auto value =
        number_value(ctx, *(*array)->get(static_cast<std::size_t>(a)), path + "[" + std::to_string(a) + "]", Range{});
    if (!value) return value.error();
    out[a] = *value;
  }
  return out;
}

Result<glm::dvec3> required_triple(const TableReader& t, std::string_view key) {
  const toml::node* node = t.node(key);
  if (node == nullptr) return t.error(t.sub(key), "missing (expected " + std::string(key) + " = [x, y, t])");
  return triple(t.context(), *node, t.sub(key));
}

Result<double> required_number(const TableReader& t, std::string_view key, const Range& range) {
  if (!t.has(key)) return t.error(t.sub(key), "missing (expected a number " + describe(range) + ")");
  double value = 0.0;
  STFX_TRY(t.get(key, value, range));
  return value;
}

Result<std::vector<double>> numbers(const TableReader& t, std::string_view key, std::size_t count, const Range& range,
                                    const std::string& what) {
  const toml::node* node = t.node(key);
  auto array = array_value(t.context(), *node, t.sub(key));
  if (!array) return array.error();
  if (count != 0 && (*array)->size() != count) {
    return t.error_at_key(key, "got " + std::to_string((*array)->size()) + " numbers (expected " + what + ")");
  }
  std::vector<double> out;
  out.reserve((*array)->size());
  for (std::size_t k = 0; k < (*array)->size(); ++k) {
    auto value = number_value(t.context(), *(*array)->get(k), t.sub(key) + "[" + std::to_string(k) + "]", range);
    if (!value) return value.error();
    out.push_back(*value);
  }
  return out;
}

// An integer pair [a, b] (or one integer for both, when `both` allows).
Result<std::pair<int, int>> integer_pair(const TableReader& t, std::string_view key, int lo, int hi, bool both) {
  const toml::node* node = t.node(key);
  const std::string path = t.sub(key);
  if (both && (node->is_integer() || node->is_floating_point())) {
    auto value = integer_value(t.context(), *node, path, lo, hi);
    if (!value) return value.error();
    return std::pair{static_cast<int>(*value), static_cast<int>(*value)};
  }
  auto array = array_value(t.context(), *node, path);
  if (!array) return array.error();
  if ((*array)->size() != 2) {
    return t.error_at_key(key, "got " + std::to_string((*array)->size()) + " values (expected [" +
                                   (key == "size" ? std::string("m, n") : std::string("along u, along v")) + "])");
  }
  auto a = integer_value(t.context(), *(*array)->get(0), path + "[0]", lo, hi);
  if (!a) return a.error();
  auto b = integer_value(t.context(), *(*array)->get(1), path + "[1]", lo, hi);
  if (!b) return b.error();
  return std::pair{static_cast<int>(*a), static_cast<int>(*b)};
}

Result<void> read_plane(const TableReader& t, Surface& s) {
  STFX_TRY(t.allow_only({"kind", "origin", "u", "v", "normal"}));
  auto origin = required_triple(t, "origin");
  if (!origin) return origin.error();
  auto u = required_triple(t, "u");
  if (!u) return u.error();
  auto v = required_triple(t, "v");
  if (!v) return v.error();
  if (t.has("normal")) {
    auto normal = required_triple(t, "normal");  // checked; the normal is u x v
    if (!normal) return normal.error();
  }
  s.plane = plane_from_axes(*origin, *u, *v);
  return {};
}

Result<void> read_heightfield(const TableReader& t, Surface& s, MemoryBudget& budget) {
  STFX_TRY(t.allow_only({"kind", "map", "expression", "t_black", "t_white"}));
  HeightfieldSurface& h = s.heightfield;
  if (t.has("map") == t.has("expression")) {
    return t.error(t.path(), "give either map = \"IMAGE\" or expression = \"...\" (exactly one)");
  }
  auto black = required_number(t, "t_black", Range{-kGridLimit, kGridLimit});
  if (!black) return black.error();
  auto white = required_number(t, "t_white", Range{-kGridLimit, kGridLimit});
  if (!white) return white.error();
  h.t_black = *black;
  h.t_white = *white;
  if (t.has("map")) {
    std::string place;
    STFX_TRY(t.get_path_with_place("map", h.map_path, place));
    STFX_TRY(check_input_file(h.map_path, place));
    auto map = load_map_image(h.map_path, budget);
    if (!map) return bad_input(place + ": " + map.error().message);
    h.map = std::make_shared<const GreyMap>(std::move(*map));
    return {};
  }
  STFX_TRY(t.get("expression", h.expression));
  ExpressionError problem;
  auto compiled = compile_expression(h.expression, problem);
  if (!compiled) {
    // The column of the character at fault, for a one-line basic string.
    toml::source_region where = t.node("expression")->source();
    if (where.begin.line == where.end.line) {
      const auto at = std::min<std::size_t>(static_cast<std::size_t>(problem.position), h.expression.size());
      where.begin.column += static_cast<toml::source_index>(1 + at);  // past the quote; an end: the closing quote
    }
    return error_at(t.context(), where, t.sub("expression"), problem.problem + " (in " + in_quotes(h.expression) + ")");
  }
  h.function = *compiled;
  return {};
}

// An object surface's map (surface.h, ObjectEdgeSource): per pixel the
// first or last frame of the mask >= 128, plus the offset, or `outside`.
Result<void> object_edge_map(const ObjectEdgeSource& o, MemoryBudget& budget, HeightfieldSurface& h) {
  auto reader = open_reader(o.mask_path, {});
  if (!reader) return reader.error();
  auto clip = load_clip(**reader, o.mask_path, FrameRange{}, budget);
  if (!clip) return clip.error();
  const VolumeView view = clip->components.front().view();
  const std::size_t pixels = static_cast<std::size_t>(view.width) * view.height;
  std::vector<int> first(pixels, -1);
  std::vector<int> last(pixels, -1);
  int span_first = -1;
  int span_last = -1;
  for (int t = 0; t < view.depth; ++t) {
    for (int y = 0; y < view.height; ++y) {
      for (int x = 0; x < view.width; ++x) {
        if (view.frames[t][view.voxel_offset(x, y)] < 128) continue;
        const std::size_t p = static_cast<std::size_t>(y) * view.width + x;
        if (first[p] < 0) first[p] = t;
        last[p] = t;
        if (span_first < 0) span_first = t;
        span_last = t;
      }
    }
  }
  if (span_first < 0) return bad_input("the mask is empty: no object to take an edge from");
  const bool leading = o.edge == ObjectEdge::Leading;
  const double outside = o.outside.value_or(leading ? span_first : span_last);
  std::vector<double> frames(pixels);
  double lo = outside;
  double hi = outside;
  for (std::size_t p = 0; p < pixels; ++p) {
    frames[p] = first[p] < 0 ? outside : (leading ? first[p] : last[p]) + o.offset;
    lo = std::min(lo, frames[p]);
    hi = std::max(hi, frames[p]);
  }
  auto map = std::make_shared<GreyMap>();
  map->width = view.width;
  map->height = view.height;
  map->values.resize(pixels);
  const double range = hi > lo ? hi - lo : 1.0;
  for (std::size_t p = 0; p < pixels; ++p) map->values[p] = static_cast<float>((frames[p] - lo) / range);
  h.map = std::move(map);
  h.t_black = lo;
  h.t_white = lo + range;
  return {};
}

Result<void> read_object(const TableReader& t, Surface& s, MemoryBudget& budget) {
  STFX_TRY(t.allow_only({"kind", "mask", "edge", "outside", "offset"}));
  HeightfieldSurface& h = s.heightfield;
  ObjectEdgeSource& o = h.object;
  if (!t.has("mask")) {
    return t.error(t.sub("mask"), "missing (expected mask = \"MASK\": an object's mask, as stfx segment writes)");
  }
  std::string place;
  STFX_TRY(t.get_path_with_place("mask", o.mask_path, place));
  STFX_TRY(check_input_file(o.mask_path, place));
  if (t.has("edge")) STFX_TRY(t.get_enum("edge", o.edge, kObjectEdges));
  if (t.has("outside")) {
    double outside = 0;
    STFX_TRY(t.get("outside", outside, Range{-kGridLimit, kGridLimit}));
    o.outside = outside;
  }
  if (t.has("offset")) STFX_TRY(t.get("offset", o.offset, Range{-kGridLimit, kGridLimit}));
  if (auto made = object_edge_map(o, budget, h); !made) return bad_input(place + ": " + made.error().message);
  s.kind = SurfaceKind::Heightfield;
  return {};
}

Result<void> read_quadric(const TableReader& t, Surface& s) {
  STFX_TRY(t.allow_only({"kind", "coefficients", "value", "root", "space"}));
  QuadricSurface& q = s.quadric;
  if (!t.has("coefficients")) {
    return t.error(t.sub("coefficients"), "missing (expected coefficients = [a0, ..., a9], vtkQuadric's order)");
  }
  auto a = numbers(t, "coefficients", 10, Range{},
                   "10: a0 x^2 + a1 y^2 + a2 t^2 + a3 xy + a4 yt + a5 xt + a6 x + a7 y + a8 t + a9");
  if (!a) return a.error();
  std::copy(a->begin(), a->end(), q.coefficients.begin());
  if ((*a)[2] == 0.0 && (*a)[4] == 0.0 && (*a)[5] == 0.0 && (*a)[8] == 0.0) {
    return t.error_at_key("coefficients", "F does not depend on t (expected a2, a4, a5 or a8 not 0)");
  }
  STFX_TRY(t.get("value", q.value, Range{}));
  STFX_TRY(t.get_enum("root", q.root, kQuadricRoots));
  STFX_TRY(t.get_enum("space", q.space, kQuadricSpaces));
  return {};
}

// A knot vector of `count` + `degree` + 1 non-decreasing numbers whose domain
// [knots[degree], knots[count]] is not empty, rescaled to [0, 1].
Result<std::vector<double>> read_knots(const TableReader& t, std::string_view key, int count, int degree) {
  const std::size_t expected = static_cast<std::size_t>(count) + static_cast<std::size_t>(degree) + 1;
  auto knots = numbers(t, key, expected, Range{}, std::to_string(expected) + ": control points + degree + 1");
  if (!knots) return knots.error();
  for (std::size_t k = 1; k < knots->size(); ++k) {
    if ((*knots)[k] < (*knots)[k - 1]) {
      return t.error_at_key(
          key, "knot " + std::to_string(k) + " is less than the one before (expected non-decreasing knots)");
    }
  }
  const double lo = (*knots)[static_cast<std::size_t>(degree)];
  const double hi = (*knots)[static_cast<std::size_t>(count)];
  if (!(hi > lo))
    return t.error_at_key(key, "the knots leave the surface no domain (expected knot[degree] < knot[count])");
  for (double& k : *knots) k = (k - lo) / (hi - lo);
  return knots;
}

Result<void> read_spline(const TableReader& t, Surface& s) {
  const bool nurbs = s.kind == SurfaceKind::Nurbs;
  if (nurbs) {
    STFX_TRY(t.allow_only({"kind", "size", "points", "degree", "weights", "knots_u", "knots_v"}));
  } else {
    STFX_TRY(t.allow_only({"kind", "size", "points"}));
  }
  SplineSurface& sp = s.spline;
  if (!t.has("size")) return t.error(t.sub("size"), "missing (expected size = [m, n], control points along u and v)");
  const int most = nurbs ? kMaxNetSize : spline::kMaxDegree + 1;
  auto size = integer_pair(t, "size", 2, most, false);
  if (!size) return size.error();
  sp.columns = size->first;
  sp.rows = size->second;
  if (!t.has("points")) return t.error(t.sub("points"), "missing (expected points = [[x, y, t], ...], m x n of them)");
  auto points = t.array("points");
  if (!points) return points.error();
  const std::size_t count = static_cast<std::size_t>(sp.columns) * static_cast<std::size_t>(sp.rows);
  if ((*points)->size() != count) {
    return t.error_at_key("points", "got " + std::to_string((*points)->size()) +
                                        " points (expected m x n = " + std::to_string(count) + ", row by row)");
  }
  sp.points.reserve(count);
  for (std::size_t k = 0; k < count; ++k) {
    auto p = triple(t.context(), *(*points)->get(k), t.sub("points") + "[" + std::to_string(k) + "]");
    if (!p) return p.error();
    sp.points.push_back(*p);
  }
  sp.degree_u = sp.columns - 1;
  sp.degree_v = sp.rows - 1;
  if (nurbs) {
    sp.degree_u = std::min(3, sp.columns - 1);
    sp.degree_v = std::min(3, sp.rows - 1);
    if (t.has("degree")) {
      auto degree = integer_pair(t, "degree", 1, spline::kMaxDegree, true);
      if (!degree) return degree.error();
      if (degree->first > sp.columns - 1 || degree->second > sp.rows - 1) {
        return t.error_at_key("degree", "a degree must be less than its control points (" + std::to_string(sp.columns) +
                                            " x " + std::to_string(sp.rows) + ")");
      }
      sp.degree_u = degree->first;
      sp.degree_v = degree->second;
    }
    if (t.has("weights")) {
      auto weights =
          numbers(t, "weights", count, Range{0.0, kInf, true}, std::to_string(count) + ", one per point, > 0");
      if (!weights) return weights.error();
      sp.weights = std::move(*weights);
    }
  }
  sp.knots_u = clamped_uniform_knots(sp.columns, sp.degree_u);
  sp.knots_v = clamped_uniform_knots(sp.rows, sp.degree_v);
  if (nurbs && t.has("knots_u")) {
    auto knots = read_knots(t, "knots_u", sp.columns, sp.degree_u);
    if (!knots) return knots.error();
    sp.knots_u = std::move(*knots);
  }
  if (nurbs && t.has("knots_v")) {
    auto knots = read_knots(t, "knots_v", sp.rows, sp.degree_v);
    if (!knots) return knots.error();
    sp.knots_v = std::move(*knots);
  }
  return {};
}

Result<void> read_mesh(const TableReader& t, Surface& s) {
  STFX_TRY(t.allow_only({"kind", "file"}));
  if (!t.has("file")) return t.error(t.sub("file"), "missing (expected file = \"MESH.obj\" or .ply)");
  std::string path;
  std::string place;
  STFX_TRY(t.get_path_with_place("file", path, place));
  STFX_TRY(check_input_file(path, place));
  auto mesh = read_mesh_file(path);
  if (!mesh) return bad_input(place + ": " + mesh.error().message);
  s.mesh = std::move(*mesh);
  return {};
}

Result<Surface> read_surface(const TableReader& t, MemoryBudget& budget) {
  if (!t.has("kind")) {
    return t.error(t.sub("kind"),
                   "missing (expected kind = one of plane, heightfield, quadric, bezier, nurbs, mesh or object)");
  }
  Surface s;
  std::string kind;
  if (t.get("kind", kind) && kind == "object") {
    STFX_TRY(read_object(t, s, budget));
    return s;
  }
  STFX_TRY(t.get_enum("kind", s.kind, kSurfaceKinds));
  switch (s.kind) {
    case SurfaceKind::Plane:
      STFX_TRY(read_plane(t, s));
      break;
    case SurfaceKind::Heightfield:
      STFX_TRY(read_heightfield(t, s, budget));
      break;
    case SurfaceKind::Quadric:
      STFX_TRY(read_quadric(t, s));
      break;
    case SurfaceKind::Bezier:
    case SurfaceKind::Nurbs:
      STFX_TRY(read_spline(t, s));
      break;
    case SurfaceKind::Mesh:
      STFX_TRY(read_mesh(t, s));
      break;
  }
  return s;
}

Result<SurfaceFile> read_document(const Context& ctx, const toml::table& document, MemoryBudget& budget) {
  const TableReader top(ctx, document, "");
  STFX_TRY(top.allow_only({"slices", "between", "surface"}));
  SurfaceFile file;
  if (top.has("slices")) {
    int slices = 0;
    STFX_TRY(top.get("slices", slices, 1, kMaxSlices));
    file.slices = slices;
  }
  STFX_TRY(top.get_enum("between", file.between, kBetweens));
  const toml::node* node = document.get("surface");
  if (node == nullptr) return top.error("surface", "no surfaces (expected [[surface]] tables)");
  const toml::array* array = node->as_array();
  if (array == nullptr || array->empty() || !array->is_array_of_tables()) {
    return error_at(ctx, node->source(), "surface", "got " + type_name(*node) + " (expected [[surface]] tables)");
  }
  for (std::size_t k = 0; k < array->size(); ++k) {
    const TableReader t(ctx, *array->get(k)->as_table(), "surface[" + std::to_string(k) + "]");
    auto surface = read_surface(t, budget);
    if (!surface) return surface.error();
    file.surfaces.push_back(std::move(*surface));
  }
  if (file.between == Between::Warp && file.surfaces.size() < 2) {
    return top.error("surface", "between = \"warp\" needs a front and a back surface (got one)");
  }
  if (file.between == Between::Parallel && file.surfaces.size() == 1 && !file.slices) {
    return top.error("slices", "missing (between = \"parallel\" with one surface needs the number of slices)");
  }
  return file;
}

std::string vec(const glm::dvec3& p) {
  return "[" + stfx::format_number(p.x) + ", " + stfx::format_number(p.y) + ", " + stfx::format_number(p.z) + "]";
}

std::string list(const std::vector<double>& values) {
  std::string out = "[";
  for (std::size_t k = 0; k < values.size(); ++k) out += (k ? ", " : "") + stfx::format_number(values[k]);
  return out + "]";
}

std::string absolute(const std::string& path) {
  std::error_code ec;
  const auto full = std::filesystem::absolute(path, ec);
  return ec ? path : full.lexically_normal().string();
}

void format_surface(const Surface& s, std::string& out) {
  if (const ObjectEdgeSource& o = s.heightfield.object; s.kind == SurfaceKind::Heightfield && !o.mask_path.empty()) {
    out += "\n[[surface]]\nkind = \"object\"\nmask = " + in_quotes(absolute(o.mask_path)) +
           "\nedge = " + in_quotes(std::string(name_of<ObjectEdge>(kObjectEdges, o.edge))) + "\n";
    if (o.outside) out += "outside = " + stfx::format_number(*o.outside) + "\n";
    out += "offset = " + stfx::format_number(o.offset) + "\n";
    return;
  }
  out += "\n[[surface]]\nkind = " + in_quotes(std::string(name_of<decltype(s.kind)>(kSurfaceKinds, s.kind))) + "\n";
  switch (s.kind) {
    case SurfaceKind::Plane:
      out += "origin = " + vec(s.plane.origin) + "\nu = " + vec(s.plane.u) + "\nv = " + vec(s.plane.v) + "\n";
      return;
    case SurfaceKind::Heightfield: {
      const HeightfieldSurface& h = s.heightfield;
      if (h.map) {
        out += "map = " + in_quotes(absolute(h.map_path)) + "\n";
      } else {
        out += "expression = " + in_quotes(h.expression) + "\n";
      }
      out += "t_black = " + stfx::format_number(h.t_black) + "\nt_white = " + stfx::format_number(h.t_white) + "\n";
      return;
    }
    case SurfaceKind::Quadric: {
      const QuadricSurface& q = s.quadric;
      out += "coefficients = " + list({q.coefficients.begin(), q.coefficients.end()}) + "\n";
      out += "value = " + stfx::format_number(q.value) +
             "\nroot = " + in_quotes(std::string(name_of<decltype(q.root)>(kQuadricRoots, q.root))) +
             "\nspace = " + in_quotes(std::string(name_of<decltype(q.space)>(kQuadricSpaces, q.space))) + "\n";
      return;
    }
    case SurfaceKind::Bezier:
    case SurfaceKind::Nurbs: {
      const SplineSurface& sp = s.spline;
      out += "size = [" + std::to_string(sp.columns) + ", " + std::to_string(sp.rows) + "]\n";
      if (s.kind == SurfaceKind::Nurbs) {
        out += "degree = [" + std::to_string(sp.degree_u) + ", " + std::to_string(sp.degree_v) + "]\n";
        out += "knots_u = " + list(sp.knots_u) + "\nknots_v = " + list(sp.knots_v) + "\n";
        if (!sp.weights.empty()) out += "weights = " + list(sp.weights) + "\n";
      }
      out += "points = [\n";
      for (const glm::dvec3& p : sp.points) out += "  " + vec(p) + ",\n";
      out += "]\n";
      return;
    }
    case SurfaceKind::Mesh:
      out += "file = " + in_quotes(absolute(s.mesh.path)) + "\n";
      return;
  }
}

}  // namespace

Result<SurfaceFile> parse_surface_file(std::string_view text, const std::string& name, MemoryBudget& budget) {
  Context ctx;
  ctx.file = name;
  ctx.dir = std::filesystem::path(name).parent_path().string();
  try {
    auto document = parse_document(ctx, text);
    if (!document) return document.error();
    return read_document(ctx, *document, budget);
  } catch (const std::bad_alloc&) {
    return internal_error(name + ": out of memory while reading the surface file");
  } catch (const std::exception& e) {
    return internal_error(name + ": " + e.what());
  }
}

Result<SurfaceFile> read_surface_file(const std::string& path, MemoryBudget& budget) {
  auto text = read_text_file(path, kMaxSurfaceFileBytes, "surface file (.toml)");
  if (!text) return text.error();
  return parse_surface_file(*text, path, budget);
}

std::string format_surface_file(const SurfaceFile& file) {
  std::string out = "# stfx surface file (docs/formats.md)\n";
  if (file.slices) out += "slices = " + std::to_string(*file.slices) + "\n";
  out += "between = " + in_quotes(std::string(name_of<decltype(file.between)>(kBetweens, file.between))) + "\n";
  for (const Surface& s : file.surfaces) format_surface(s, out);
  return out;
}

Result<void> write_surface_file(const std::string& path, const SurfaceFile& file, bool force) {
  return write_text_atomically(path, format_surface_file(file), force, "surface file");
}

}  // namespace stfx
