#pragma once
// Each command lives in its own src/cli/<name>.cpp and registers itself here, so main() stays a
// dispatcher and a new command touches no other file.
#include <string>

#include <CLI/CLI.hpp>

namespace cli {

// Exit codes shared by every command (documented in docs/cli.md).
enum Exit { kOk = 0, kInputError = 1, kUsageError = 2 };

// A command adds its subcommand to app; its callback stores the exit code in *exit_code.
// Callbacks report bad input by throwing io::Error (exit 1) and bad usage by throwing
// CLI::ValidationError or cli::UsageError (exit 2).
using AddCommand = void (*)(CLI::App& app, int* exit_code);

struct Command {
  Command(int order, AddCommand add);  // order: place in --help (inspect 10, bake 20, ...)
};

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Parses argv (argv[0] is the program name), runs the command, returns its exit code. Every error
// is caught and printed as one line on stderr; nothing calls exit().
int run(int argc, const char* const* argv);

}  // namespace cli
