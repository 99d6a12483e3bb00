#pragma once
// Hand-built test files: tests write the exact bytes they expect the loader to read, so expected
// values come from the spec's formulas, not from the code under test.
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "io/document.h"

namespace testfiles {

namespace fs = std::filesystem;

// A folder of this test process's own (tests of different rooms run in parallel).
inline fs::path temp_dir() {
  fs::path d = fs::temp_directory_path() / ("gb_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

// Appends v's bytes (little-endian on every machine we build on).
template <typename T>
void put(std::vector<uint8_t>& b, T v) {
  uint8_t raw[sizeof(T)];
  std::memcpy(raw, &v, sizeof(T));
  b.insert(b.end(), raw, raw + sizeof(T));
}

inline std::string write_text(const std::string& name, const std::string& text) {
  fs::path p = temp_dir() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

inline void write_bytes(const fs::path& p, const std::vector<uint8_t>& b) {
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), b.size());
}

// A minimal document around one buffer, written beside it as NAME.bin.
inline std::string write_gltf(const std::string& name, io::Json j, const std::vector<uint8_t>& bin) {
  write_bytes(temp_dir() / (name + ".bin"), bin);
  j["asset"] = {{"version", "2.0"}};
  j["buffers"] = io::Json::array({{{"uri", name + ".bin"}, {"byteLength", bin.size()}}});
  return write_text(name + ".gltf", j.dump());
}

}  // namespace testfiles
