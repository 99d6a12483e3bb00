#pragma once
// Files as gltf-bake writes them: a temporary beside the target, written, synced and renamed into
// place, so after any failure the old file is as it was and no partial file remains.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace io {

// One file being written. "-" writes to standard output (no temporary, no rename).
struct OutputFile {
  std::string path, tmp;
  int fd = -1;
  bool to_stdout = false;

  explicit OutputFile(const std::string& target);  // throws io::Error naming target
  ~OutputFile();                                   // removes the temporary unless committed
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  void write(const void* data, size_t size);
  void fill(size_t n, char c = 0);  // n bytes of c (padding)
  void sync();    // data reaches the disk before the name does
  void commit();  // close and rename into place
};

// Writes bytes to path through an OutputFile. Throws io::Error.
void write_file_atomic(const std::string& path, std::span<const uint8_t> bytes);

}  // namespace io
