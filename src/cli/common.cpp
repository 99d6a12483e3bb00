#include "cli/common.h"

#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <new>
#include <thread>

#include "cli/command.h"
#include "io/text.h"

namespace fs = std::filesystem;

namespace cli {

void check_fps(double fps) {
  if (!(fps > 0 && fps <= kMaxFps)) throw UsageError("--fps must be a number in (0, 1000], got " + io::number(fps));
}

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Optimal string alignment distance: Levenshtein plus adjacent transpositions ("bkae" -> "bake" is 1).
size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::vector<size_t>> d(a.size() + 1, std::vector<size_t>(b.size() + 1));
  for (size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (size_t i = 1; i <= a.size(); ++i)
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

}  // namespace

std::string nearest(const std::string& got, const std::vector<std::string>& names) {
  if (got.empty() || got.size() > 64) return "";
  const std::string g = lower(got);
  const size_t allowed = g.size() <= 4 ? 1 : g.size() <= 8 ? 2 : 3;
  std::string best;
  size_t best_d = allowed + 1;
  for (const std::string& n : names) {
    const size_t d = edit_distance(g, lower(n));
    if (d < best_d) best = n, best_d = d;
  }
  if (!best.empty()) return best;
  std::string prefixed;
  for (const std::string& n : names)
    if (g.size() >= 3 && lower(n).compare(0, g.size(), g) == 0) {
      if (!prefixed.empty()) return "";  // ambiguous
      prefixed = n;
    }
  return prefixed;
}

std::string did_you_mean(const std::string& got, const std::vector<std::string>& names) {
  const std::string n = nearest(got, names);
  return n.empty() || n == got ? "" : "; did you mean '" + n + "'?";
}

std::string list_or(const std::vector<std::string>& names) {
  std::string s;
  for (size_t i = 0; i < names.size(); ++i) s += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  return s;
}

void check_choice(const std::string& flag, const std::string& value, const std::vector<std::string>& names) {
  if (std::find(names.begin(), names.end(), value) != names.end()) return;
  const std::string near = nearest(value, names);
  if (near.empty()) throw UsageError(flag + " " + value + ": choose " + list_or(names));
  throw UsageError(flag + " " + value + ": did you mean '" + near + "'? (choose " + list_or(names) + ")");
}

void add_verbosity(CLI::App* cmd, Verbosity* v, const std::string& verbose_help) {
  cmd->add_flag("-q,--quiet", v->quiet, "Nothing on stderr but errors")->group("Reporting");
  cmd->add_flag("-v,--verbose", v->verbose, verbose_help)->group("Reporting");
}

void add_no_sync(CLI::App* cmd, bool* no_sync) {
  cmd->add_flag("--no-sync", *no_sync,
                "Rename outputs into place without waiting for the disk (no fdatasync): still all or nothing if the "
                "run fails or is killed, but a power cut right after may leave an empty file; saves 10-30 ms per file")
      ->group("Output");
}

void check_verbosity(const Verbosity& v) {
  if (v.quiet && v.verbose) throw UsageError("-q and -v contradict each other");
}

void add_jobs(CLI::App* cmd, int* jobs) {
  cmd->add_option("-j,--jobs", *jobs, "Worker threads for several inputs, 1 to 1024; 0 or none: one per processor it may use")
      ->type_name("N")->group("Batch");
}

int jobs_for(int asked, size_t files) {
  if (asked < 0 || asked > 1024) throw UsageError("-j " + std::to_string(asked) + ": give 1 to 1024 worker threads (0: one per processor)");
  int n = asked;
  if (n == 0) {
    cpu_set_t set;
    n = sched_getaffinity(0, sizeof set, &set) == 0 ? CPU_COUNT(&set) : int(std::thread::hardware_concurrency());
  }
  return std::clamp<int>(std::min<size_t>(size_t(std::max(n, 1)), std::max<size_t>(files, 1)), 1, 1024);
}

std::string bytes_text(uint64_t bytes) {
  if (bytes < 1024) return std::to_string(bytes) + " B";
  static const char* const kUnits[] = {"KiB", "MiB", "GiB", "TiB"};
  double v = double(bytes) / 1024;
  int u = 0;
  while (v >= 1024 && u < 3) v /= 1024, ++u;
  return io::fixed(v, v >= 100 ? 0 : v >= 10 ? 1 : 2) + " " + kUnits[u];
}

uint64_t asset_bytes(const io::Document& doc) {
  uint64_t n = doc.file_bytes.size();
  for (const std::string& d : doc.dependencies) {
    std::error_code ec;
    const auto size = fs::file_size(d, ec);
    if (!ec) n += uint64_t(size);
  }
  return n;
}

void refuse_terminal(const std::string& out, const std::string& what) {
  if (out == "-" && ::isatty(1))
    throw UsageError("-o -: standard output is a terminal; not writing " + what +
                     " there (redirect it, e.g. '-o - > out', or pipe it to the next tool)");
}

std::string range_warning(const std::string& file, int index, const std::string& name, double lo, double hi,
                          double clip_start, double clip_end) {
  // A float key time and the double it is compared with differ below 1e-6 s.
  const double slack = 1e-6 * std::max(1.0, std::fabs(clip_end));
  if (lo >= clip_start - slack && hi <= clip_end + slack) return "";
  const bool outside = lo >= clip_end - slack || hi <= clip_start + slack;
  return file + ": animations[" + std::to_string(index) + "]" + (name.empty() ? "" : " \"" + name + "\"") + ": --range " +
         io::number(lo, 6) + ":" + io::number(hi, 6) + (outside ? " lies outside" : " leaves") + " the clip's keys (" +
         io::number(clip_start, 6) + " .. " + io::number(clip_end, 6) + " s); past them every channel holds its end value";
}

std::string out_dir_path(const std::string& dir, const std::string& in, const std::string& ext) {
  fs::path name = fs::path(in).filename();
  if (!ext.empty()) name.replace_extension(ext);
  return (fs::path(dir) / name).string();
}

std::string expand(const std::string& pattern, const std::string& out) {
  std::string s;
  for (size_t i = 0; i < pattern.size(); ++i) {
    if (pattern.compare(i, 2, "{}") == 0) {
      s += out;
      ++i;
    } else {
      s += pattern[i];
    }
  }
  return s;
}

namespace {

// One input, exceptions turned into its error line and exit code.
void run_one(const std::string& input, bool name_it, const std::function<void(size_t, FileRun*)>& work, size_t i, FileRun* r) {
  auto failed = [&](int code, const std::string& message) {
    const std::string shown = input == "-" ? "<stdin>" : input;
    const bool named = message.compare(0, shown.size(), shown) == 0;
    r->err += "gltf-bake: " + (name_it && !named ? shown + ": " : std::string()) + message + "\n";
    r->code = code;
  };
  try {
    work(i, r);
  } catch (const UsageError& e) {
    failed(kUsageError, e.what());
  } catch (const io::Error& e) {
    failed(kInputError, e.what());
  } catch (const std::bad_alloc&) {
    failed(kInputError, "out of memory");
  } catch (const std::exception& e) {
    failed(kInputError, std::string("internal error: ") + e.what());
  } catch (...) {
    failed(kInputError, "internal error");
  }
}

void print(FileRun* r) {
  if (!r->out.empty()) std::fwrite(r->out.data(), 1, r->out.size(), stdout);
  std::fflush(stdout);
  if (!r->err.empty()) std::fputs(r->err.c_str(), stderr);
  std::fflush(stderr);
  r->out.clear();
  r->out.shrink_to_fit();
  r->err.clear();
  r->err.shrink_to_fit();
}

}  // namespace

std::vector<FileRun> run_files(const std::vector<std::string>& inputs, int jobs,
                               const std::function<void(size_t, FileRun*)>& work) {
  const size_t n = inputs.size();
  const bool name_it = n > 1;
  std::vector<FileRun> runs(n);
  if (jobs <= 1 || n <= 1) {
    for (size_t i = 0; i < n; ++i) {
      run_one(inputs[i], name_it, work, i, &runs[i]);
      print(&runs[i]);
    }
    return runs;
  }
  std::mutex m;
  std::condition_variable cv;
  std::vector<char> ready(n, 0);
  std::atomic<size_t> next{0};
  std::vector<std::thread> workers;
  for (int t = 0; t < jobs; ++t)
    workers.emplace_back([&] {
      for (size_t i; (i = next.fetch_add(1)) < n;) {
        run_one(inputs[i], name_it, work, i, &runs[i]);
        std::lock_guard<std::mutex> lock(m);
        ready[i] = 1;
        cv.notify_all();
      }
    });
  for (size_t i = 0; i < n; ++i) {
    std::unique_lock<std::mutex> lock(m);
    cv.wait(lock, [&] { return ready[i] != 0; });
    lock.unlock();
    print(&runs[i]);
  }
  for (std::thread& w : workers) w.join();
  return runs;
}

int worst_code(const std::vector<FileRun>& runs) {
  int code = 0;
  for (const FileRun& r : runs) code = std::max(code, r.code);
  return code;
}

std::string total_line(const std::vector<std::string>& inputs, const std::vector<FileRun>& runs, const char* done_word) {
  size_t ok = 0;
  uint64_t in = 0, out = 0;
  std::string failed;
  for (size_t i = 0; i < runs.size(); ++i) {
    if (runs[i].code == 0) {
      ++ok;
      in += runs[i].bytes_in;
      out += runs[i].bytes_out;
    } else {
      failed += (failed.empty() ? "" : ", ") + inputs[i];
    }
  }
  std::string s = std::to_string(runs.size()) + " files: " + std::to_string(ok) + " " + done_word;
  if (ok < runs.size()) s += ", " + std::to_string(runs.size() - ok) + " failed (" + failed + ")";
  if (out) s += "; " + bytes_text(in) + " -> " + bytes_text(out);
  else if (in) s += "; " + bytes_text(in) + " read";
  return s;
}

}  // namespace cli
