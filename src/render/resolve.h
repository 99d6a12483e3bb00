#pragma once
// Resolving a multisampled tile into its slot of the atlas with a program of our own, the same
// bytes as glBlitFramebuffer's resolve on llvmpipe (see resolve.cpp for why). Needs a current
// GL 3.3 context.
#include <string>

namespace render {

struct Resolve {
  unsigned program = 0, vao = 0;
  int origin = -1;  // uniform location
};

// Compiles the program for a target of `samples` samples. Returns "" or the GL problem.
std::string make_resolve(int samples, Resolve* out);
void destroy_resolve(Resolve& r);

// Averages the samples of ms_texture (a GL_TEXTURE_2D_MULTISAMPLE of width x height) into the
// rectangle at (x, y) of target_fbo. Leaves depth test, blending and culling off.
void resolve_tile(const Resolve& r, unsigned ms_texture, unsigned target_fbo, int x, int y, int width, int height);

}  // namespace render
