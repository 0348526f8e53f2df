#include "gles/gles_view.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "gles/gl_util.h"
#include "gles/shaders.h"  // generated from shaders/ by embed_shaders.cmake

namespace stfx::gles {
namespace {

// Luminance lies in [0, 255]: bounds beyond these are equivalent (and no
// infinity travels as a uniform).
constexpr double kBelowAll = -1.0;
constexpr double kAboveAll = 1024.0;

// The smallest float >= v: for a float x, x >= v (double) exactly when x >=
// ceil_float(v), so the shader's float comparisons are the CPU's double ones.
float ceil_float(double v) {
  float f = static_cast<float>(v);
  if (static_cast<double>(f) < v) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

// The largest float <= v (x <= v exactly when x <= floor_float(v)).
float floor_float(double v) {
  float f = static_cast<float>(v);
  if (static_cast<double>(f) > v) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}

void uniform3(GLint location, const glm::dvec3& v) {
  glUniform3f(location, static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z));
}

int mode_index(ViewMode mode) {
  switch (mode) {
    case ViewMode::Composite:
      return 0;
    case ViewMode::Mip:
      return 1;
    case ViewMode::MinIp:
      return 2;
    case ViewMode::Iso:
      return 3;
  }
  return 0;
}

// The software caster's tables (ray_tables.cpp build_tables), as texels:
// colour ramp in rgb, alpha per step in a.
std::array<float, 256 * 4> transfer_table(const ViewSettings& s) {
  const TransferFunction& tf = s.transfer;
  std::array<float, 256 * 4> texels{};
  for (int v = 0; v < 256; ++v) {
    double opacity = 0;
    if (v >= tf.opacity_low) {
      opacity = v >= tf.opacity_high ? tf.opacity_max
                                     : tf.opacity_max * (v - tf.opacity_low) / (tf.opacity_high - tf.opacity_low);
    }
    float* texel = &texels[4 * static_cast<std::size_t>(v)];
    for (std::size_t c = 0; c < 3; ++c) {
      texel[c] = static_cast<float>(tf.color_low[c] + (tf.color_high[c] - tf.color_low[c]) * v / 255.0);
    }
    texel[3] = static_cast<float>(1.0 - std::pow(1.0 - opacity, s.step));
  }
  return texels;
}

}  // namespace

Result<void> ViewProgram::init() {
  auto program = link_program(shaders::kViewFrag, "shaders/view.frag", "view");
  if (!program) return program.error();
  program_ = program.value();
  glUseProgram(program_);
  glUniform1i(glGetUniformLocation(program_, "u_volume"), 0);
  glUniform1i(glGetUniformLocation(program_, "u_table"), kTableUnit);
  glUniform1ui(glGetUniformLocation(program_, "u_zero"), 0U);
  const auto at = [&](const char* name) { return glGetUniformLocation(program_, name); };
  loc_size_ = at("u_size");
  loc_capacity_ = at("u_capacity");
  loc_head_ = at("u_head");
  loc_rgb_ = at("u_rgb");
  loc_color_ = at("u_color");
  loc_mode_ = at("u_mode");
  loc_view_ = at("u_view");
  loc_centre_ = at("u_centre");
  loc_right_ = at("u_right");
  loc_down_ = at("u_down");
  loc_forward_ = at("u_forward");
  loc_spacing_ = at("u_spacing");
  loc_perspective_ = at("u_perspective");
  loc_eye_ = at("u_eye");
  loc_step_ = at("u_step");
  loc_low_ = at("u_low");
  loc_high_ = at("u_high");
  loc_iso_hit_ = at("u_iso_hit");
  loc_iso_ = at("u_iso");
  loc_background_ = at("u_background");

  glGenTextures(1, &table_);
  glActiveTexture(GL_TEXTURE0 + kTableUnit);
  glBindTexture(GL_TEXTURE_2D, table_);
  glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA32F, 256, 1);
  // RGBA32F is not filterable in ES 3.0: anything but nearest is incomplete.
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glActiveTexture(GL_TEXTURE0);
  return gl_check("view setup");
}

void ViewProgram::release() {
  glDeleteTextures(1, &table_);
  glDeleteProgram(program_);
  table_ = 0;
  program_ = 0;
}

Result<void> ViewProgram::draw(const ViewSettings& settings, const RingTexture& ring, const ViewGeometry& geometry) {
  const std::array<float, 256 * 4> table = transfer_table(settings);
  glActiveTexture(GL_TEXTURE0 + kTableUnit);
  glBindTexture(GL_TEXTURE_2D, table_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, 256, 1, GL_RGBA, GL_FLOAT, table.data());
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D_ARRAY, ring.texture);

  const ThresholdWindow window = threshold_window(settings);
  const double iso = std::clamp(settings.iso, kBelowAll, kAboveAll);
  glUseProgram(program_);
  glUniform3i(loc_size_, ring.width, ring.height, ring.depth);
  glUniform1i(loc_capacity_, ring.capacity);
  glUniform1i(loc_head_, ring.head);
  glUniform1i(loc_rgb_, ring.channels >= 3 ? 1 : 0);
  glUniform1i(loc_color_, settings.color ? 1 : 0);
  glUniform1i(loc_mode_, mode_index(settings.mode));
  glUniform2f(loc_view_, static_cast<float>(geometry.width), static_cast<float>(geometry.height));
  uniform3(loc_centre_, geometry.centre);
  uniform3(loc_right_, geometry.right);
  uniform3(loc_down_, geometry.down);
  uniform3(loc_forward_, geometry.forward);
  glUniform1f(loc_spacing_, static_cast<float>(geometry.spacing));
  glUniform1i(loc_perspective_, geometry.perspective ? 1 : 0);
  uniform3(loc_eye_, geometry.eye);
  glUniform1f(loc_step_, static_cast<float>(settings.step));
  glUniform1f(loc_low_, ceil_float(std::max(window.low, kBelowAll)));
  glUniform1f(loc_high_, floor_float(std::min(window.high, kAboveAll)));
  glUniform1f(loc_iso_hit_, ceil_float(iso));
  glUniform1f(loc_iso_, static_cast<float>(iso));
  glUniform3f(loc_background_, settings.background[0], settings.background[1], settings.background[2]);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  return gl_check("view draw");
}

}  // namespace stfx::gles
