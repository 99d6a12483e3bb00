// OSMesa backend of render/context.h.
#include "render/context.h"

#include <cstdlib>
#include <cstring>

#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/glcorearb.h>

namespace render {

static constexpr int kSurface = 16;  // drawing goes to FBOs; OSMesa still wants a buffer

std::string create_context(Context* out) {
  // Mesa 22's OSMesa crashes inside context creation for any other gallium driver.
  if (const char* driver = std::getenv("GALLIUM_DRIVER"); driver && *driver &&
      std::strcmp(driver, "llvmpipe") != 0 && std::strcmp(driver, "softpipe") != 0) {
    return std::string("GALLIUM_DRIVER=") + driver +
           " is not supported by OSMesa here: unset it or set it to llvmpipe or softpipe";
  }
  const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24,
                         OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
  OSMesaContext ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  out->core = ctx != nullptr;
  if (!ctx) ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
  if (!ctx) return "OSMesa could not create a GL context (is libOSMesa from Mesa installed?)";
  out->handle = ctx;
  out->surface.assign(size_t(kSurface) * kSurface * 4, 0);
  if (!make_current(*out)) {
    destroy_context(*out);
    return "OSMesa could not make its GL context current";
  }
  auto str = [](GLenum name) {
    const GLubyte* s = glGetString(name);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string();
  };
  out->renderer = str(GL_RENDERER);
  out->version = str(GL_VERSION);
  int major = 0, minor = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &major);
  glGetIntegerv(GL_MINOR_VERSION, &minor);
  if (major * 10 + minor < 33) {
    std::string v = out->version;
    destroy_context(*out);
    return "OSMesa gave OpenGL " + v + "; rendering needs 3.3";
  }
  return "";
}

bool make_current(Context& context) {
  return OSMesaMakeCurrent(static_cast<OSMesaContext>(context.handle), context.surface.data(),
                           GL_UNSIGNED_BYTE, kSurface, kSurface) == GL_TRUE;
}

void read_pixels(int x, int y, int width, int height, uint8_t* out) {
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(x, y, width, height, GL_RGBA, GL_UNSIGNED_BYTE, out);
  // GL's rows run bottom-up; images run top-down.
  const size_t row = size_t(width) * 4;
  std::vector<uint8_t> tmp(row);
  for (int i = 0, j = height - 1; i < j; ++i, --j) {
    std::memcpy(tmp.data(), out + i * row, row);
    std::memcpy(out + i * row, out + j * row, row);
    std::memcpy(out + j * row, tmp.data(), row);
  }
}

void destroy_context(Context& context) {
  if (context.handle) OSMesaDestroyContext(static_cast<OSMesaContext>(context.handle));
  context.handle = nullptr;
  context.surface.clear();
}

}  // namespace render
