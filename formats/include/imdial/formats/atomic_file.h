// Writing a file atomically: the bytes go to a temporary file beside the target, are flushed to
// disk, and replace the target with rename() on commit(). An interrupted run leaves the old file
// (or none), never part of a file; an AtomicFile destroyed without commit() removes its temporary.
// A symlink target is followed (the file it names is replaced); a device or pipe target
// (/dev/null, /dev/stdout, a FIFO) is written straight into, as it cannot be replaced.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "imdial/formats/error.h"

namespace imdial {

class AtomicFile {
 public:
  AtomicFile() = default;
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();

  // Creates the temporary file; the target's folder must exist.
  Status open(const std::filesystem::path& target, bool binary = true);
  std::ostream& stream() { return out_; }
  // For large outputs, called now and then while writing: starts the disk write of what has been
  // written since the last call, once that is at least `min_bytes`, without waiting for it, so the
  // fsync in commit() has only the tail left to wait for.
  void start_writeback(std::uint64_t min_bytes = std::uint64_t{8} << 20);
  // Flushes, fsyncs and renames over the target.
  Status commit();
  // Drops the temporary file.
  void abort();

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  std::ofstream out_;
  bool open_ = false;
  bool direct_ = false;              // a device or pipe: no temporary, no rename
  int sync_fd_ = -1;                 // the temporary file, for start_writeback and the fsync
  std::uint64_t written_back_ = 0;   // bytes whose write-out has been started
};

// Writes `bytes` to `target` atomically.
Status write_file_atomically(const std::filesystem::path& target, std::string_view bytes);

}  // namespace imdial
