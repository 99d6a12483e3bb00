#pragma once
// What every fuzz target shares: a folder of this process's own, the fuzz input written there as a
// file, command lines run in-process through cli::run (commands.cpp, linked only into the targets
// that run the CLI), the export of a case as the files a regression replays, and the CPU time
// limit of an input (tests/fuzz/README.md).
//
// A command line names its files by placeholders, so the same line runs here, in the export and in
// tests/cli/test_fuzz_regressions.py: {in} the input file, {dir} the folder it is in (outputs go
// there), {ref} a small valid asset (tests/fuzz/ref.gltf) that diff compares against.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace fuzz {

using Command = std::vector<std::string>;

// The input as this process's {in} file: in.glb when it starts with the GLB magic, else in.gltf
// (the loader goes by the magic; the name only reads better). Returns its path.
std::string write_input(std::string_view bytes);

// A command line's argument with its placeholders replaced ({in} by `in`).
std::string expand(const std::string& arg, const std::string& in);

// Runs each command (placeholders replaced) through cli::run on `file` (the fuzz input, or the
// part of it after the option bytes), checks each outcome, then empties the folder of what they
// wrote. With GB_FUZZ_EXPORT=PATH/STEM in the environment it first writes STEM.gltf or STEM.glb
// (the file), STEM.json (the command lines) and STEM.input (the fuzz input as it came), the
// files of tests/fuzz/regressions/TARGET/.
void run_commands(std::string_view input, std::string_view file, const std::vector<Command>& commands);

// For targets that call the library directly (render): the same export, with the command lines
// the normal binary replays, but nothing run here.
void export_case(std::string_view input, std::string_view file, const std::vector<Command>& commands);

// Removes everything in this process's folder but ref.gltf.
void clean();

// The time limit of an input, in CPU seconds of this process (GB_FUZZ_CPU_SECONDS, default 1):
// libFuzzer's -timeout counts wall-clock time, which a process starved on a shared machine passes
// on inputs that take milliseconds. A target calls begin_input() first and end_input() last;
// end_input() aborts, as a crash, when the input took longer. run_commands does both.
void begin_input();
void end_input();

// A line for the run's log: to the stderr libFuzzer reports on (-close_fd_mask=3 closes the
// process's own), so that the reason of an abort stands next to the stack (and fuzz.sh can match
// it against a pending finding's "known" line).
void report(const std::string& line);

}  // namespace fuzz
