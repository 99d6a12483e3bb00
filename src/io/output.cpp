#include "io/output.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/random.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "io/error.h"

namespace fs = std::filesystem;

namespace io {

namespace {

thread_local CommitGroup* t_deferred = nullptr;

std::string errno_text() { return std::strerror(errno); }

std::string folder_of(const std::string& file) {
  std::string dir = fs::path(file).parent_path().string();
  return dir.empty() ? "." : dir;
}

// The descriptor a path names by itself, before any lookup: /dev/stdout, /dev/fd/N,
// /proc/self/fd/N (bash's >(cmd) gives /dev/fd/63). -1 for any other path.
int descriptor_of(const std::string& p) {
  if (p == "-" || p == "/dev/stdout") return 1;
  if (p == "/dev/stderr") return 2;
  const std::string own = "/proc/" + std::to_string(::getpid()) + "/fd/";
  for (const std::string& prefix : {std::string("/dev/fd/"), std::string("/proc/self/fd/"), std::string("/proc/thread-self/fd/"), own}) {
    if (p.size() <= prefix.size() || p.compare(0, prefix.size(), prefix) != 0 || p.size() - prefix.size() > 6) continue;
    const std::string digits = p.substr(prefix.size());
    if (digits.find_first_not_of("0123456789") == std::string::npos) return std::stoi(digits);
  }
  return -1;
}

// The host part of temporary names: letters, digits and '_' only, so '-' separates the fields.
const std::string& host_tag() {
  static const std::string tag = [] {
    char name[256] = {};
    if (::gethostname(name, sizeof name - 1) != 0 || !name[0]) std::strcpy(name, "host");
    std::string t;
    for (const char* c = name; *c && t.size() < 32; ++c) t += std::isalnum(static_cast<unsigned char>(*c)) ? *c : '_';
    return t;
  }();
  return tag;
}

// ".NAME.tmp-" with NAME cut so the whole temporary name stays well inside NAME_MAX.
// Appends only: GCC 12 warns falsely (-Wrestrict) on operator+ with a temporary here.
std::string temp_prefix(const std::string& name) {
  std::string p = ".";
  p.append(name, 0, 120);
  p += ".tmp-";
  return p;
}

std::string random_tag() {
  static std::atomic<uint64_t> counter{0};
  uint64_t r = 0;
  if (::getrandom(&r, sizeof r, GRND_NONBLOCK) != ssize_t(sizeof r))
    r = uint64_t(std::chrono::steady_clock::now().time_since_epoch().count()) * 0x9E3779B97F4A7C15ull;
  r ^= counter.fetch_add(1) * 0xBF58476D1CE4E5B9ull;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%08x", unsigned(r ^ (r >> 32)));
  return buf;
}

struct Identity {
  bool known = false;  // dev/ino valid
  dev_t dev = 0;
  ino_t ino = 0;
  std::string path;  // normalized absolute path when the file does not exist yet
};

Identity identity_of(const OutputTarget& t) {
  Identity id;
  struct stat st;
  if (t.kind == OutputTarget::Kind::Descriptor ? ::fstat(t.fd, &st) == 0 : ::stat(t.file.c_str(), &st) == 0) {
    id.known = true;
    id.dev = st.st_dev;
    id.ino = st.st_ino;
  } else {
    id.path = fs::absolute(t.file).lexically_normal().string();
  }
  return id;
}

}  // namespace

OutputTarget resolve_output(const std::string& path) {
  OutputTarget t;
  if (path.empty()) fail("<output>", "", "an empty file name");
  std::string p = path;
  for (int hop = 0; hop < 40; ++hop) {
    if (int n = descriptor_of(p); n >= 0) {
      const int flags = ::fcntl(n, F_GETFL);
      if (flags < 0) fail(path, "", "descriptor " + std::to_string(n) + " is not open");
      if ((flags & O_ACCMODE) == O_RDONLY) fail(path, "", "descriptor " + std::to_string(n) + " is open for reading only");
      t.kind = OutputTarget::Kind::Descriptor;
      t.fd = n;
      return t;
    }
    struct stat st;
    if (::lstat(p.c_str(), &st) != 0) {
      if (errno != ENOENT) fail(path, "", errno_text());
      t.file = p;  // nothing there yet: made by a rename like a regular file
      return t;
    }
    if (S_ISLNK(st.st_mode)) {
      std::vector<char> link(size_t(st.st_size > 0 ? st.st_size : 255) + 2);
      const ssize_t n = ::readlink(p.c_str(), link.data(), link.size() - 1);
      if (n < 0) fail(path, "", "cannot read the symbolic link: " + errno_text());
      const std::string to(link.data(), size_t(n));
      p = !to.empty() && to[0] == '/' ? to : (fs::path(folder_of(p)) / to).string();
      continue;
    }
    t.file = p;
    if (S_ISREG(st.st_mode)) return t;
    if (S_ISDIR(st.st_mode)) fail(path, "", "is a directory");
    t.kind = S_ISSOCK(st.st_mode) ? OutputTarget::Kind::Socket : OutputTarget::Kind::Device;
    return t;
  }
  fail(path, "", "too many levels of symbolic links");
}

std::string output_path(const std::string& path) {
  if (path == "-") return path;
  OutputTarget t = resolve_output(path);
  return t.kind == OutputTarget::Kind::Replace ? t.file : path;
}

bool same_output(const std::string& a, const std::string& b) {
  const OutputTarget ta = resolve_output(a), tb = resolve_output(b);
  if (ta.kind == OutputTarget::Kind::Device && ta.file == "/dev/null") return false;  // a sink takes any number
  const Identity x = identity_of(ta), y = identity_of(tb);
  if (x.known && y.known) return x.dev == y.dev && x.ino == y.ino;
  return !x.known && !y.known && x.path == y.path;
}

void remove_stale_temporaries(const std::string& dir, const std::string& name) {
  DIR* d = ::opendir(dir.c_str());
  if (!d) return;
  const std::string prefix = temp_prefix(name), host = "-" + host_tag() + "-";
  const long self = long(::getpid());
  while (const dirent* e = ::readdir(d)) {
    const std::string entry = e->d_name;
    if (entry.compare(0, prefix.size(), prefix) != 0) continue;
    // PID-HOST-RANDOM after the prefix.
    const std::string rest = entry.substr(prefix.size());
    const size_t dash = rest.find('-');
    if (dash == 0 || dash == std::string::npos || rest.find_first_not_of("0123456789") != dash || dash > 9) continue;
    if (rest.compare(dash, host.size(), host) != 0 || rest.find('-', dash + host.size()) != std::string::npos) continue;
    const long pid = std::stol(rest.substr(0, dash));
    if (pid == self || pid <= 0) continue;
    if (::kill(pid_t(pid), 0) == 0 || errno != ESRCH) continue;  // running (or not ours to ask)
    ::unlinkat(::dirfd(d), entry.c_str(), 0);
  }
  ::closedir(d);
}

OutputFile::OutputFile(const std::string& target_path, CommitGroup* group)
    : path(target_path), group_(group ? group : t_deferred) {
  const OutputTarget t = resolve_output(target_path);
  switch (t.kind) {
    case OutputTarget::Kind::Descriptor:
      in_place = true;
      if (t.fd == 1) std::fflush(stdout);
      if (t.fd == 2) std::fflush(stderr);
      if (target_path == "-") {
        fd = 1;
        own_fd_ = false;
      } else if ((fd = ::fcntl(t.fd, F_DUPFD_CLOEXEC, 3)) < 0) {
        fail(path, "", errno_text());
      }
      return;
    case OutputTarget::Kind::Device:
      in_place = true;
      // O_NONBLOCK off: a FIFO waits for its reader, as any writer's open does.
      if ((fd = ::open(t.file.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC)) < 0) fail(path, "", "cannot open: " + errno_text());
      return;
    case OutputTarget::Kind::Socket: {
      in_place = true;
      sockaddr_un addr{};
      addr.sun_family = AF_UNIX;
      if (t.file.size() >= sizeof addr.sun_path) fail(path, "", "the socket's path is too long to connect to");
      std::memcpy(addr.sun_path, t.file.c_str(), t.file.size() + 1);
      fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
      if (fd < 0 || ::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0)
        fail(path, "", "cannot connect to the socket: " + errno_text());
      return;
    }
    case OutputTarget::Kind::Replace: break;
  }
  target = t.file;
  const std::string dir = folder_of(target), name = fs::path(target).filename().string();
  if (name.empty() || name == "." || name == "..") fail(path, "", "is not a file name");
  remove_stale_temporaries(dir, name);
  const std::string base = (fs::path(dir) / temp_prefix(name)).string() + std::to_string(::getpid()) + "-" + host_tag() + "-";
  // O_EXCL with 0666: the umask applies as to any other tool's output (no umask() call, which
  // would race with other threads making files).
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    tmp = base + random_tag();
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0) {
    tmp.clear();
    if (errno == ENOENT) fail(path, "", "cannot write in " + dir + ": no such folder");
    fail(path, "", "cannot create a file in " + dir + ": " + errno_text());
  }
  // A file that is replaced keeps its permissions, as with cp and sed -i.
  struct stat st;
  if (::stat(target.c_str(), &st) == 0 && S_ISREG(st.st_mode)) ::fchmod(fd, st.st_mode & 07777);
}

OutputFile::~OutputFile() {
  if (fd >= 0 && own_fd_) ::close(fd);
  if (!tmp.empty()) ::unlink(tmp.c_str());
}

// A baked file is hundreds of samplers' keys of a few KiB each: one write() each cost the kernel
// per call and per page-cache page, where a MiB at a time takes large folios (half the time).
constexpr size_t kBuffer = 1u << 20;

void OutputFile::write(const void* data, size_t size) {
  const char* p = static_cast<const char*>(data);
  bytes += size;
  if (buffer_.size() + size > kBuffer) flush();
  if (size >= kBuffer) return write_through(p, size);
  if (buffer_.capacity() < kBuffer) buffer_.reserve(kBuffer);
  buffer_.insert(buffer_.end(), p, p + size);
}

void OutputFile::flush() {
  if (buffer_.empty()) return;
  write_through(buffer_.data(), buffer_.size());
  buffer_.clear();
}

void OutputFile::write_through(const char* p, size_t size) {
  while (size > 0) {
    ssize_t n = ::write(fd, p, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(path, "", "write failed: " + errno_text());
    }
    p += n;
    size -= size_t(n);
    written_ += uint64_t(n);
  }
  kick();
}

namespace {
std::atomic<bool> g_sync{true};
}  // namespace

void set_sync(bool on) { g_sync.store(on, std::memory_order_relaxed); }

void OutputFile::kick() {
#ifdef __linux__
  // Start the disk writing each few MiB as they are written (it does not wait), so that sync()
  // finds most of the file on its way and waits for the rest only. Without sync() too: ext4 gives
  // a file renamed over another its blocks in the rename, and these were given here already
  // (the rename over a baked GLB took 3 ms instead of 7).
  constexpr uint64_t kKick = 2u << 20;
  if (!in_place && written_ - flushing >= kKick) {
    ::sync_file_range(fd, off64_t(flushing), off64_t(written_ - flushing), SYNC_FILE_RANGE_WRITE);
    flushing = written_;
  }
#endif
}

void OutputFile::write_pieces(std::span<const std::span<const uint8_t>> pieces) {
  flush();
  // A MiB per call, as flush() hands over (large page-cache folios), in at most IOV_MAX pieces.
  constexpr size_t kMaxIov = 1024;
  std::vector<iovec> iov;
  size_t i = 0, skip = 0;  // the next piece, and how much of it a short write took already
  while (i < pieces.size()) {
    iov.clear();
    size_t total = 0;
    for (size_t k = i; k < pieces.size() && iov.size() < kMaxIov && total < kBuffer; ++k) {
      const size_t from = k == i ? skip : 0;
      if (pieces[k].size() == from) continue;
      iov.push_back({const_cast<uint8_t*>(pieces[k].data() + from), pieces[k].size() - from});
      total += pieces[k].size() - from;
    }
    if (iov.empty()) break;
    ssize_t n = ::writev(fd, iov.data(), int(iov.size()));
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(path, "", "write failed: " + errno_text());
    }
    if (n == 0) fail(path, "", "write failed: nothing was written");
    bytes += uint64_t(n);
    written_ += uint64_t(n);
    // Step past what went out: whole pieces, then part of one.
    size_t left = size_t(n);
    while (i < pieces.size() && pieces[i].size() - skip <= left) left -= pieces[i].size() - skip, skip = 0, ++i;
    skip += left;
    kick();
  }
}

void OutputFile::fill(size_t n, char c) {
  char pad[64];
  std::memset(pad, c, sizeof pad);
  while (n > 0) {
    size_t k = std::min(n, sizeof pad);
    write(pad, k);
    n -= k;
  }
}

void OutputFile::sync() {
  flush();
  if (in_place || !g_sync.load(std::memory_order_relaxed)) return;
  // fdatasync: the data and what reading it back needs (its size, its blocks), not timestamps.
  if (::fdatasync(fd) != 0) fail(path, "", "fsync failed: " + errno_text());
}

void OutputFile::commit() {
  if (fd < 0) fail(path, "", "internal: committed twice");
  flush();
  if (in_place) {
    const int rc = own_fd_ ? ::close(fd) : 0;
    fd = -1;
    if (rc != 0) fail(path, "", "close failed: " + errno_text());
    if (group_) group_->files.emplace_back(path, bytes);
    return;
  }
  struct stat st {};
  ::fstat(fd, &st);
  const int rc = ::close(fd);
  fd = -1;
  if (rc != 0) fail(path, "", "close failed: " + errno_text());
  if (group_) {
    group_->pending.push_back({path, tmp, target, st.st_dev, st.st_ino});
    group_->files.emplace_back(path, bytes);
    tmp.clear();
    return;
  }
  if (::rename(tmp.c_str(), target.c_str()) != 0) fail(path, "", "cannot replace: " + errno_text());
  tmp.clear();
}

CommitGroup::~CommitGroup() {
  for (const Pending& p : pending) ::unlink(p.tmp.c_str());
}

uint64_t CommitGroup::bytes() const {
  uint64_t n = 0;
  for (const auto& f : files) n += f.second;
  return n;
}

void commit_all(std::span<CommitGroup* const> groups) {
  for (const CommitGroup* g : groups)
    for (const CommitGroup::Pending& p : g->pending) {
      struct stat st;
      if (::lstat(p.tmp.c_str(), &st) != 0 || st.st_dev != p.dev || st.st_ino != p.ino)
        fail(p.shown, "", "its temporary file vanished before it could be renamed into place (was " + folder_of(p.target) +
                              " removed?); nothing was replaced");
    }
  for (CommitGroup* g : groups) {
    for (size_t i = 0; i < g->pending.size(); ++i) {
      const CommitGroup::Pending& p = g->pending[i];
      if (::rename(p.tmp.c_str(), p.target.c_str()) != 0) {
        const std::string why = errno_text(), shown = p.shown;
        g->pending.erase(g->pending.begin(), g->pending.begin() + ptrdiff_t(i));  // those are in place
        fail(shown, "", "cannot replace: " + why);
      }
    }
    g->pending.clear();
  }
}

DeferCommits::DeferCommits(CommitGroup* group) : previous_(t_deferred) { t_deferred = group; }
DeferCommits::~DeferCommits() { t_deferred = previous_; }

void write_file_atomic(const std::string& path, std::span<const uint8_t> bytes) {
  OutputFile f(path);
  f.write(bytes.data(), bytes.size());
  f.sync();
  f.commit();
}

}  // namespace io
