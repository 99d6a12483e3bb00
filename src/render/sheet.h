#pragma once
// Contact-sheet pieces: an RGBA image, rectangles and stb_easy_font labels drawn on the CPU (so
// they are the same bytes everywhere), and PNG output through stb_image_write.
#include <cstdint>
#include <string>
#include <vector>

namespace render {

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;  // top row first
};

struct Rgba {
  uint8_t r = 0, g = 0, b = 0, a = 255;
};

Image make_image(int width, int height, Rgba fill);
// Blends c over the rectangle (clipped to the image), by c.a.
void fill_rect(Image& image, int x, int y, int w, int h, Rgba c);
// Copies the w * h block of src at (sx, sy) to (x, y), clipped to both images.
void blit(Image& image, int x, int y, const Image& src, int sx, int sy, int w, int h);

// stb_easy_font text with its top-left at (x, y), each font pixel drawn as scale * scale.
void draw_text(Image& image, int x, int y, const std::string& text, int scale, Rgba c);
int text_width(const std::string& text, int scale);
int text_height(int scale);  // one line

// Parses "#rgb", "#rrggbb", "#rrggbbaa" (the '#' optional), "r,g,b[,a]" in 0..255, or a name
// (white, black, gray/grey, transparent). Returns false on anything else.
bool parse_color(const std::string& text, Rgba* out);

// Encodes PNG (stb_image_write, fixed settings, so the same image gives the same bytes).
std::vector<uint8_t> encode_png(const Image& image);

}  // namespace render
