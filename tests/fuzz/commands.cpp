// run_commands: command lines through cli::run in-process, their stderr captured and checked
// (driver.h). Only the targets that run the CLI link this file, and with it CLI11 and every command.
#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "cli/command.h"
#include "driver.h"

namespace fuzz {

namespace {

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
// cli prints an internal error as "gltf-bake: [FILE: ]internal error...". Searched for anywhere, the
// words match a message that quotes the input (a JSON syntax error shows the text it stopped at).
bool internal_error(const std::string& err, const std::string& in) {
  size_t at = 0;
  while (at < err.size()) {
    size_t end = err.find('\n', at);
    if (end == std::string::npos) end = err.size();
    std::string_view line(err.data() + at, end - at);
    at = end + 1;
    if (!line.starts_with("gltf-bake: ")) continue;
    line.remove_prefix(11);
    if (line.starts_with(in + ": ")) line.remove_prefix(in.size() + 2);
    if (line.starts_with("internal error")) return true;
  }
  return false;
}

void check_outcome(const Command& c, const std::string& in, int rc, const std::string& err) {
  const char* problem = nullptr;
  if (rc != cli::kOk && rc != cli::kInputError && rc != cli::kUsageError) problem = "an exit code outside 0, 1, 2";
  else if (internal_error(err, in)) problem = "an internal error";
  else if (rc != cli::kOk && !(c[0] == "diff" && rc == 1) && err.rfind("gltf-bake: ", 0) != 0)
    problem = "a failure without a message";  // diff's 1 means "they differ", on stdout
  if (!problem) return;
  std::string line;
  for (const std::string& a : c) line += " " + a;
  report("fuzz: gltf-bake" + line + " gave " + problem + " (exit " + std::to_string(rc) + "): " + err);
  std::abort();
}

}  // namespace

void run_commands(std::string_view input, std::string_view file, const std::vector<Command>& commands) {
  begin_input();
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
    check_outcome(c, in, rc, capture.end());
    std::fflush(stdout);
  }
  clean();
  end_input();
}

}  // namespace fuzz
