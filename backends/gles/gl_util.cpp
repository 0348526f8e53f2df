#include "gles/gl_util.h"

#include <algorithm>

#include "gles/shaders.h"  // generated from shaders/ by embed_shaders.cmake

namespace stfx::gles {
namespace {

// Info logs are multi-line; errors are one line.
std::string one_line(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

Result<GLuint> compile(GLenum stage, const char* source, const char* name) {
  const GLuint shader = glCreateShader(stage);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok == GL_TRUE) return shader;
  std::string log(4096, '\0');
  GLsizei length = 0;
  glGetShaderInfoLog(shader, static_cast<GLsizei>(log.size()), &length, log.data());
  log.resize(static_cast<std::size_t>(length));
  glDeleteShader(shader);
  return internal_error(std::string("gles renderer: ") + name + " does not compile: " + one_line(log));
}

}  // namespace

std::string gl_error_name(GLenum code) {
  switch (code) {
    case GL_INVALID_ENUM:
      return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE:
      return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION:
      return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION:
      return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY:
      return "GL_OUT_OF_MEMORY";
    default:
      return "GL error " + std::to_string(code);
  }
}

Result<void> gl_check(const char* what) {
  const GLenum first = glGetError();
  if (first == GL_NO_ERROR) return {};
  while (glGetError() != GL_NO_ERROR) {
  }
  return internal_error(std::string("gles renderer: ") + what + ": " + gl_error_name(first));
}

Result<GLuint> link_program(const char* frag_source, const char* frag_name, const char* program_name) {
  auto vert = compile(GL_VERTEX_SHADER, shaders::kResampleVert, "shaders/resample.vert");
  if (!vert) return vert.error();
  auto frag = compile(GL_FRAGMENT_SHADER, frag_source, frag_name);
  if (!frag) {
    glDeleteShader(vert.value());
    return frag.error();
  }
  const GLuint program = glCreateProgram();
  glAttachShader(program, vert.value());
  glAttachShader(program, frag.value());
  glLinkProgram(program);
  glDeleteShader(vert.value());  // flagged; freed with the program
  glDeleteShader(frag.value());
  GLint ok = GL_FALSE;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (ok == GL_TRUE) return program;
  std::string log(4096, '\0');
  GLsizei length = 0;
  glGetProgramInfoLog(program, static_cast<GLsizei>(log.size()), &length, log.data());
  log.resize(static_cast<std::size_t>(length));
  glDeleteProgram(program);
  return internal_error(std::string("gles renderer: the ") + program_name + " program does not link: " + one_line(log));
}

GLint get_int(GLenum what) {
  GLint value = 0;
  glGetIntegerv(what, &value);
  return value;
}

bool has_extension(const char* list, std::string_view name) {
  if (list == nullptr) return false;
  std::string_view rest(list);
  while (!rest.empty()) {
    const std::size_t end = rest.find(' ');
    if (rest.substr(0, end) == name) return true;
    if (end == std::string_view::npos) break;
    rest.remove_prefix(end + 1);
  }
  return false;
}

}  // namespace stfx::gles
