#pragma once
// Each command lives in its own src/cli/<name>.cpp and registers itself here, so main() stays a
// dispatcher and a new command touches no other file.
#include <string>

#include <CLI/CLI.hpp>

#include "io/error.h"

namespace cli {

// Exit codes shared by every command (documented in docs/cli.md).
enum Exit { kOk = 0, kInputError = 1, kUsageError = 2 };

// A command adds its subcommand to app; its callback stores the exit code in *exit_code.
// Callbacks follow the error convention of io/error.h: bad input throws io::Error (exit 1), bad
// usage io::UsageError or CLI11's own parse errors (exit 2); cli::run catches and prints.
using AddCommand = void (*)(CLI::App& app, int* exit_code);

struct Command {
  Command(int order, AddCommand add);  // order: place in --help (inspect 10, bake 20, ...)
};

using io::UsageError;

// Parses argv (argv[0] is the program name), runs the command, returns its exit code. Every error
// is caught and printed as one line on stderr; nothing calls exit().
int run(int argc, const char* const* argv);

}  // namespace cli
