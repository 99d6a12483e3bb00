// gltf-bake: one executable, one subcommand per file in src/cli/.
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

}  // namespace cli

int main(int argc, char** argv) {
  CLI::App app{"gltf-bake: reinterpret, loop, bake and look at glTF 2.0 animations", "gltf-bake"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("gltf-bake ") + GLTF_BAKE_VERSION);
  app.set_help_all_flag("--help-all", "Print help for every command");

  int exit_code = cli::kOk;
  auto& list = cli::commands();
  std::sort(list.begin(), list.end(), [](auto& a, auto& b) { return a.first < b.first; });
  for (auto& [order, add] : list) add(app, &exit_code);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are ParseErrors with exit code 0; everything else is a usage error.
    int rc = app.exit(e);
    return rc == 0 ? cli::kOk : cli::kUsageError;
  } catch (const cli::UsageError& e) {
    std::fprintf(stderr, "gltf-bake: %s\n", e.what());
    return cli::kUsageError;
  } catch (const io::Error& e) {
    std::fprintf(stderr, "gltf-bake: %s\n", e.what());
    return cli::kInputError;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "gltf-bake: out of memory\n");
    return cli::kInputError;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gltf-bake: internal error: %s\n", e.what());
    return cli::kInputError;
  }
  return exit_code;
}
