// The GLES renderer (see gles_renderer.h). Sampling semantics are the CPU
// resampler's, bit for bit on nearest: per output row this side computes the
// CPU's own plan (gles/row_plan.h: inside range, kernel range, 32.32 starts
// rounded from the same double expressions), the fragment shader (shaders/
// resample.frag) walks it in the same 32.32 fixed point and fetches voxels
// with texelFetch at exact integer coordinates. Linear's kernel part blends
// in the CPU kernels' integers (14-bit x, 15-bit y and t weights:
// sampling/kernels_fixed.h), bit for bit; its border parts in float, where
// linear may differ by one level.
// Cubic runs the 64 taps in the shader with the CPU's weights per part of the
// row (14-bit x weights where the CPU's SIMD kernel runs): within one level.
// sample_delays (time map, Liquid Time) runs shaders/delay.frag, the CPU
// delay sampler's fixed point and integer blend, identical where the GPU
// rounds float products as the CPU does (at worst one level at a q tie).
// render_view (volume views) runs shaders/view.frag (gles/gles_view.h), the
// software ray caster's semantics in float; overlays are drawn on the CPU.
// push_dmabuf draws a camera's imported buffer into the ring layer
// (gles/import_pass.h, shaders/import.frag) where EGL can import DMABUF.
// No tiling: a volume must fit one 2D array texture (limits checked).
#include "gles/gles_renderer.h"

#include <GLES3/gl3.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "gles/egl_context.h"
#include "gles/gl_util.h"
#include "gles/gles_view.h"
#include "gles/import_pass.h"
#include "gles/point_grid_texture.h"
#include "gles/row_plan.h"
#include "gles/shaders.h"  // generated from shaders/ by embed_shaders.cmake
#include "sampling/surface_resampler.h"

namespace stfx {
namespace {

using gles::get_int;
using gles::gl_check;
using gles::gl_error_name;
using gles::link_program;

// Texture formats per channel count: unsigned-integer textures, so texelFetch
// returns the stored bytes as exact integers (no normalisation round trip).
// RGB is stored as RGBA: 3-byte texels are not renderable/fetchable
// everywhere and RGBA rows stay aligned.
struct TexelFormat {
  GLenum internal;
  GLenum format;
};

TexelFormat texel_format(int channels) {
  switch (channels) {
    case 1:
      return {GL_R8UI, GL_RED_INTEGER};
    case 2:
      return {GL_RG8UI, GL_RG_INTEGER};
    default:
      return {GL_RGBA8UI, GL_RGBA_INTEGER};
  }
}

// Sample points must stay well inside the 32.32 range (the shader's 64-bit
// sums wrap); anything this far away is outside every volume anyway.
constexpr double kMaxCoordinate = 1073741824.0;  // 2^30 voxels

class GlesRenderer final : public Renderer {
 public:
  GlesRenderer(std::unique_ptr<gles::EglContext> egl, gles::DmabufImporterFactory importer)
      : egl_(std::move(egl)), open_importer_(std::move(importer)) {}

  GlesRenderer(const GlesRenderer&) = delete;
  GlesRenderer& operator=(const GlesRenderer&) = delete;

  ~GlesRenderer() override {
    if (!egl_->make_current()) return;  // the context is gone; so are its objects
    glDeleteTextures(1, &volume_);
    glDeleteTextures(1, &rows_);
    glDeleteTextures(1, &target_);
    glDeleteFramebuffers(1, &framebuffer_);
    glDeleteBuffers(1, &pack_buffer_);
    glDeleteVertexArrays(1, &vertex_array_);
    glDeleteProgram(program_);
    glDeleteTextures(1, &map_);
    glDeleteProgram(delay_program_);
    points_.release();
    view_.release();
    importer_.reset();
    import_pass_.reset();
  }

  Result<void> init() {
    max_layers_ = get_int(GL_MAX_ARRAY_TEXTURE_LAYERS);
    max_size_ = get_int(GL_MAX_TEXTURE_SIZE);
    GLint viewport[2] = {0, 0};
    glGetIntegerv(GL_MAX_VIEWPORT_DIMS, viewport);
    max_output_ = {std::min(max_size_, viewport[0]), std::min(max_size_, viewport[1])};
    auto program = link_program(gles::shaders::kResampleFrag, "shaders/resample.frag", "resample");
    if (!program) return program.error();
    program_ = program.value();
    glUseProgram(program_);
    glUniform1i(glGetUniformLocation(program_, "u_volume"), 0);
    glUniform1i(glGetUniformLocation(program_, "u_rows"), 1);
    loc_step_lo_ = glGetUniformLocation(program_, "u_step_lo");
    loc_step_hi_ = glGetUniformLocation(program_, "u_step_hi");
    loc_size_ = glGetUniformLocation(program_, "u_size");
    loc_capacity_ = glGetUniformLocation(program_, "u_capacity");
    loc_held_ = glGetUniformLocation(program_, "u_held");
    loc_head_ = glGetUniformLocation(program_, "u_head");
    loc_linear_ = glGetUniformLocation(program_, "u_linear");
    loc_cubic_ = glGetUniformLocation(program_, "u_cubic");
    loc_background_ = glGetUniformLocation(program_, "u_background");
    glUniform1i(glGetUniformLocation(program_, "u_point_grid"), kPointsUnit);
    loc_points_ = glGetUniformLocation(program_, "u_points");
    loc_interior_lo_ = glGetUniformLocation(program_, "u_interior_lo");
    loc_interior_hi_ = glGetUniformLocation(program_, "u_interior_hi");
    auto delay_program = link_program(gles::shaders::kDelayFrag, "shaders/delay.frag", "delay");
    if (!delay_program) return delay_program.error();
    delay_program_ = delay_program.value();
    glUseProgram(delay_program_);
    glUniform1i(glGetUniformLocation(delay_program_, "u_volume"), 0);
    glUniform1i(glGetUniformLocation(delay_program_, "u_map"), kMapUnit);
    glUniform1ui(glGetUniformLocation(delay_program_, "u_zero"), 0U);
    delay_loc_scale_ = glGetUniformLocation(delay_program_, "u_scale");
    delay_loc_offset_ = glGetUniformLocation(delay_program_, "u_offset");
    delay_loc_max_age_ = glGetUniformLocation(delay_program_, "u_max_age");
    delay_loc_depth_ = glGetUniformLocation(delay_program_, "u_depth");
    delay_loc_capacity_ = glGetUniformLocation(delay_program_, "u_capacity");
    delay_loc_head_ = glGetUniformLocation(delay_program_, "u_head");
    delay_loc_shutter_ = glGetUniformLocation(delay_program_, "u_shutter");
    STFX_TRY(view_.init());
    glGenVertexArrays(1, &vertex_array_);  // empty: the triangle comes from gl_VertexID
    glGenFramebuffers(1, &framebuffer_);
    glGenBuffers(1, &pack_buffer_);
    return gl_check("setup");
  }

  [[nodiscard]] const char* name() const override { return "gles"; }

  Result<void> allocate(const PlaneLayout& layout, int capacity) override {
    if (layout.channels < 1 || layout.channels > 4 || layout.sample_bytes != 1) {
      return bad_input("gles renderer: volumes of " + std::to_string(layout.channels) + " channels of " +
                       std::to_string(8 * layout.sample_bytes) + " bits are not supported (1 to 4 of 8 bits)");
    }
    if (capacity < 1) return bad_input("gles renderer: capacity must be at least 1");
    if (layout.width < 1 || layout.height < 1) return bad_input("gles renderer: empty frames");
    // No tiling of the volume over several textures yet: a volume must fit
    // one 2D array texture.
    if (layout.width > max_size_ || layout.height > max_size_) {
      return bad_input("gles renderer: frames of " + std::to_string(layout.width) + "x" +
                       std::to_string(layout.height) + " exceed GL_MAX_TEXTURE_SIZE " + std::to_string(max_size_) +
                       " (no tiling yet)");
    }
    if (capacity > max_layers_) {
      return bad_input("gles renderer: " + std::to_string(capacity) + " frames exceed GL_MAX_ARRAY_TEXTURE_LAYERS " +
                       std::to_string(max_layers_) + " (no tiling yet)");
    }
    STFX_TRY(egl_->make_current());
    STFX_TRY(gl_check("before allocate"));
    glDeleteTextures(1, &volume_);
    volume_ = 0;
    layout_ = {};
    const TexelFormat texel = texel_format(layout.channels);
    glGenTextures(1, &volume_);
    glBindTexture(GL_TEXTURE_2D_ARRAY, volume_);
    glTexStorage3D(GL_TEXTURE_2D_ARRAY, 1, texel.internal, layout.width, layout.height, capacity);
    // Integer textures are incomplete (read as zero) with linear filters.
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    const GLenum error = glGetError();
    if (error != GL_NO_ERROR) {
      glDeleteTextures(1, &volume_);
      volume_ = 0;
      return internal_error("gles renderer: the GPU cannot hold " + std::to_string(capacity) + " frames of " +
                            std::to_string(layout.width) + "x" + std::to_string(layout.height) + " (" +
                            gl_error_name(error) + ")");
    }
    layout_ = layout;
    capacity_ = capacity;
    head_ = 0;
    depth_ = 0;
    // Preallocated so push() never allocates (RGB is expanded to RGBA here).
    staging_.assign(layout.channels == 3 ? static_cast<std::size_t>(layout.width) * layout.height * 4 : 0, 255);
    return {};
  }

  Result<void> push(const std::uint8_t* pixels) override {
    if (volume_ == 0) return internal_error("gles renderer: push before allocate");
    STFX_TRY(egl_->make_current());
    const std::uint8_t* upload = pixels;
    if (layout_.channels == 3) {
      const std::size_t count = static_cast<std::size_t>(layout_.width) * layout_.height;
      for (std::size_t p = 0; p < count; ++p) std::memcpy(&staging_[4 * p], pixels + 3 * p, 3);  // alpha stays 255
      upload = staging_.data();
    }
    const TexelFormat texel = texel_format(layout_.channels);
    glBindTexture(GL_TEXTURE_2D_ARRAY, volume_);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);  // rows are packed, any width
    // One layer: the slot of the oldest frame once the ring is full.
    glTexSubImage3D(GL_TEXTURE_2D_ARRAY, 0, 0, 0, head_, layout_.width, layout_.height, 1, texel.format,
                    GL_UNSIGNED_BYTE, upload);
    STFX_TRY(gl_check("frame upload"));
    head_ = (head_ + 1) % capacity_;
    depth_ = std::min(depth_ + 1, capacity_);
    return {};
  }

  // Opens the importer the first time it is asked (so a renderer that is
  // never fed a camera never links the import program), then remembers.
  bool accepts_dmabuf(std::string& why) override {
    why = try_import();
    return importer_ != nullptr;
  }

  // Per frame: allocates nothing once the camera's buffers are imported.
  Result<void> push_dmabuf(const DmabufFrame& frame) override {
    const std::string& why = try_import();
    if (importer_ == nullptr) return bad_input(why);
    if (volume_ == 0) return internal_error("gles renderer: push before allocate");
    if (layout_.channels != 3) return bad_input("gles renderer: camera frames import into RGB volumes only");
    if (frame.width != layout_.width || frame.height != layout_.height) {
      return bad_input("gles renderer: the camera's " + std::to_string(frame.width) + "x" +
                       std::to_string(frame.height) + " buffers differ from the volume's " +
                       std::to_string(layout_.width) + "x" + std::to_string(layout_.height) +
                       " frames (scaled on the CPU, so they are copied)");
    }
    if (frame.drm_fourcc != kDrmYuyv && frame.drm_fourcc != kDrmNv12 && frame.drm_fourcc != kDrmR8 &&
        frame.drm_fourcc != kDrmBgr888 && frame.drm_fourcc != kDrmRgb888) {
      return bad_input("gles renderer: DMABUF frames of DRM format " + std::to_string(frame.drm_fourcc) +
                       " are not imported");
    }
    STFX_TRY(egl_->make_current());
    auto texture = importer_->texture_for(frame);
    if (!texture) return texture.error();
    STFX_TRY(
        import_pass_->draw(texture.value(), frame.drm_fourcc == kDrmR8, layout_.width, layout_.height, volume_, head_));
    head_ = (head_ + 1) % capacity_;
    depth_ = std::min(depth_ + 1, capacity_);
    return {};
  }

  [[nodiscard]] int depth() const override { return depth_; }
  [[nodiscard]] int capacity() const override { return capacity_; }

  Result<void> resample(const Plane& plane, const SampleSettings& settings, Image& out) override {
    if (out.layout.channels != layout_.channels) {
      return internal_error("gles renderer: output channels differ from the volume's");
    }
    const int width = out.layout.width;
    const int height = out.layout.height;
    if (width < 1 || height < 1) return {};
    STFX_TRY(check_output("an output", width, height));
    if (depth_ == 0) return fill_background(settings, out);  // as the CPU: nothing held
    STFX_TRY(check_range(plane, width, height));
    STFX_TRY(egl_->make_current());
    STFX_TRY(prepare_target(width, height));
    upload_rows(plane, settings.interpolation, width, height);

    glUseProgram(program_);
    const auto sx = static_cast<std::uint64_t>(gles::to_fixed(plane.u.x));
    const auto sy = static_cast<std::uint64_t>(gles::to_fixed(plane.u.y));
    const auto st = static_cast<std::uint64_t>(gles::to_fixed(plane.u.z));
    glUniform3ui(loc_step_lo_, static_cast<GLuint>(sx), static_cast<GLuint>(sy), static_cast<GLuint>(st));
    glUniform3ui(loc_step_hi_, static_cast<GLuint>(sx >> 32), static_cast<GLuint>(sy >> 32),
                 static_cast<GLuint>(st >> 32));
    glUniform1i(loc_points_, 0);
    return draw_samples(settings, width, height, out);
  }

  // A surface's points: uploaded as a texture (gles/point_grid_texture.h),
  // each pixel's point read there; the kernels' interior is the CPU's
  // (kernel_interior()), so the same points take the same arithmetic.
  Result<void> resample_points(const SurfaceGrid& points, const SampleSettings& settings, Image& out) override {
    if (out.layout.channels != layout_.channels || out.layout.width != points.width ||
        out.layout.height != points.height) {
      return internal_error("gles renderer: the output is not the grid's size or the volume's channels");
    }
    const int width = points.width;
    const int height = points.height;
    if (width < 1 || height < 1) return {};
    STFX_TRY(check_output("an output", width, height));
    if (layout_.width > kGridLimit || layout_.height > kGridLimit || capacity_ > kGridLimit) {
      return bad_input("surfaces sample volumes of at most 32767 voxels along each axis");
    }
    if (depth_ == 0) return fill_background(settings, out);
    STFX_TRY(egl_->make_current());
    STFX_TRY(prepare_target(width, height));
    STFX_TRY(points_.upload(points));
    glUseProgram(program_);
    glUniform1i(loc_points_, 1);
    const PointInterior in = kernel_interior(settings.interpolation, layout_.width, layout_.height, capacity_);
    glUniform3i(loc_interior_lo_, in.lo[0], in.lo[1], in.lo[2]);
    glUniform3i(loc_interior_hi_, in.hi[0], in.hi[1], in.hi[2]);
    glActiveTexture(GL_TEXTURE0 + kPointsUnit);
    glBindTexture(GL_TEXTURE_2D, points_.texture());
    return draw_samples(settings, width, height, out);
  }

  // The time map and Liquid Time (shaders/delay.frag): the delay map is
  // uploaded into an R32F texture of the output's size (allocated once per
  // size, rewritten every call: Liquid Time changes it every frame), one draw,
  // the same read-back as resample().
  Result<void> sample_delays(const DelayRequest& request, Image& out) override {
    if (layout_.channels != 3 || out.layout.channels != 3) {
      return bad_input("gles renderer: time maps sample RGB volumes");
    }
    if (depth_ == 0) return internal_error("gles renderer: sample_delays before the first push");
    const int width = out.layout.width;
    const int height = out.layout.height;
    if (width != layout_.width || height != layout_.height) {
      return bad_input("gles renderer: a time map output of " + std::to_string(width) + "x" + std::to_string(height) +
                       " differs from the frames' " + std::to_string(layout_.width) + "x" +
                       std::to_string(layout_.height) + " (each pixel samples its own position)");
    }
    if (request.map == nullptr) return bad_input("gles renderer: sample_delays without a delay map");
    if (request.shutter < 1 || request.shutter > kMaxShutter) {
      return bad_input("gles renderer: a shutter of " + std::to_string(request.shutter) + " frames is outside 1.." +
                       std::to_string(kMaxShutter));
    }
    STFX_TRY(egl_->make_current());
    STFX_TRY(prepare_target(width, height));
    STFX_TRY(upload_map(request.map, width, height));

    glUseProgram(delay_program_);
    glUniform1f(delay_loc_scale_, request.scale);
    glUniform1f(delay_loc_offset_, request.offset);
    glUniform1i(delay_loc_max_age_, capacity_ - 1);
    glUniform1i(delay_loc_depth_, depth_);
    glUniform1i(delay_loc_capacity_, capacity_);
    glUniform1i(delay_loc_head_, head_);
    glUniform1i(delay_loc_shutter_, request.shutter);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D_ARRAY, volume_);
    glActiveTexture(kMapTexture);
    glBindTexture(GL_TEXTURE_2D, map_);
    glActiveTexture(GL_TEXTURE0);
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
    glViewport(0, 0, width, height);
    glBindVertexArray(vertex_array_);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    STFX_TRY(gl_check("delay draw"));
    return read_back(width, height, out);
  }

  // Volume views (gles/gles_view.h, shaders/view.frag): one draw casts every
  // ray, the same read-back as resample(), then the overlays on the CPU.
  Result<void> render_view(const ViewSettings& settings, Image& out) override {
    STFX_TRY(check_view_settings(settings));
    if (depth_ == 0) return bad_input("gles renderer: a volume view needs at least one frame");
    const int width = settings.width > 0 ? settings.width : layout_.width;
    const int height = settings.height > 0 ? settings.height : layout_.height;
    STFX_TRY(check_output("a view", width, height));
    STFX_TRY(egl_->make_current());
    STFX_TRY(prepare_target(width, height));
    out.allocate({width, height, 3});
    const ViewGeometry geometry = view_geometry(settings.camera, layout_.width, layout_.height, depth_, width, height);
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
    glViewport(0, 0, width, height);
    glBindVertexArray(vertex_array_);
    const gles::RingTexture ring{volume_, layout_.width, layout_.height, layout_.channels, depth_, capacity_, head_};
    Result<void> drawn = view_.draw(settings, ring, geometry);
    if (!drawn) {
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
      return drawn;
    }
    STFX_TRY(read_back(width, height, out));
    draw_view_segments(geometry, view_segments(settings, layout_.width, layout_.height, depth_), out);
    return {};
  }

 private:
  // Why DMABUF frames cannot be taken, or how they are: the importer is
  // opened on the first ask.
  const std::string& try_import() {
    if (!import_tried_) {
      import_tried_ = true;
      import_why_ = open_import();
    }
    return import_why_;
  }

  // Why DMABUF frames cannot be taken, or how they are once the importer is open.
  std::string open_import() {
    if (!open_importer_) return "gles renderer: no DMABUF importer";
    if (auto current = egl_->make_current(); !current) return current.error().message;
    auto importer = open_importer_();
    if (!importer) return "gles renderer: no DMABUF import: " + importer.error().message;
    auto pass = std::make_unique<gles::ImportPass>();
    if (auto linked = pass->init(); !linked) return "gles renderer: no DMABUF import: " + linked.error().message;
    importer_ = std::move(importer.value());
    import_pass_ = std::move(pass);
    return std::string("gles renderer: camera frames are imported with ") + importer_->name() + " (no CPU copy)";
  }

  static constexpr GLint kMapUnit = 2;     // texture unit of the delay map (0: volume, 1: row plans)
  static constexpr GLint kPointsUnit = 3;  // of a surface's points (resample program)
  static constexpr GLenum kMapTexture = GL_TEXTURE2;
  static constexpr int kMaxShutter = 64;  // config's limit; delay.frag's loop bound

  static Result<void> fill_background(const SampleSettings& settings, Image& out) {
    const auto channels = static_cast<std::size_t>(out.layout.channels);
    for (std::size_t p = 0; p < out.pixels.size(); ++p) out.pixels[p] = settings.background[p % channels];
    return {};
  }

  // The resample program's draw, its per-call uniforms set by the caller
  // (a plane's steps or the points): the ring, the interpolation, one
  // full-screen triangle, the read-back.
  Result<void> draw_samples(const SampleSettings& settings, int width, int height, Image& out) {
    // The ring's whole time extent, as the CPU's; the shader clamps t below
    // the frames held to the oldest one.
    glUniform3i(loc_size_, layout_.width, layout_.height, capacity_);
    glUniform1i(loc_held_, depth_);
    glUniform1i(loc_capacity_, capacity_);
    glUniform1i(loc_head_, head_);
    glUniform1i(loc_linear_, settings.interpolation == Interpolation::Linear ? 1 : 0);
    glUniform1i(loc_cubic_, settings.interpolation == Interpolation::Cubic ? 1 : 0);
    glUniform4f(loc_background_, settings.background[0], settings.background[1], settings.background[2],
                settings.background[3]);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D_ARRAY, volume_);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, rows_);
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
    glViewport(0, 0, width, height);
    glBindVertexArray(vertex_array_);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    STFX_TRY(gl_check("draw"));
    return read_back(width, height, out);
  }

  Result<void> check_output(const char* what, int width, int height) const {
    if (width <= max_output_[0] && height <= max_output_[1]) return {};
    return bad_input(std::string("gles renderer: ") + what + " of " + std::to_string(width) + "x" +
                     std::to_string(height) + " exceeds GL_MAX_TEXTURE_SIZE/GL_MAX_VIEWPORT_DIMS " +
                     std::to_string(max_output_[0]) + "x" + std::to_string(max_output_[1]) + " (no tiling yet)");
  }

  // The framebuffer into `out`, through a pack buffer: the copy out of the
  // framebuffer is the GPU's, and mapping waits only for this draw.
  Result<void> read_back(int width, int height, Image& out) {
    glBindBuffer(GL_PIXEL_PACK_BUFFER, pack_buffer_);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    const std::size_t bytes = static_cast<std::size_t>(width) * height * 4;
    const void* mapped = glMapBufferRange(GL_PIXEL_PACK_BUFFER, 0, static_cast<GLsizeiptr>(bytes), GL_MAP_READ_BIT);
    if (mapped == nullptr) {
      glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
      return internal_error("gles renderer: cannot map the read-back buffer (" + gl_error_name(glGetError()) + ")");
    }
    convert(static_cast<const std::uint8_t*>(mapped), out);
    glUnmapBuffer(GL_PIXEL_PACK_BUFFER);
    glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return gl_check("read-back");
  }

  // The delay map texture: allocated on a new size, rewritten every call.
  Result<void> upload_map(const float* map, int width, int height) {
    glActiveTexture(kMapTexture);
    if (width != map_size_[0] || height != map_size_[1]) {
      glDeleteTextures(1, &map_);
      map_size_ = {0, 0};
      glGenTextures(1, &map_);
      glBindTexture(GL_TEXTURE_2D, map_);
      glTexStorage2D(GL_TEXTURE_2D, 1, GL_R32F, width, height);
      // R32F is not filterable in ES 3.0: anything but nearest is incomplete.
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      Result<void> made = gl_check("delay map texture");
      if (!made) {
        glActiveTexture(GL_TEXTURE0);
        return made;
      }
      map_size_ = {width, height};
    }
    glBindTexture(GL_TEXTURE_2D, map_);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, width, height, GL_RED, GL_FLOAT, map);
    glActiveTexture(GL_TEXTURE0);
    return gl_check("delay map upload");
  }

  // The sample points are affine in (i, j), so the corners bound them all.
  static Result<void> check_range(const Plane& plane, int width, int height) {
    for (const double i : {0.0, width - 1.0}) {
      for (const double j : {0.0, height - 1.0}) {
        const glm::dvec3 p = sample_point(plane, i, j);
        for (int a = 0; a < 3; ++a) {
          if (!(std::abs(p[a]) < kMaxCoordinate)) {
            return bad_input("gles renderer: the plane reaches beyond 2^30 voxels (outside 32.32 fixed point)");
          }
        }
      }
    }
    return {};
  }

  // The framebuffer's colour texture and the pack buffer, resized on a new size.
  Result<void> prepare_target(int width, int height) {
    if (width == target_size_[0] && height == target_size_[1]) return {};
    glDeleteTextures(1, &target_);
    glGenTextures(1, &target_);
    glBindTexture(GL_TEXTURE_2D, target_);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA8, width, height);
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, target_, 0);
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      target_size_ = {0, 0};
      return internal_error("gles renderer: the " + std::to_string(width) + "x" + std::to_string(height) +
                            " framebuffer is incomplete (status " + std::to_string(status) + ")");
    }
    glBindBuffer(GL_PIXEL_PACK_BUFFER, pack_buffer_);
    glBufferData(GL_PIXEL_PACK_BUFFER, static_cast<GLsizeiptr>(width) * height * 4, nullptr, GL_STREAM_READ);
    glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
    // Row plans: gles::kRowTexels texels of 4 words per output row.
    glDeleteTextures(1, &rows_);
    glGenTextures(1, &rows_);
    glBindTexture(GL_TEXTURE_2D, rows_);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA32UI, gles::kRowTexels, height);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    STFX_TRY(gl_check("output buffers"));
    target_size_ = {width, height};
    return {};
  }

  // The CPU resampler's per-row plan (gles/row_plan.h), one texture row each.
  void upload_rows(const Plane& plane, Interpolation interpolation, int width, int height) {
    gles::plan_rows(plane, interpolation, layout_.channels, width, height, layout_.width, layout_.height, capacity_,
                    row_words_);
    glBindTexture(GL_TEXTURE_2D, rows_);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, gles::kRowTexels, height, GL_RGBA_INTEGER, GL_UNSIGNED_INT,
                    row_words_.data());
  }

  // RGBA read-back to the output's channels (rows of both are packed).
  static void convert(const std::uint8_t* rgba, Image& out) {
    const int channels = out.layout.channels;
    if (channels == 4) {
      std::memcpy(out.pixels.data(), rgba, out.pixels.size());
      return;
    }
    const std::size_t count = static_cast<std::size_t>(out.layout.width) * out.layout.height;
    std::uint8_t* dst = out.pixels.data();
    for (std::size_t p = 0; p < count; ++p) {
      for (int c = 0; c < channels; ++c) dst[p * channels + c] = rgba[4 * p + c];
    }
  }

  std::unique_ptr<gles::EglContext> egl_;
  GLint max_layers_ = 0;
  GLint max_size_ = 0;
  std::array<GLint, 2> max_output_{0, 0};
  GLuint program_ = 0;
  GLint loc_held_ = -1;
  GLint loc_step_lo_ = -1, loc_step_hi_ = -1, loc_size_ = -1, loc_capacity_ = -1, loc_head_ = -1, loc_linear_ = -1,
        loc_cubic_ = -1, loc_background_ = -1, loc_points_ = -1, loc_interior_lo_ = -1, loc_interior_hi_ = -1;
  gles::PointGridTexture points_;
  GLuint vertex_array_ = 0;
  GLuint framebuffer_ = 0;
  GLuint pack_buffer_ = 0;
  GLuint target_ = 0;
  GLuint rows_ = 0;
  std::array<int, 2> target_size_{0, 0};
  GLuint delay_program_ = 0;
  GLint delay_loc_scale_ = -1, delay_loc_offset_ = -1, delay_loc_max_age_ = -1, delay_loc_depth_ = -1,
        delay_loc_capacity_ = -1, delay_loc_head_ = -1, delay_loc_shutter_ = -1;
  GLuint map_ = 0;
  std::array<int, 2> map_size_{0, 0};
  gles::ViewProgram view_;
  gles::DmabufImporterFactory open_importer_;
  std::unique_ptr<gles::DmabufImporter> importer_;
  std::unique_ptr<gles::ImportPass> import_pass_;
  bool import_tried_ = false;
  std::string import_why_;

  GLuint volume_ = 0;
  PlaneLayout layout_;
  int capacity_ = 0;
  int head_ = 0;  // layer the next push writes
  int depth_ = 0;
  std::vector<std::uint8_t> staging_;
  std::vector<std::uint32_t> row_words_;
};

}  // namespace

Result<std::unique_ptr<Renderer>> open_gles_renderer(gles::DmabufImporterFactory importer) {
  auto egl = gles::EglContext::open();
  if (!egl) return egl.error();
  if (!importer) importer = gles::open_egl_dmabuf_importer;
  auto renderer = std::make_unique<GlesRenderer>(std::move(egl.value()), std::move(importer));
  STFX_TRY(renderer->init());
  return std::unique_ptr<Renderer>(std::move(renderer));
}

}  // namespace stfx
