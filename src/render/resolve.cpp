// The multisample resolve of a tile into its slot of the atlas, as a draw of our own program
// instead of glBlitFramebuffer. The bytes are the blit's: llvmpipe resolves a blit with Mesa's
// util_make_fs_msaa_resolve, a shader that adds the samples in order starting from 0 and
// multiplies the sum by 1 / samples, and this one does the same operations in the same order.
// What differs is the cost of the first tile: llvmpipe rebuilds the blitter's shaders in every
// new context (about 60 ms of LLVM code generation on the bench machine), while a program of
// ours goes through its shader cache like the model's.
#include "render/resolve.h"

#include <string>

#include "render/gl.h"

namespace render {

namespace {

const char* kResolveVertex = R"(#version 330 core
void main() {
  // One triangle over the whole viewport: (-1, -1), (3, -1), (-1, 3).
  gl_Position = vec4(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0, 0.0, 1.0);
}
)";

// SAMPLES is defined before this text (the target's sample count, a power of two).
const char* kResolveFragment = R"(
uniform sampler2DMS u_tile;
uniform vec2 u_origin;  // the slot's lower left corner in the atlas, in pixels
out vec4 o_color;
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy - u_origin);
  vec4 sum = vec4(0.0);
  for (int i = 0; i < SAMPLES; ++i) sum += texelFetch(u_tile, p, i);
  o_color = sum * (1.0 / float(SAMPLES));
}
)";

}  // namespace

std::string make_resolve(int samples, Resolve* out) {
  const std::string fragment = "#version 330 core\n#define SAMPLES " + std::to_string(samples) + "\n" + kResolveFragment;
  if (std::string e = link_program(kResolveVertex, fragment.c_str(), &out->program); !e.empty()) return "resolve " + e;
  out->origin = glGetUniformLocation(out->program, "u_origin");
  glUseProgram(out->program);
  glUniform1i(glGetUniformLocation(out->program, "u_tile"), 0);
  glUseProgram(0);
  glGenVertexArrays(1, &out->vao);  // core profile draws need one, even without attributes
  return "";
}

void destroy_resolve(Resolve& r) {
  glDeleteProgram(r.program);
  glDeleteVertexArrays(1, &r.vao);
  r = Resolve{};
}

void resolve_tile(const Resolve& r, unsigned ms_texture, unsigned target_fbo, int x, int y, int width, int height) {
  glBindFramebuffer(GL_FRAMEBUFFER, target_fbo);
  glViewport(x, y, width, height);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glUseProgram(r.program);
  glUniform2f(r.origin, float(x), float(y));
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D_MULTISAMPLE, ms_texture);
  glBindVertexArray(r.vao);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
  glBindTexture(GL_TEXTURE_2D_MULTISAMPLE, 0);
}

}  // namespace render
