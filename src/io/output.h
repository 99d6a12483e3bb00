#pragma once
// Files as gltf-bake writes them. Where the bytes go depends on what the path names:
//   a regular file, or nothing yet     a temporary beside it, written, synced and renamed into
//                                      place, so after any failure the old file is as it was;
//   a symlink                          followed (as cp and sed -i --follow-symlinks do) and its
//                                      final target treated by these same rules;
//   a device, FIFO or socket           written in place (/dev/null, /dev/full, a named pipe);
//   -, /dev/stdout, /dev/fd/N, ...     written in place to that descriptor (bash's >(cmd) too).
// Temporaries are named .NAME.tmp-PID-HOST-RANDOM: a run that was killed leaves one that the
// next run writing NAME in that folder removes once PID is no longer running on HOST.
//
// All or nothing: a command that writes several files (OUT, its .bin, a report, a depfile) makes
// them in CommitGroups, which hold every finished temporary back until commit_all() checks them
// all and renames them in order; a group that is destroyed first removes its temporaries.
#include <sys/types.h>

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace io {

struct CommitGroup;

// What a path names, as OutputFile will treat it. Throws io::Error naming path (a directory, a
// symlink loop, a /dev/fd/N that is not open for writing).
struct OutputTarget {
  enum class Kind { Replace, Device, Socket, Descriptor };
  Kind kind = Kind::Replace;
  std::string file;  // Replace: the file replaced (symlinks followed); Device, Socket: what is opened
  int fd = -1;       // Descriptor: the descriptor written to (1 for "-")
};
OutputTarget resolve_output(const std::string& path);

// The file path's bytes land in: its symlinks followed ("-" and descriptors stay as they are).
// io::write gets this for OUT, so that a .gltf behind a symlink gets its .bin beside it.
std::string output_path(const std::string& path);

// True when a and b would write the same file or descriptor (never for /dev/null).
bool same_output(const std::string& a, const std::string& b);

// One file being written.
struct OutputFile {
  std::string path;    // as given, for messages
  std::string target;  // the file that is replaced (Replace only)
  std::string tmp;     // the temporary (Replace only)
  int fd = -1;
  bool in_place = false;  // Device, Socket or Descriptor: no temporary, no rename
  uint64_t bytes = 0;     // written so far (some perhaps still in the buffer, see write())
  uint64_t flushing = 0;  // Replace: bytes whose writeback has been started (see write())

  // group: where commit() puts the finished temporary; null = the group of the innermost
  // DeferCommits on this thread, else commit() renames at once. Throws io::Error naming path.
  explicit OutputFile(const std::string& path, CommitGroup* group = nullptr);
  ~OutputFile();  // removes the temporary unless committed
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  // Small pieces are gathered and go out a MiB at a time; sync() and commit() write what is left.
  void write(const void* data, size_t size);
  // The same bytes as write() of each piece in turn, handed to the kernel from where they are
  // (writev, a MiB at a time) instead of copied into the buffer first.
  void write_pieces(std::span<const std::span<const uint8_t>> pieces);
  void fill(size_t n, char c = 0);  // n bytes of c (padding)
  void sync();    // data reaches the disk before the name does (unless set_sync(false))
  void commit();  // close, and rename into place (or hand the temporary to the group)

 private:
  void flush();                                  // the buffer to the file
  void write_through(const char* p, size_t size);  // straight to the file
  void kick();                                     // starts the disk writing what is written
  CommitGroup* group_ = nullptr;
  bool own_fd_ = true;
  std::vector<char> buffer_;
  uint64_t written_ = 0;  // bytes handed to the kernel
};

// Whether OutputFile::sync() waits for the disk, for the whole process (true unless --no-sync).
// Off, a file still appears all at once or not at all (the rename), but after a power cut soon
// after the command the new name may hold nothing yet.
void set_sync(bool on);

// Finished temporaries waiting for their renames, in the order their files were committed.
struct CommitGroup {
  struct Pending {
    std::string shown, tmp, target;
    dev_t dev = 0;
    ino_t ino = 0;
  };
  std::vector<Pending> pending;
  std::vector<std::pair<std::string, uint64_t>> files;  // every file committed here and its size

  CommitGroup() = default;
  CommitGroup(const CommitGroup&) = delete;
  CommitGroup& operator=(const CommitGroup&) = delete;
  ~CommitGroup();  // removes the temporaries not renamed

  uint64_t bytes() const;  // the sizes of every file, added up
};

// Checks that every temporary of every group is still there (a folder removed meanwhile takes
// its temporaries with it), then renames them, group by group. Throws io::Error naming the file
// before any rename when one is missing.
void commit_all(std::span<CommitGroup* const> groups);

// While alive, OutputFile::commit() on this thread, for files made without a group, hands the
// finished temporary to `group` instead of renaming it: io::write's files (OUT, .bin, copied
// images) wait for the sidecars this way. Scopes nest; each restores the one before.
struct DeferCommits {
  explicit DeferCommits(CommitGroup* group);
  ~DeferCommits();
  DeferCommits(const DeferCommits&) = delete;
  DeferCommits& operator=(const DeferCommits&) = delete;

 private:
  CommitGroup* previous_;
};

// Writes bytes to path through an OutputFile (committed, or handed to the current group).
void write_file_atomic(const std::string& path, std::span<const uint8_t> bytes);

// Removes the temporaries of `name` in `dir` left by writers that are no longer running on this
// host. OutputFile calls it before making its own; exposed for tests and tools.
void remove_stale_temporaries(const std::string& dir, const std::string& name);

}  // namespace io
