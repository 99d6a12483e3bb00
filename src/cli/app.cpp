// The command line as a function: main() calls it, and so do in-process callers (the fuzz targets
// under tests/fuzz/), which is why it returns an exit code instead of calling exit().
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <utility>
#include <vector>

#include "cli/command.h"
#include "cli/common.h"
#include "io/error.h"
#include "io/output.h"

namespace cli {

static std::vector<std::pair<int, AddCommand>>& commands() {
  static std::vector<std::pair<int, AddCommand>> list;
  return list;
}

Command::Command(int order, AddCommand add) { commands().emplace_back(order, add); }

namespace {

std::vector<std::string> command_names(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) names.push_back(sub->get_name());
  return names;
}

std::vector<std::string> option_names(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::Option* o : app.get_options()) {
    for (const std::string& n : o->get_lnames()) names.push_back("--" + n);
    for (const std::string& n : o->get_snames()) names.push_back("-" + n);
  }
  return names;
}

// "gltf-bake help [COMMAND]" is "gltf-bake [COMMAND] --help"; an unknown command gets the
// nearest name. Returns the arguments to parse (argv[0] kept).
std::vector<std::string> rewrite_arguments(const CLI::App& app, int argc, const char* const* argv) {
  std::vector<std::string> args(argv, argv + argc);
  const std::vector<std::string> names = command_names(app);
  auto known = [&](const std::string& s) { return std::find(names.begin(), names.end(), s) != names.end(); };
  if (args.size() >= 2 && args[1] == "help") {
    if (args.size() > 3) throw UsageError("help takes one command name: gltf-bake help COMMAND");
    std::vector<std::string> out{args[0]};
    if (args.size() == 3) out.push_back(args[2]);
    out.push_back("--help");
    args = out;
  }
  if (args.size() >= 2 && args[1].empty()) throw UsageError("unknown command ''");
  if (args.size() >= 2 && args[1][0] != '-' && !known(args[1])) {
    std::string hint = did_you_mean(args[1], names);
    if (hint.empty() && args[1] != "help") hint = " (commands: " + list_or(names) + ")";
    throw UsageError("unknown command '" + args[1] + "'" + hint);
  }
  if (args.size() == 1) throw UsageError("a command is required: " + list_or(names) + " (gltf-bake --help tells more)");
  return args;
}

// The first argument CLI11 did not take, as "unknown option '--fsp' for 'bake'; did you mean
// '--fps'?"; "" when the leftovers are not options (CLI11's own message says it then).
std::string unknown_option(CLI::App& app) {
  std::vector<CLI::App*> apps{&app};
  for (CLI::App* sub : app.get_subcommands()) apps.push_back(sub);
  for (CLI::App* where : apps)
    for (const std::string& extra : where->remaining(false)) {
      if (extra.size() < 2 || extra[0] != '-' || extra == "-") continue;
      const std::string name = extra.substr(0, extra.find('='));
      std::string hint = did_you_mean(name, option_names(*where));
      if (where == &app) {
        // An option of a command, given before the command's name: say where it goes.
        std::vector<CLI::App*> subs = app.get_subcommands();
        for (CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) subs.push_back(sub);
        for (CLI::App* sub : subs)
          if (nearest(name, option_names(*sub)) == name) {
            hint = "; it belongs after a command (gltf-bake " + sub->get_name() + " ... " + name + ")";
            break;
          }
      }
      const std::string cmd = where == &app ? "" : " for '" + where->get_name() + "'";
      if (hint.empty()) hint = " (see gltf-bake " + (where == &app ? std::string() : where->get_name() + " ") + "--help)";
      return "unknown option '" + name + "'" + cmd + hint;
    }
  return "";
}

}  // namespace

int run(int argc, const char* const* argv) {
  // A file-size limit (ulimit -f) makes write() fail with EFBIG, reported as one line, instead of
  // killing the process with SIGXFSZ and leaving a temporary behind.
  std::signal(SIGXFSZ, SIG_IGN);
  // Every command syncs what it writes unless its own --no-sync says otherwise (a process that
  // runs several commands, as the fuzz targets do, starts each from the default).
  io::set_sync(true);

  CLI::App app{"gltf-bake: reinterpret, loop, bake and look at glTF 2.0 animations", "gltf-bake"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("gltf-bake ") + GLTF_BAKE_VERSION);
  app.set_help_all_flag("--help-all", "Print help for every command");
  app.footer(
      "Examples:\n"
      "    gltf-bake inspect walk.glb                           what the animations are\n"
      "    gltf-bake bake walk.glb -o walk30.glb --fps 30       bake at 30 fps\n"
      "    gltf-bake bake assets/*.glb --out-dir baked -j 4     many files in one process\n"
      "    gltf-bake render walk.glb -o walk.png                contact sheet\n"
      "    gltf-bake help bake                                  the same as gltf-bake bake --help\n"
      "Exit codes: 0 success, 1 an input that cannot be read, 2 a usage error (diff: 1 = they differ).");

  int exit_code = kOk;
  auto list = commands();
  std::stable_sort(list.begin(), list.end(), [](auto& a, auto& b) { return a.first < b.first; });
  for (auto& [order, add] : list) add(app, &exit_code);

  // diff's trouble exit is 2, as with diff(1) and cmp(1), where 1 means "they differ".
  auto trouble = [&app] { return app.got_subcommand("diff") ? kUsageError : kInputError; };
  try {
    std::vector<std::string> args = rewrite_arguments(app, argc, argv);
    std::reverse(args.begin(), args.end());
    args.pop_back();  // the program name
    app.parse(std::move(args));
  } catch (const CLI::ParseError& e) {
    // --help and --version are ParseErrors with exit code 0; everything else is a usage error,
    // an unknown option first (CLI11 checks required arguments before leftovers).
    if (e.get_exit_code() != 0)
      if (const std::string message = unknown_option(app); !message.empty()) {
        std::fprintf(stderr, "gltf-bake: %s\n", message.c_str());
        return kUsageError;
      }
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
