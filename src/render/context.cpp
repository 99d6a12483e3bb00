// OSMesa backend of render/context.h.
#include "render/context.h"

#include <dlfcn.h>
#include <malloc.h>

#include <cstdlib>
#include <cstring>

#include <GL/osmesa.h>  // types and declarations only: libOSMesa is opened at run time

#include "render/gl_load.h"

namespace render {

static constexpr int kSurface = 16;  // drawing goes to FBOs; OSMesa still wants a buffer

// libOSMesa (and through it LLVM) is loaded only when a context is made, so that commands that
// never draw neither pay its start-up nor carry its ~50 MB. It stays loaded: llvmpipe keeps threads.
struct OSMesa {
  void* lib = nullptr;
  decltype(&OSMesaCreateContextAttribs) create_attribs = nullptr;
  decltype(&OSMesaCreateContextExt) create_ext = nullptr;
  decltype(&OSMesaMakeCurrent) make_current = nullptr;
  decltype(&OSMesaDestroyContext) destroy = nullptr;
  decltype(&OSMesaGetProcAddress) get_proc = nullptr;
  // The few GL calls made here (drawing uses render/gl.h).
  decltype(&glGetString) get_string = nullptr;
  decltype(&glGetIntegerv) get_integerv = nullptr;
  decltype(&glPixelStorei) pixel_store = nullptr;
  decltype(&glReadPixels) read_pixels = nullptr;
};

static OSMesa& osmesa() {
  static OSMesa api;
  return api;
}

static std::string open_osmesa() {
  OSMesa& api = osmesa();
  if (api.lib) return "";
  void* lib = dlopen("libOSMesa.so.8", RTLD_NOW | RTLD_LOCAL);
  if (!lib) return std::string("cannot load libOSMesa.so.8 (apt-get install libosmesa6): ") + dlerror();
  api.create_attribs = reinterpret_cast<decltype(api.create_attribs)>(dlsym(lib, "OSMesaCreateContextAttribs"));
  api.create_ext = reinterpret_cast<decltype(api.create_ext)>(dlsym(lib, "OSMesaCreateContextExt"));
  api.make_current = reinterpret_cast<decltype(api.make_current)>(dlsym(lib, "OSMesaMakeCurrent"));
  api.destroy = reinterpret_cast<decltype(api.destroy)>(dlsym(lib, "OSMesaDestroyContext"));
  api.get_proc = reinterpret_cast<decltype(api.get_proc)>(dlsym(lib, "OSMesaGetProcAddress"));
  if (!api.create_ext || !api.make_current || !api.destroy || !api.get_proc)
    return "libOSMesa.so.8 lacks the OSMesa entry points";
  api.lib = lib;
  return "";
}

static void* gl_proc(const char* name) {
  if (void* p = dlsym(osmesa().lib, name)) return p;
  return reinterpret_cast<void*>(osmesa().get_proc(name));
}

std::string create_context(Context* out) {
  // Mesa 22's OSMesa crashes inside context creation for any other gallium driver.
  if (const char* driver = std::getenv("GALLIUM_DRIVER"); driver && *driver &&
      std::strcmp(driver, "llvmpipe") != 0 && std::strcmp(driver, "softpipe") != 0) {
    return std::string("GALLIUM_DRIVER=") + driver +
           " is not supported by OSMesa here: unset it or set it to llvmpipe or softpipe";
  }
  if (std::string why = open_osmesa(); !why.empty()) return why;
  // llvmpipe bins every draw into scene memory that it frees once the scene is rasterized: with
  // glibc's default trimming the heap shrinks after each tile and grows again at the next, a
  // page fault per 4 KB of bins (a sixth of the CPU time of the bench's 100k-triangle sheet).
  // Kept, the freed heap is reused; the peak stays what it was.
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  OSMesa& api = osmesa();
  const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24,
                         OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
  OSMesaContext ctx = api.create_attribs ? api.create_attribs(attribs, nullptr) : nullptr;
  out->core = ctx != nullptr;
  if (!ctx) ctx = api.create_ext(OSMESA_RGBA, 24, 0, 0, nullptr);
  if (!ctx) return "OSMesa could not create a GL context (is libOSMesa from Mesa installed?)";
  out->handle = ctx;
  out->surface.assign(size_t(kSurface) * kSurface * 4, 0);
  if (!make_current(*out)) {
    destroy_context(*out);
    return "OSMesa could not make its GL context current";
  }
  if (const char* missing = gl::load(gl_proc); *missing) {
    destroy_context(*out);
    return std::string("OSMesa does not provide ") + missing;
  }
  api.get_string = reinterpret_cast<decltype(api.get_string)>(gl_proc("glGetString"));
  api.get_integerv = reinterpret_cast<decltype(api.get_integerv)>(gl_proc("glGetIntegerv"));
  api.pixel_store = reinterpret_cast<decltype(api.pixel_store)>(gl_proc("glPixelStorei"));
  api.read_pixels = reinterpret_cast<decltype(api.read_pixels)>(gl_proc("glReadPixels"));
  auto str = [](GLenum name) {
    const GLubyte* s = osmesa().get_string(name);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string();
  };
  out->renderer = str(GL_RENDERER);
  out->version = str(GL_VERSION);
  int major = 0, minor = 0;
  api.get_integerv(GL_MAJOR_VERSION, &major);
  api.get_integerv(GL_MINOR_VERSION, &minor);
  if (major * 10 + minor < 33) {
    std::string v = out->version;
    destroy_context(*out);
    return "OSMesa gave OpenGL " + v + "; rendering needs 3.3";
  }
  return "";
}

bool make_current(Context& context) {
  return osmesa().make_current(static_cast<OSMesaContext>(context.handle), context.surface.data(),
                               GL_UNSIGNED_BYTE, kSurface, kSurface) == GL_TRUE;
}

void read_pixels(int x, int y, int width, int height, uint8_t* out) {
  osmesa().pixel_store(GL_PACK_ALIGNMENT, 1);
  osmesa().read_pixels(x, y, width, height, GL_RGBA, GL_UNSIGNED_BYTE, out);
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
  if (context.handle) osmesa().destroy(static_cast<OSMesaContext>(context.handle));
  context.handle = nullptr;
  context.surface.clear();
}

}  // namespace render
