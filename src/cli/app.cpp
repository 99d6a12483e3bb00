// The command line as a function: main() calls it, and so do in-process callers (the fuzz targets
// under tests/fuzz/), which is why it returns an exit code instead of calling exit().
#include <algorithm>
#include <cstdio>
#include <utility>
#include <vector>

#include "cli/command.h"
#include "io/error.h"

namespace cli {

static std::vector<std::pair<int, AddCommand>>& commands() {
  static std::vector<std::pair<int, AddCommand>> list;
  return list;
}

Command::Command(int order, AddCommand add) { commands().emplace_back(order, add); }

int run(int argc, const char* const* argv) {
  CLI::App app{"gltf-bake: reinterpret, loop, bake and look at glTF 2.0 animations", "gltf-bake"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("gltf-bake ") + GLTF_BAKE_VERSION);
  app.set_help_all_flag("--help-all", "Print help for every command");

  int exit_code = kOk;
  auto list = commands();
  std::stable_sort(list.begin(), list.end(), [](auto& a, auto& b) { return a.first < b.first; });
  for (auto& [order, add] : list) add(app, &exit_code);

  // diff's trouble exit is 2, as with diff(1) and cmp(1), where 1 means "they differ".
  auto trouble = [&app] { return app.got_subcommand("diff") ? kUsageError : kInputError; };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are ParseErrors with exit code 0; everything else is a usage error.
    int rc = app.exit(e);
    return rc == 0 ? kOk : kUsageError;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "gltf-bake: %s\n", e.what());
    return kUsageError;
  } catch (const io::Error& e) {
    std::fprintf(stderr, "gltf-bake: %s\n", e.what());
    return trouble();
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "gltf-bake: out of memory\n");
    return trouble();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gltf-bake: internal error: %s\n", e.what());
    return trouble();
  }
  return exit_code;
}

}  // namespace cli
