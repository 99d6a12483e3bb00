#pragma once
// The off-screen GL context, kept apart from drawing so that the backend can change: OSMesa now
// (gone from upstream Mesa since 25.1), an EGL surfaceless llvmpipe context later. Drawing only
// needs a current GL 3.3 core context; it renders into its own framebuffer objects, so the
// context's own surface is a token one.
#include <cstdint>
#include <string>
#include <vector>

namespace render {

struct Context {
  void* handle = nullptr;         // the backend's context (OSMesaContext)
  std::vector<uint8_t> surface;   // OSMesa's colour buffer; drawing never uses it
  std::string renderer;           // GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
  std::string version;            // GL_VERSION
  bool core = false;              // a core profile context (false: the OSMesaCreateContextExt fallback)
};

// Creates a context and makes it current. Returns "" or a one-line reason, e.g. a GALLIUM_DRIVER
// value that would crash OSMesa, refused before anything is tried.
std::string create_context(Context* out);
bool make_current(Context& context);
// Reads the bound read framebuffer's RGBA8 pixels, top row first, into out (width * height * 4).
void read_pixels(int x, int y, int width, int height, uint8_t* out);
void destroy_context(Context& context);

}  // namespace render
