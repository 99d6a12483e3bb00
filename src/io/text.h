#pragma once
// Numbers as gltf-bake prints them, in one place so every message, CSV, JSON and report agrees.
// snprintf formats in the "C" locale, which gltf-bake never changes.
#include <cstdio>
#include <cstdlib>
#include <string>

namespace io {

// %.{digits}g: 9 digits round-trip every float, 6 read well in messages.
inline std::string number(double v, int digits = 9) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

// %.{decimals}f: times in titles and labels.
inline std::string fixed(double v, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// v rounded to `digits` significant digits, as a double: JSON output that stays stable across
// compilers' last-bit differences (9 digits keep every float).
inline double rounded(double v, int digits = 9) { return std::strtod(number(v, digits).c_str(), nullptr); }

}  // namespace io
