#include "driver.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <system_error>

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

namespace fuzz {

namespace {

const fs::path& work_dir() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("gb-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(d);
    fs::copy_file(fs::path(GB_FUZZ_SOURCE_DIR) / "ref.gltf", d / "ref.gltf", fs::copy_options::overwrite_existing);
    return d;
  }();
  return dir;
}

bool is_glb(std::string_view bytes) { return bytes.size() >= 4 && bytes.substr(0, 4) == "glTF"; }

std::string input_name(std::string_view bytes) { return is_glb(bytes) ? "in.glb" : "in.gltf"; }

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
  return s;
}

void write_bytes(const fs::path& p, std::string_view bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", p.c_str());
    std::abort();
  }
}

}  // namespace

std::string expand(const std::string& arg, const std::string& in) {
  std::string s = replace_all(arg, "{in}", in);
  s = replace_all(s, "{dir}", work_dir().string());
  return replace_all(s, "{ref}", (work_dir() / "ref.gltf").string());
}

std::string write_input(std::string_view bytes) {
  fs::path p = work_dir() / input_name(bytes);
  write_bytes(p, bytes);
  return p.string();
}

void clean() {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(work_dir(), ec))
    if (e.path().filename() != "ref.gltf") fs::remove_all(e.path(), ec);
}

namespace {

double cpu_seconds() {
  timespec t{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

double input_started = 0;
int report_fd = 2;  // a copy of stderr made before libFuzzer closes it

}  // namespace

void begin_input() { input_started = cpu_seconds(); }

void end_input() {
  static const double limit = [] {
    const char* s = std::getenv("GB_FUZZ_CPU_SECONDS");
    return s && std::atof(s) > 0 ? std::atof(s) : 1.0;
  }();
  const double took = cpu_seconds() - input_started;
  if (took <= limit) return;
  char line[160];
  std::snprintf(line, sizeof line, "fuzz: the input took %.2f s of CPU, more than the %.2f s an input may take", took, limit);
  report(line);
  std::abort();
}

void report(const std::string& line) {
  const std::string text = line + "\n";
  if (::write(report_fd, text.data(), text.size()) < 0) return;
}

void export_case(std::string_view input, std::string_view file, const std::vector<Command>& commands) {
  const char* stem = std::getenv("GB_FUZZ_EXPORT");
  if (!stem || !*stem) return;
  write_bytes(std::string(stem) + ".input", input);
  write_bytes(std::string(stem) + (is_glb(file) ? ".glb" : ".gltf"), file);
  nlohmann::ordered_json j = {{"input", input_name(file)}, {"commands", commands}};
  write_bytes(std::string(stem) + ".json", j.dump(1) + "\n");
}

}  // namespace fuzz

// libFuzzer calls this once before parsing its flags. Unless the run says otherwise, the commands'
// own stdout and stderr go to /dev/null (-close_fd_mask=3: libFuzzer and the sanitizers keep a
// copy of stderr for their reports), so a run of millions of inputs does not print millions of
// error lines.
extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  fuzz::report_fd = ::dup(2);  // libFuzzer closes 2 later (-close_fd_mask)
  bool given = std::getenv("GB_FUZZ_VERBOSE") != nullptr;
  for (int i = 1; i < *argc; ++i) given = given || std::strncmp((*argv)[i], "-close_fd_mask=", 15) == 0;
  if (!given) {
    static std::vector<char*> args((*argv), (*argv) + *argc);
    static char mask[] = "-close_fd_mask=3";
    args.insert(args.begin() + 1, mask);
    args.push_back(nullptr);
    *argv = args.data();
    *argc = int(args.size()) - 1;
  }
  fuzz::work_dir();
  std::atexit([] {
    std::error_code ec;
    fs::remove_all(fuzz::work_dir(), ec);
  });
  return 0;
}
