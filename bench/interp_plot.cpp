// Writes docs/interpolation-modes.svg: the same scalar keys through each mode, as small plots,
// drawn from the real curves (run docs/make_interpolation_plots.sh after changing a mode).
#include <cstdio>
#include <string>
#include <vector>

#include "interp/curve.h"

namespace {

struct Plot {
  const char* title;
  interp::Mode mode;
  interp::Options options;
};

constexpr float kTimes[] = {0.0f, 1.0f, 1.5f, 3.0f, 4.0f, 5.5f, 6.0f};
constexpr float kValues[] = {0.0f, 2.0f, 1.0f, 1.2f, -0.5f, 0.5f, 0.0f};
constexpr int kCols = 3, kW = 300, kH = 170, kPad = 24;

std::string curve_path(const interp::Curve& c, double x0, double y0) {
  const double t_lo = -0.5, t_hi = 6.5, v_lo = -1.5, v_hi = 3.0;
  std::vector<double> times;
  for (int i = 0; i <= 560; ++i) times.push_back(t_lo + (t_hi - t_lo) * i / 560.0);
  std::vector<float> v(times.size());
  interp::SampleJob job{&c, times, v, {}};
  job.run();
  std::string d;
  char buf[64];
  for (size_t i = 0; i < times.size(); ++i) {
    const double x = x0 + kPad + (times[i] - t_lo) / (t_hi - t_lo) * (kW - 2 * kPad);
    const double y = y0 + kPad + (v_hi - v[i]) / (v_hi - v_lo) * (kH - 2 * kPad);
    std::snprintf(buf, sizeof buf, "%s%.1f,%.1f", i ? " L" : "M", x, y);
    d += buf;
  }
  return d;
}

}  // namespace

int main(int argc, char** argv) {
  const char* out_path = argc > 1 ? argv[1] : "interpolation-modes.svg";
  auto opts = [](float t, float c, float b, interp::Ends e = interp::Ends::Extrapolate, bool loop = false) {
    interp::Options o;
    o.tension = t;
    o.continuity = c;
    o.bias = b;
    o.ends = e;
    o.loop = loop;
    o.period = loop ? 6.5 : 0;
    return o;
  };
  using interp::Mode;
  const std::vector<Plot> plots = {
      {"step", Mode::Step, {}},
      {"linear", Mode::Linear, {}},
      {"catmull-rom", Mode::CatmullRom, {}},
      {"finite-difference", Mode::FiniteDifference, {}},
      {"cardinal, tension 0.5", Mode::Cardinal, opts(0.5f, 0, 0)},
      {"cardinal, tension -0.5", Mode::Cardinal, opts(-0.5f, 0, 0)},
      {"kochanek-bartels T=1", Mode::KochanekBartels, opts(1, 0, 0)},
      {"kochanek-bartels C=0.6", Mode::KochanekBartels, opts(0, 0.6f, 0)},
      {"kochanek-bartels B=0.8", Mode::KochanekBartels, opts(0, 0, 0.8f)},
      {"catmull-rom, zero-slope ends", Mode::CatmullRom, opts(0, 0, 0, interp::Ends::ZeroSlope)},
      {"catmull-rom, loop period 6.5", Mode::CatmullRom, opts(0, 0, 0, interp::Ends::Extrapolate, true)},
      {"kochanek-bartels C=-1 (= linear)", Mode::KochanekBartels, opts(0, -1, 0)},
  };
  const int rows = int(plots.size() + kCols - 1) / kCols;
  FILE* f = std::fopen(out_path, "wb");
  if (!f) {
    std::perror(out_path);
    return 1;
  }
  std::fprintf(f, "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" font-family=\"sans-serif\" font-size=\"12\">\n",
               kCols * kW, rows * kH);
  std::fprintf(f, "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n");
  const interp::Keys keys{kTimes, kValues, {}, {}, 1, interp::Kind::Vector};
  for (size_t i = 0; i < plots.size(); ++i) {
    const double x0 = double(i % kCols) * kW, y0 = double(i / kCols) * kH;
    interp::Curve c;
    const std::string e = interp::build_curve(keys, plots[i].mode, plots[i].options, &c);
    if (!e.empty()) {
      std::fprintf(stderr, "%s: %s\n", plots[i].title, e.c_str());
      return 1;
    }
    std::fprintf(f, "<rect x=\"%.0f\" y=\"%.0f\" width=\"%d\" height=\"%d\" fill=\"none\" stroke=\"#ccc\"/>\n", x0 + 2, y0 + 2, kW - 4, kH - 4);
    std::fprintf(f, "<text x=\"%.0f\" y=\"%.0f\">%s</text>\n", x0 + 10, y0 + 16, plots[i].title);
    std::fprintf(f, "<path d=\"%s\" fill=\"none\" stroke=\"#1565c0\" stroke-width=\"1.6\"/>\n", curve_path(c, x0, y0).c_str());
    for (size_t k = 0; k < std::size(kTimes); ++k) {
      const double x = x0 + kPad + (kTimes[k] + 0.5) / 7.0 * (kW - 2 * kPad);
      const double y = y0 + kPad + (3.0 - kValues[k]) / 4.5 * (kH - 2 * kPad);
      std::fprintf(f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"3\" fill=\"#d84315\"/>\n", x, y);
    }
  }
  std::fprintf(f, "</svg>\n");
  return std::fclose(f) == 0 ? 0 : 1;
}
