#include "gles/import_pass.h"

// After gl3.h: GL_TEXTURE_EXTERNAL_OES.
#include <GLES2/gl2ext.h>

#include <string>

#include "gles/gl_util.h"
#include "gles/shaders.h"  // generated from shaders/ by embed_shaders.cmake

namespace stfx::gles {

ImportPass::~ImportPass() {
  glDeleteProgram(program_);
  glDeleteFramebuffers(1, &framebuffer_);
  glDeleteVertexArrays(1, &vertex_array_);
}

Result<void> ImportPass::init() {
  if (program_ != 0) return {};
  auto program = link_program(shaders::kImportFrag, "shaders/import.frag", "import");
  if (!program) return program.error();
  program_ = program.value();
  glUseProgram(program_);
  glUniform1i(glGetUniformLocation(program_, "u_frame"), 0);
  loc_size_ = glGetUniformLocation(program_, "u_size");
  loc_grey_ = glGetUniformLocation(program_, "u_grey");
  glGenFramebuffers(1, &framebuffer_);
  glGenVertexArrays(1, &vertex_array_);  // empty: the triangle comes from gl_VertexID
  return gl_check("import pass setup");
}

Result<void> ImportPass::draw(GLuint external, bool grey, int width, int height, GLuint ring, int layer) {
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
  glFramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, ring, 0, layer);
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return internal_error("gles renderer: the ring layer " + std::to_string(layer) +
                          " cannot be drawn into (framebuffer status " + std::to_string(status) + ")");
  }
  glUseProgram(program_);
  glUniform2f(loc_size_, static_cast<float>(width), static_cast<float>(height));
  glUniform1i(loc_grey_, grey ? 1 : 0);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_EXTERNAL_OES, external);
  // Each pixel reads its own texel: no filtering across texels.
  glTexParameteri(GL_TEXTURE_EXTERNAL_OES, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_EXTERNAL_OES, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_EXTERNAL_OES, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_EXTERNAL_OES, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glViewport(0, 0, width, height);
  glBindVertexArray(vertex_array_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindTexture(GL_TEXTURE_EXTERNAL_OES, 0);
  glFramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, 0, 0, 0);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  return gl_check("import draw");
}

}  // namespace stfx::gles
