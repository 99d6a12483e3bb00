#include "io/output.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include "io/error.h"

namespace fs = std::filesystem;

namespace io {

OutputFile::OutputFile(const std::string& target) : path(target) {
  if (target == "-") {
    to_stdout = true;
    fd = 1;
    return;
  }
  fs::path p(target);
  fs::path dir = p.parent_path();
  std::string name = p.filename().string();
  if (name.empty()) fail(target, "", "is not a file name");
  tmp = ((dir.empty() ? fs::path(".") : dir) / ("." + name + ".tmp-XXXXXX")).string();
  fd = ::mkstemp(tmp.data());
  if (fd < 0) {
    tmp.clear();
    fail(target, "", std::string("cannot create a temporary file beside it: ") + std::strerror(errno));
  }
  // mkstemp makes 0600; a written file gets what the umask allows, as any other tool's output.
  mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
}

OutputFile::~OutputFile() {
  if (!to_stdout && fd >= 0) ::close(fd);
  if (!tmp.empty()) ::unlink(tmp.c_str());
}

void OutputFile::write(const void* data, size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    ssize_t n = ::write(fd, p, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(path, "", std::string("write failed: ") + std::strerror(errno));
    }
    p += n;
    size -= size_t(n);
  }
}

void OutputFile::fill(size_t n, char c) {
  char pad[8];
  std::memset(pad, c, sizeof pad);
  while (n > 0) {
    size_t k = std::min(n, sizeof pad);
    write(pad, k);
    n -= k;
  }
}

void OutputFile::sync() {
  if (to_stdout) return;
  if (::fsync(fd) != 0) fail(path, "", std::string("fsync failed: ") + std::strerror(errno));
}

void OutputFile::commit() {
  if (to_stdout) return;
  if (::close(fd) != 0) {
    fd = -1;
    fail(path, "", std::string("close failed: ") + std::strerror(errno));
  }
  fd = -1;
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail(path, "", std::string("cannot replace: ") + std::strerror(errno));
  tmp.clear();
}

void write_file_atomic(const std::string& path, std::span<const uint8_t> bytes) {
  OutputFile f(path);
  f.write(bytes.data(), bytes.size());
  f.sync();
  f.commit();
}

}  // namespace io
