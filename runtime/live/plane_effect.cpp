#include "live/plane_effect.h"

#include <glm/geometric.hpp>

namespace stfx {
namespace {

PlaneConfig with_short_form(PlaneConfig plane, double age, double tilt_x, double tilt_y) {
  if (!plane.short_form) return plane;
  plane.origin = {0.0, 0.0, age - tilt_x / 2.0 - tilt_y / 2.0};
  plane.u = {1.0, 0.0, tilt_x};
  plane.v = {0.0, 1.0, tilt_y};
  return plane;
}

}  // namespace

Plane voxel_plane(const PlaneConfig& plane, int width, int height, int capacity) {
  const double w = width;
  const double h = height;
  const glm::dvec3 origin(plane.origin[0] * w - 0.5, plane.origin[1] * h - 0.5, (capacity - 1) - plane.origin[2]);
  const glm::dvec3 u(plane.u[0] * w / w, plane.u[1] * h / w, -plane.u[2] / w);
  const glm::dvec3 v(plane.v[0] * w / h, plane.v[1] * h / h, -plane.v[2] / h);
  return plane_from_axes(origin, u, v);
}

Result<std::unique_ptr<PlaneEffect>> PlaneEffect::create(const PlanesConfig& config, Interpolation interpolation,
                                                         int width, int height, int capacity) {
  auto effect = std::make_unique<PlaneEffect>();
  PlaneEffect& e = *effect;
  e.config_ = config;
  e.width_ = width;
  e.height_ = height;
  e.capacity_ = capacity;
  e.settings_.interpolation = interpolation;
  e.front_ = {config.front.age, config.front.tilt_x, config.front.tilt_y};
  e.back_ = {config.back.age, config.back.tilt_x, config.back.tilt_y};
  e.step_ = config.step;
  e.slices_ = std::max(1, config.slices);
  e.ping_pong_ = config.cycle == PlaneCycle::PingPong;
  e.options_.axes = config.axes;
  e.options_.constrain_t = config.constrain;
  e.options_.mode = SliceMode::Interpolate;
  e.mode_ = config.mode;
  std::size_t keys = 1;
  switch (config.mode) {
    case PlaneMode::Fixed:
    case PlaneMode::Parallel:
      break;
    case PlaneMode::Explicit:
      if (config.planes.empty()) return bad_input("planes.mode explicit needs a list of planes");
      keys = config.planes.size();
      e.slices_ = static_cast<int>(keys);
      break;
    case PlaneMode::Interpolate:
      keys = config.planes.size() + 2;
      break;
  }
  e.keys_.resize(keys);
  e.refresh_keys();
  return effect;
}

double* PlaneEffect::param(const std::string& name) {
  if (name == "front.age") return &front_.age;
  if (name == "front.tilt_x") return &front_.tilt_x;
  if (name == "front.tilt_y") return &front_.tilt_y;
  if (name == "back.age") return &back_.age;
  if (name == "back.tilt_x") return &back_.tilt_x;
  if (name == "back.tilt_y") return &back_.tilt_y;
  if (name == "step") return &step_;
  return nullptr;
}

// The voxel keys from the (possibly animated) parameters: a few planes, no allocation.
void PlaneEffect::refresh_keys() const {
  const PlaneConfig front = with_short_form(config_.front, front_.age, front_.tilt_x, front_.tilt_y);
  const PlaneConfig back = with_short_form(config_.back, back_.age, back_.tilt_x, back_.tilt_y);
  switch (mode_) {
    case PlaneMode::Fixed:
    case PlaneMode::Parallel:
      keys_[0] = voxel_plane(front, width_, height_, capacity_);
      break;
    case PlaneMode::Explicit:
      for (std::size_t k = 0; k < keys_.size(); ++k) {
        const PlaneConfig& p = config_.planes[k];
        keys_[k] = voxel_plane(with_short_form(p, p.age, p.tilt_x, p.tilt_y), width_, height_, capacity_);
      }
      break;
    case PlaneMode::Interpolate:
      keys_.front() = voxel_plane(front, width_, height_, capacity_);
      for (std::size_t k = 0; k < config_.planes.size(); ++k) {
        const PlaneConfig& p = config_.planes[k];
        keys_[k + 1] = voxel_plane(with_short_form(p, p.age, p.tilt_x, p.tilt_y), width_, height_, capacity_);
      }
      keys_.back() = voxel_plane(back, width_, height_, capacity_);
      break;
  }
}

Plane PlaneEffect::current_plane() const {
  refresh_keys();  // a parameter may have been written since the last render
  long long k = 0;
  if (slices_ > 1) {
    if (ping_pong_) {
      const long long period = 2LL * (slices_ - 1);
      k = frame_ % period;
      if (k >= slices_) k = period - k;
    } else {
      k = frame_ % slices_;
    }
  }
  const int slice = static_cast<int>(k);
  switch (mode_) {
    case PlaneMode::Fixed:
      return keys_[0];
    case PlaneMode::Explicit:
      return keys_[static_cast<std::size_t>(slice)];
    case PlaneMode::Parallel: {
      // Toward the past: the normal's t component made non-positive.
      Plane p = keys_[0];
      glm::dvec3 n = p.normal;
      if (n.z > 0.0) n = -n;
      p.origin += static_cast<double>(slice) * step_ * n;
      return p;
    }
    case PlaneMode::Interpolate:
      return slice_plane(keys_, options_, slices_, slice);
  }
  return keys_[0];
}

Result<void> PlaneEffect::render(const RenderContext& ctx, Frame& out) {
  settings_.threads = ctx.threads;
  const Plane plane = current_plane();
  ++frame_;
  return ctx.renderer.resample(plane, settings_, out.planes[0]);
}

}  // namespace stfx
