#include "driver.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

#include <nlohmann/json.hpp>

#include "cli/command.h"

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

std::string expand(const std::string& arg, const std::string& in) {
  std::string s = replace_all(arg, "{in}", in);
  s = replace_all(s, "{dir}", work_dir().string());
  return replace_all(s, "{ref}", (work_dir() / "ref.gltf").string());
}

void write_bytes(const fs::path& p, std::string_view bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", p.c_str());
    std::abort();
  }
}

// The commands' stderr goes to a memfd for the length of one command, so the driver can check the
// message (libFuzzer and the sanitizers report through their own copy of stderr).
struct Capture {
  int fd = ::memfd_create("gb-fuzz-stderr", MFD_CLOEXEC);
  int saved = -1;
  void begin() {
    std::fflush(stderr);
    ::ftruncate(fd, 0);
    ::lseek(fd, 0, SEEK_SET);
    saved = ::dup(2);
    ::dup2(fd, 2);
  }
  std::string end() {
    std::fflush(stderr);
    ::dup2(saved, 2);
    ::close(saved);
    std::string text(size_t(std::min<off_t>(::lseek(fd, 0, SEEK_CUR), 1 << 16)), '\0');
    if (::pread(fd, text.data(), text.size(), 0) != ssize_t(text.size())) text.clear();
    if (std::getenv("GB_FUZZ_VERBOSE")) std::fputs(text.c_str(), stderr);
    return text;
  }
};

// What the suite asserts of every command (tests/cli/test_fuzz_regressions.py), checked here so
// the fuzzer stops at the first input that breaks it: a documented exit code, and a failure
// explained by one line of gltf-bake's own, never an internal error.
void check_outcome(const Command& c, int rc, const std::string& err) {
  const char* problem = nullptr;
  if (rc != cli::kOk && rc != cli::kInputError && rc != cli::kUsageError) problem = "an exit code outside 0, 1, 2";
  else if (err.find("internal error") != std::string::npos) problem = "an internal error";
  else if (rc != cli::kOk && !(c[0] == "diff" && rc == 1) && err.rfind("gltf-bake: ", 0) != 0)
    problem = "a failure without a message";  // diff's 1 means "they differ", on stdout
  if (!problem) return;
  std::string line;
  for (const std::string& a : c) line += " " + a;
  std::fprintf(stderr, "fuzz: gltf-bake%s gave %s (exit %d): %s\n", line.c_str(), problem, rc, err.c_str());
  std::abort();
}

}  // namespace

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

void export_case(std::string_view input, std::string_view file, const std::vector<Command>& commands) {
  const char* stem = std::getenv("GB_FUZZ_EXPORT");
  if (!stem || !*stem) return;
  write_bytes(std::string(stem) + ".input", input);
  write_bytes(std::string(stem) + (is_glb(file) ? ".glb" : ".gltf"), file);
  nlohmann::ordered_json j = {{"input", input_name(file)}, {"commands", commands}};
  write_bytes(std::string(stem) + ".json", j.dump(1) + "\n");
}

void run_commands(std::string_view input, std::string_view file, const std::vector<Command>& commands) {
  export_case(input, file, commands);
  const std::string in = write_input(file);
  for (const Command& c : commands) {
    std::vector<std::string> args{"gltf-bake"};
    for (const std::string& a : c) args.push_back(expand(a, in));
    std::vector<const char*> argv;
    for (const std::string& a : args) argv.push_back(a.c_str());
    argv.push_back(nullptr);
    static Capture capture;
    capture.begin();
    int rc = cli::run(int(args.size()), argv.data());
    check_outcome(c, rc, capture.end());
    std::fflush(stdout);
  }
  clean();
}

}  // namespace fuzz

// The one known leak, until it is fixed where it is: `render` registers its flags in an Args made
// with new and never freed ("lives as long as the process"), 1440 bytes per cli::run call now that
// cli::run is a function. Every other leak still fails the run.
extern "C" const char* __lsan_default_suppressions() { return "leak:src/cli/render.cpp\n"; }

// libFuzzer calls this once before parsing its flags. Unless the run says otherwise, the commands'
// own stdout and stderr go to /dev/null (-close_fd_mask=3: libFuzzer and the sanitizers keep a
// copy of stderr for their reports), so a run of millions of inputs does not print millions of
// error lines.
extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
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
