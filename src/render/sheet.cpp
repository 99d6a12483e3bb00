#include "render/sheet.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string_view>

#include <unistd.h>

#include <stb_image_write.h>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#include <stb_easy_font.h>
#pragma GCC diagnostic pop

namespace render {

Image make_image(int width, int height, Rgba fill) {
  Image im;
  im.width = width;
  im.height = height;
  im.rgba.resize(size_t(width) * height * 4);
  for (size_t i = 0; i < im.rgba.size(); i += 4) {
    im.rgba[i] = fill.r;
    im.rgba[i + 1] = fill.g;
    im.rgba[i + 2] = fill.b;
    im.rgba[i + 3] = fill.a;
  }
  return im;
}

void fill_rect(Image& im, int x, int y, int w, int h, Rgba c) {
  const int x0 = std::max(x, 0), y0 = std::max(y, 0);
  const int x1 = std::min(x + w, im.width), y1 = std::min(y + h, im.height);
  const int a = c.a;
  for (int j = y0; j < y1; ++j) {
    uint8_t* p = im.rgba.data() + (size_t(j) * im.width + x0) * 4;
    for (int i = x0; i < x1; ++i, p += 4) {
      // Source-over with integer rounding: out = (c * a + dst * (255 - a)) / 255.
      p[0] = uint8_t((c.r * a + p[0] * (255 - a) + 127) / 255);
      p[1] = uint8_t((c.g * a + p[1] * (255 - a) + 127) / 255);
      p[2] = uint8_t((c.b * a + p[2] * (255 - a) + 127) / 255);
      p[3] = uint8_t(a + (p[3] * (255 - a) + 127) / 255);
    }
  }
}

void blit(Image& im, int x, int y, const Image& src, int sx, int sy, int w, int h) {
  // Clip the block to the source, then to the destination, moving both corners together.
  const int l = std::max({0, -sx, -x}), t = std::max({0, -sy, -y});
  const int r = std::min({w, src.width - sx, im.width - x}), b = std::min({h, src.height - sy, im.height - y});
  if (l >= r) return;
  for (int j = t; j < b; ++j)
    std::memcpy(im.rgba.data() + (size_t(y + j) * im.width + x + l) * 4,
                src.rgba.data() + (size_t(sy + j) * src.width + sx + l) * 4, size_t(r - l) * 4);
}

// stb_easy_font has glyphs for printable ASCII only and indexes its table with (c - 32): every
// other byte would read outside it. Each UTF-8 sequence or control byte becomes one '?'.
static std::string printable(const std::string& text) {
  std::string s;
  for (size_t i = 0; i < text.size(); ++i) {
    unsigned char c = uint8_t(text[i]);
    if (c == '\n' || (c >= 32 && c < 127)) {
      s += char(c);
    } else {
      s += '?';
      while (c >= 0xC0 && i + 1 < text.size() && (uint8_t(text[i + 1]) & 0xC0) == 0x80) ++i;
    }
  }
  return s;
}

void draw_text(Image& im, int x, int y, const std::string& text, int scale, Rgba c) {
  // stb_easy_font emits axis-aligned quads (4 vertices of 16 bytes); about 270 bytes per character.
  std::vector<char> buf(text.size() * 300 + 64);
  std::string s = printable(text);
  unsigned char col[4] = {c.r, c.g, c.b, c.a};
  const int quads = stb_easy_font_print(0, 0, s.data(), col, buf.data(), int(buf.size()));
  for (int q = 0; q < quads; ++q) {
    float v[4][4];
    std::memcpy(v, buf.data() + q * 64, 64);
    const float qx0 = std::min({v[0][0], v[1][0], v[2][0], v[3][0]});
    const float qx1 = std::max({v[0][0], v[1][0], v[2][0], v[3][0]});
    const float qy0 = std::min({v[0][1], v[1][1], v[2][1], v[3][1]});
    const float qy1 = std::max({v[0][1], v[1][1], v[2][1], v[3][1]});
    const int px = x + int(qx0 * scale), py = y + int(qy0 * scale);
    fill_rect(im, px, py, int((qx1 - qx0) * scale), int((qy1 - qy0) * scale), c);
  }
}

int text_width(const std::string& text, int scale) {
  std::string s = printable(text);
  return stb_easy_font_width(s.data()) * scale;
}

int text_height(int scale) {
  char probe[] = "Ag";
  return stb_easy_font_height(probe) * scale;
}

bool parse_color(const std::string& text, Rgba* out) {
  std::string t;
  for (char ch : text) t += char(std::tolower(static_cast<unsigned char>(ch)));
  if (t == "white") { *out = {255, 255, 255, 255}; return true; }
  if (t == "black") { *out = {0, 0, 0, 255}; return true; }
  if (t == "gray" || t == "grey") { *out = {128, 128, 128, 255}; return true; }
  if (t == "transparent") { *out = {0, 0, 0, 0}; return true; }
  if (t.find(',') != std::string::npos) {
    int v[4] = {0, 0, 0, 255}, n = 0;
    size_t pos = 0;
    while (n < 4 && pos <= t.size()) {
      size_t end = t.find(',', pos);
      if (end == std::string::npos) end = t.size();
      std::string part = t.substr(pos, end - pos);
      if (part.empty() || part.size() > 3 || !std::all_of(part.begin(), part.end(), ::isdigit)) return false;
      v[n] = std::stoi(part);
      if (v[n] > 255) return false;
      ++n;
      pos = end + 1;
      if (end == t.size()) break;
    }
    if ((n != 3 && n != 4) || pos < t.size()) return false;
    *out = {uint8_t(v[0]), uint8_t(v[1]), uint8_t(v[2]), uint8_t(v[3])};
    return true;
  }
  std::string_view h = t;
  if (!h.empty() && h[0] == '#') h.remove_prefix(1);
  if (h.empty() || !std::all_of(h.begin(), h.end(), ::isxdigit)) return false;
  auto hex = [](char ch) { return ch <= '9' ? ch - '0' : ch - 'a' + 10; };
  if (h.size() == 3) {
    *out = {uint8_t(hex(h[0]) * 17), uint8_t(hex(h[1]) * 17), uint8_t(hex(h[2]) * 17), 255};
    return true;
  }
  if (h.size() != 6 && h.size() != 8) return false;
  uint8_t b[4] = {0, 0, 0, 255};
  for (size_t i = 0; i < h.size() / 2; ++i) b[i] = uint8_t(hex(h[2 * i]) * 16 + hex(h[2 * i + 1]));
  *out = {b[0], b[1], b[2], b[3]};
  return true;
}

std::vector<uint8_t> encode_png(const Image& im) {
  std::vector<uint8_t> out;
  stbi_write_png_to_func(
      [](void* ctx, void* data, int size) {
        auto* o = static_cast<std::vector<uint8_t>*>(ctx);
        o->insert(o->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
      },
      &out, im.width, im.height, 4, im.rgba.data(), im.width * 4);
  return out;
}

}  // namespace render
