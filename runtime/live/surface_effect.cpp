#include "live/surface_effect.h"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace stfx {

namespace {

// The numbers of a surface that tracks and presence may change (the rest,
// knots, degrees, maps and meshes, stay as read).
template <class Visit>
void for_each_number(Surface& s, Visit visit) {
  switch (s.kind) {
    case SurfaceKind::Plane:
      for (glm::dvec3* p : {&s.plane.origin, &s.plane.u, &s.plane.v}) {
        visit(p->x), visit(p->y), visit(p->z);
      }
      return;
    case SurfaceKind::Heightfield:
      visit(s.heightfield.t_black);
      visit(s.heightfield.t_white);
      return;
    case SurfaceKind::Quadric:
      for (double& a : s.quadric.coefficients) visit(a);
      visit(s.quadric.value);
      return;
    case SurfaceKind::Bezier:
    case SurfaceKind::Nurbs:
      for (glm::dvec3& p : s.spline.points) visit(p.x), visit(p.y), visit(p.z);
      return;
    case SurfaceKind::Mesh:
      return;
  }
}

// The numbers for_each_number() visits, from one surface into another of the
// same shape (no allocation: the sizes are equal).
void copy_numbers(const Surface& from, Surface& to) {
  switch (from.kind) {
    case SurfaceKind::Plane:
      to.plane.origin = from.plane.origin;
      to.plane.u = from.plane.u;
      to.plane.v = from.plane.v;
      return;
    case SurfaceKind::Heightfield:
      to.heightfield.t_black = from.heightfield.t_black;
      to.heightfield.t_white = from.heightfield.t_white;
      return;
    case SurfaceKind::Quadric:
      to.quadric.coefficients = from.quadric.coefficients;
      to.quadric.value = from.quadric.value;
      return;
    case SurfaceKind::Bezier:
    case SurfaceKind::Nurbs:
      std::copy(from.spline.points.begin(), from.spline.points.end(), to.spline.points.begin());
      return;
    case SurfaceKind::Mesh:
      return;
  }
}

// "surface[3]" -> 3 and the rest after it; false when the text is not so.
bool indexed(std::string_view& text, std::string_view prefix, std::size_t& index) {
  if (text.substr(0, prefix.size()) != prefix || text.size() <= prefix.size() || text[prefix.size()] != '[') {
    return false;
  }
  const char* first = text.data() + prefix.size() + 1;
  const char* last = text.data() + text.size();
  const auto [end, ec] = std::from_chars(first, last, index);
  if (ec != std::errc() || end == last || *end != ']') return false;
  text.remove_prefix(static_cast<std::size_t>(end + 1 - text.data()));
  return true;
}

double* axis(glm::dvec3& p, std::string_view name) {
  if (name == ".x") return &p.x;
  if (name == ".y") return &p.y;
  if (name == ".age") return &p.z;
  return nullptr;
}

}  // namespace

Result<std::unique_ptr<SurfaceEffect>> SurfaceEffect::create(const SurfaceEffectConfig& config, SurfaceFile file,
                                                             Interpolation interpolation, int width, int height,
                                                             int capacity) {
  if (file.surfaces.empty()) return bad_input(config.file + ": no surfaces");
  auto e = std::make_unique<SurfaceEffect>();
  e->config_ = config;
  e->width_ = width;
  e->height_ = height;
  e->capacity_ = capacity;
  e->settings_.interpolation = interpolation;
  e->animated_ = file.surfaces;
  // The file's frame: its x, y are that frame's voxels, mapped to the
  // buffer's; its third coordinate, the age, to the ring's t.
  const int file_w = config.size[0] > 0 ? config.size[0] : width;
  const int file_h = config.size[1] > 0 ? config.size[1] : height;
  const double sx = static_cast<double>(width) / file_w;
  const double sy = static_cast<double>(height) / file_h;
  e->map_.scale = glm::dvec3(sx, sy, -1.0);
  e->map_.shift = glm::dvec3(0.5 * sx - 0.5, 0.5 * sy - 0.5, capacity - 1.0);
  auto path =
      SurfacePath::create(std::move(file.surfaces), file.between, file.slices.value_or(0), {file_w, file_h, capacity});
  if (!path) return bad_input(config.file + ": " + path.error().message);
  e->path_ = std::move(*path);
  for (const Surface& s : e->animated_) {
    const bool spline = s.kind == SurfaceKind::Bezier || s.kind == SurfaceKind::Nurbs;
    e->offset_.emplace_back(spline ? s.spline.points.size() : 0, 0.0);
  }
  e->grid_.allocate(width, height);
  // Sized once: apply() compares every number with the last frame's.
  e->apply();
  e->scratch_signature_ = e->signature_;
  return e;
}

void SurfaceEffect::reset() {
  frame_ = 0;
  filled_slice_ = -1;
  for (auto& offsets : offset_) std::fill(offsets.begin(), offsets.end(), 0.0);
}

double* SurfaceEffect::param(const std::string& name) {
  if (name == "depth") return &config_.depth;
  if (name == "radius") return &config_.radius;
  if (name == "attack") return &config_.attack;
  if (name == "relax") return &config_.relax;
  std::string_view rest = name;
  std::size_t key = 0;
  if (!indexed(rest, "surface", key) || key >= animated_.size()) return nullptr;
  Surface& s = animated_[key];
  std::size_t n = 0;
  switch (s.kind) {
    case SurfaceKind::Plane:
      for (const auto& [field, p] :
           {std::pair{std::string_view(".origin"), &s.plane.origin}, std::pair{std::string_view(".u"), &s.plane.u},
            std::pair{std::string_view(".v"), &s.plane.v}}) {
        if (rest.substr(0, field.size()) == field) return axis(*p, rest.substr(field.size()));
      }
      return nullptr;
    case SurfaceKind::Heightfield:
      if (rest == ".t_black") return &s.heightfield.t_black;
      if (rest == ".t_white") return &s.heightfield.t_white;
      return nullptr;
    case SurfaceKind::Quadric:
      if (rest == ".value") return &s.quadric.value;
      rest.remove_prefix(rest.empty() ? 0 : 1);
      if (indexed(rest, "coefficients", n) && rest.empty() && n < 10) return &s.quadric.coefficients[n];
      return nullptr;
    case SurfaceKind::Bezier:
    case SurfaceKind::Nurbs:
      rest.remove_prefix(rest.empty() ? 0 : 1);
      if (indexed(rest, "points", n) && n < s.spline.points.size()) return axis(s.spline.points[n], rest);
      return nullptr;
    case SurfaceKind::Mesh:
      return nullptr;
  }
  return nullptr;
}

void SurfaceEffect::step_presence(const PresenceSnapshot& presence, double dt) {
  const double sink = config_.attack > 0.0 ? 1.0 - std::exp(-dt / config_.attack) : 1.0;
  const double heal = 1.0 - std::exp(-dt / std::max(config_.relax, 1e-6));
  const double reach = config_.radius * width_;
  for (std::size_t k = 0; k < animated_.size(); ++k) {
    std::vector<double>& offsets = offset_[k];
    for (std::size_t n = 0; n < offsets.size(); ++n) {
      const glm::dvec3& p = animated_[k].spline.points[n];
      double strongest = 0.0;
      for (std::size_t v = 0; v < presence.count && reach > 0.0; ++v) {
        const Visitor& visitor = presence.visitors[v];
        // The control point's place in the frame, in pixels (x, y are voxels).
        const double r = std::hypot(p.x + 0.5 - static_cast<double>(visitor.x) * width_,
                                    p.y + 0.5 - static_cast<double>(visitor.y) * height_) /
                         reach;
        strongest = std::max(strongest, static_cast<double>(visitor.weight) * falloff_weight(config_.falloff, r));
      }
      const double target = config_.depth * strongest;
      double& o = offsets[n];
      o += (target - o) * (target > o ? sink : heal);
      if (std::abs(o) < 1e-6) o = 0.0;  // healed: exactly the surface again
    }
  }
}

bool SurfaceEffect::apply() {
  std::vector<Surface>& keys = path_.mutable_keys();
  scratch_signature_.clear();  // its capacity is the signature's: no allocation
  for (std::size_t k = 0; k < keys.size(); ++k) {
    Surface& into = keys[k];
    copy_numbers(animated_[k], into);
    for (std::size_t n = 0; n < offset_[k].size(); ++n) into.spline.points[n].z += offset_[k][n];
    for_each_number(into, [&](double& value) { scratch_signature_.push_back(value); });
  }
  const bool changed = scratch_signature_ != signature_;
  std::swap(scratch_signature_, signature_);
  return changed;
}

int SurfaceEffect::current_slice() const {
  const int slices = path_.slices();
  if (slices <= 1) return 0;
  if (config_.cycle == PlaneCycle::PingPong) {
    const long long period = 2LL * (slices - 1);
    long long k = frame_ % period;
    if (k >= slices) k = period - k;
    return static_cast<int>(k);
  }
  return static_cast<int>(frame_ % slices);
}

Result<void> SurfaceEffect::render(const RenderContext& ctx, Frame& out) {
  if (config_.presence) step_presence(ctx.presence, ctx.dt);
  const bool changed = apply();
  const int slice = current_slice();
  if (changed || slice != filled_slice_) {
    SurfacePath::FillOptions options;
    options.map = map_;
    options.detect_plane = true;
    options.threads = ctx.threads;
    auto plane = path_.fill(slice, options, grid_);
    if (!plane) return plane.error();
    plane_ = *plane;
    filled_slice_ = slice;
    ++refills_;
  }
  ++frame_;
  settings_.threads = ctx.threads;
  if (plane_) return ctx.renderer.resample(*plane_, settings_, out.planes[0]);
  return ctx.renderer.resample_points(grid_, settings_, out.planes[0]);
}

std::optional<glm::dvec3> SurfaceEffect::point(double u, double v) const {
  return path_.point(current_slice(), u, v);
}

double SurfaceEffect::offset(std::size_t key, std::size_t point) const {
  return key < offset_.size() && point < offset_[key].size() ? offset_[key][point] : 0.0;
}

}  // namespace stfx
