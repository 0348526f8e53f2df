#include "preview_seeds.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace stfx::cli {

std::optional<int> frame_shown(const Surface& surface, int depth) {
  if (surface.kind != SurfaceKind::Plane) return std::nullopt;
  const Plane& p = surface.plane;
  // Output pixel (i, j) samples origin + (i + 0.5) u + (j + 0.5) v: the
  // frame's pixel (i, j) at t when u, v are the frame's axes and the origin
  // is its corner.
  if (p.u != glm::dvec3(1, 0, 0) || p.v != glm::dvec3(0, 1, 0)) return std::nullopt;
  if (p.origin.x != -0.5 || p.origin.y != -0.5) return std::nullopt;
  const double t = p.origin.z;
  if (!(t >= 0.0 && t < depth) || t != std::floor(t)) return std::nullopt;
  return static_cast<int>(t);
}

bool SeedPicker::press(double x, double y, bool exclude, std::optional<int> frame) {
  if (!frame) return false;
  dragging_ = true;
  exclude_ = exclude;
  frame_ = *frame;
  x0_ = x1_ = x;
  y0_ = y1_ = y;
  return true;
}

bool SeedPicker::drag(double x, double y) {
  if (!dragging_) return false;
  x1_ = x;
  y1_ = y;
  return true;
}

Seed SeedPicker::box_of_drag() const {
  auto pixel = [](double v, int size) { return std::clamp(static_cast<int>(std::floor(v)), 0, size - 1); };
  const int xa = pixel(std::min(x0_, x1_), width_);
  const int xb = pixel(std::max(x0_, x1_), width_);
  const int ya = pixel(std::min(y0_, y1_), height_);
  const int yb = pixel(std::max(y0_, y1_), height_);
  Seed seed;
  seed.kind = Seed::Kind::Box;
  seed.positive = !exclude_;
  seed.x = xa;
  seed.y = ya;
  seed.width = xb - xa + 1;
  seed.height = yb - ya + 1;
  seed.frame = frame_;
  seed.option = std::string(seed_option(seed)) + " '" + seed_text(seed) + "'";
  return seed;
}

std::optional<Seed> SeedPicker::release() {
  if (!dragging_) return std::nullopt;
  dragging_ = false;
  const Seed seed = box_of_drag();
  if (seed.width < 2 || seed.height < 2) return std::nullopt;  // a click, not a box
  seeds_.push_back(seed);
  return seed;
}

bool SeedPicker::undo() {
  if (seeds_.empty()) return false;
  seeds_.pop_back();
  return true;
}

void SeedPicker::draw(Frame& shown, int x_offset, std::optional<int> frame) const {
  cv::Mat pixels(shown.format.height, shown.format.width, CV_8UC3, shown.planes[0].pixels.data());
  auto outline = [&](const Seed& s, const cv::Scalar& colour) {
    cv::rectangle(pixels, cv::Point(x_offset + s.x, s.y), cv::Point(x_offset + s.x + s.width - 1, s.y + s.height - 1),
                  colour, 1);
  };
  if (frame) {
    for (const Seed& s : seeds_) {
      if (s.frame == *frame) outline(s, s.positive ? cv::Scalar(0, 255, 0) : cv::Scalar(255, 0, 0));
    }
  }
  if (dragging_) outline(box_of_drag(), cv::Scalar(255, 255, 0));
}

}  // namespace stfx::cli
