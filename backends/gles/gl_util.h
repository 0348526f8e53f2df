// Small GL helpers shared by the GLES renderer's programs (gles_renderer.cpp,
// gles_view.cpp): error checks, shader compile and link with one-line errors.
// Needs a current GLES 3 context.
#pragma once

#include <GLES3/gl3.h>

#include <string>
#include <string_view>

#include "core/result.h"

namespace stfx::gles {

std::string gl_error_name(GLenum code);

// The first pending GL error (all are drained, so the next check starts clean).
Result<void> gl_check(const char* what);

// The shared full-screen triangle (shaders/resample.vert) with one fragment
// shader; errors name the file and the program, on one line.
Result<GLuint> link_program(const char* frag_source, const char* frag_name, const char* program_name);

GLint get_int(GLenum what);

// Whole-word search in a space-separated extension list (a plain substring
// test would take EGL_FOO for EGL_FOO_bar); false for a null list.
bool has_extension(const char* list, std::string_view name);

}  // namespace stfx::gles
