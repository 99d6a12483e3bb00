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
