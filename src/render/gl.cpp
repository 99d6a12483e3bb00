#include "render/gl.h"

// The pointers, defined at namespace scope through their qualified names (the macros in gl.h).
#define GB_GL_DEFINE(type, name) type name = nullptr;
GB_GL_FUNCTIONS(GB_GL_DEFINE)
#undef GB_GL_DEFINE

namespace render::gl {

const char* load(void* (*resolve)(const char* name)) {
#define GB_GL_RESOLVE(type, name) \
  if (!(name = reinterpret_cast<type>(resolve(#name)))) return #name;
  GB_GL_FUNCTIONS(GB_GL_RESOLVE)
#undef GB_GL_RESOLVE
  return "";
}

}  // namespace render::gl

namespace render {

namespace {

std::string compile(GLenum kind, const char* source, GLuint* out) {
  GLuint s = glCreateShader(kind);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    glDeleteShader(s);
    return std::string("shader compile failed: ") + log;
  }
  *out = s;
  return "";
}

}  // namespace

std::string link_program(const char* vertex, const char* fragment, GLuint* program) {
  GLuint vs = 0, fs = 0;
  if (std::string e = compile(GL_VERTEX_SHADER, vertex, &vs); !e.empty()) return e;
  if (std::string e = compile(GL_FRAGMENT_SHADER, fragment, &fs); !e.empty()) return glDeleteShader(vs), e;
  *program = glCreateProgram();
  glAttachShader(*program, vs);
  glAttachShader(*program, fs);
  glLinkProgram(*program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(*program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    glGetProgramInfoLog(*program, sizeof log, nullptr, log);
    return std::string("shader link failed: ") + log;
  }
  return "";
}

}  // namespace render
