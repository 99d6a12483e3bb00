#pragma once
// The rules every command shares, written once: frame-rate bounds, names with a nearest-match
// hint, -q/-v, byte sizes in summaries, the refusal to send binary to a terminal, and the batch
// runner (several inputs on worker threads, results printed in input order).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "io/document.h"

namespace cli {

// --fps everywhere: (0, 1000]. 1000 fps is a key per millisecond, finer than any authoring tool's
// timeline or player's clock; denser looks go through --times (sample) or the source keys (diff).
constexpr double kMaxFps = 1000;
void check_fps(double fps);  // throws UsageError "--fps must be a number in (0, 1000], got X"

// The name in `names` nearest to `got` (edit distance with transpositions, or a unique prefix),
// "" when none is near enough to be a likely typo.
std::string nearest(const std::string& got, const std::vector<std::string>& names);
// "; did you mean 'x'?" for nearest(), or "".
std::string did_you_mean(const std::string& got, const std::vector<std::string>& names);
// A value that must be one of `names`; else UsageError "FLAG VALUE: choose a, b or c; did you mean 'b'?".
void check_choice(const std::string& flag, const std::string& value, const std::vector<std::string>& names);
// "a, b or c".
std::string list_or(const std::vector<std::string>& names);

// -q and -v: one meaning in every command. -q: nothing on stderr but errors. -v: more detail on
// stderr (what each command adds is in its --help). Both at once is a usage error.
struct Verbosity {
  bool quiet = false, verbose = false;
};
void add_verbosity(CLI::App* cmd, Verbosity* v, const std::string& verbose_help);
void check_verbosity(const Verbosity& v);

// --no-sync: outputs are renamed into place without waiting for the disk first (io::set_sync).
void add_no_sync(CLI::App* cmd, bool* no_sync);

// -j N: worker threads for several inputs; 0 (the default, as xz -T0) the processors this process may run on.
void add_jobs(CLI::App* cmd, int* jobs);
int jobs_for(int asked, size_t files);  // asked 0 = default; never more threads than files

// "812 B", "45.9 KiB", "12.1 MiB".
std::string bytes_text(uint64_t bytes);
// What an asset takes on disk: its file and every external file it names (buffers, images).
uint64_t asset_bytes(const io::Document& doc);

// -o - on a terminal: binary output is refused with a hint, as gzip does.
void refuse_terminal(const std::string& out, const std::string& what);

// The warning line for a --range that leaves a clip (its own key span), or "".
std::string range_warning(const std::string& file, int index, const std::string& name, double lo, double hi,
                          double clip_start, double clip_end);

// Batch mode: OUT for input `in` in folder `dir`, its file name kept, its extension replaced by
// `ext` when given (".glb").
std::string out_dir_path(const std::string& dir, const std::string& in, const std::string& ext);
// A sidecar path with every "{}" replaced by the output's path (--report {}.json).
std::string expand(const std::string& pattern, const std::string& out);

// One input's run: what it prints (kept until its turn, so output follows input order), its exit
// code, and sizes for the total line.
struct FileRun {
  std::string out, err;  // stdout and stderr text
  int code = 0;
  uint64_t bytes_in = 0, bytes_out = 0;
};

// Runs work(i, &run) for every input on `jobs` threads, printing each input's text in input
// order as soon as those before it are done. An exception from work ends that input only: its
// one-line message ("gltf-bake: FILE: problem") goes to its stderr text, with exit code 1 (bad
// input) or 2 (an option that does not fit it). Returns every run, texts emptied.
std::vector<FileRun> run_files(const std::vector<std::string>& inputs, int jobs,
                               const std::function<void(size_t, FileRun*)>& work);
// The largest exit code of the runs (0 when all succeeded).
int worst_code(const std::vector<FileRun>& runs);
// "3 files: 2 written, 1 failed (b.glb); 1.2 MiB -> 0.8 MiB" for the total line.
std::string total_line(const std::vector<std::string>& inputs, const std::vector<FileRun>& runs, const char* done_word);

}  // namespace cli
