#include "imdial/formats/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <random>
#include <sstream>

namespace imdial {
namespace {

std::string unique_suffix() {
  static std::atomic<unsigned> counter{0};
  std::random_device rd;
  return std::to_string(::getpid()) + "." + std::to_string(counter++) + "." + std::to_string(rd() % 100000);
}

}  // namespace

AtomicFile::~AtomicFile() { abort(); }

Status AtomicFile::open(const std::filesystem::path& target, bool binary) {
  abort();
  std::error_code ec;
  // A symlink is followed: the file it names is replaced, the link stays a link.
  target_ = target;
  for (int hops = 0; hops < 40 && std::filesystem::is_symlink(target_, ec); ++hops) {  // (dangling ones too)
    const std::filesystem::path to = std::filesystem::read_symlink(target_, ec);
    if (ec) break;
    target_ = to.is_absolute() ? to : target_.parent_path() / to;
  }
  std::filesystem::path dir = target_.parent_path();
  if (dir.empty()) dir = ".";
  if (!std::filesystem::is_directory(dir, ec)) {
    const bool file = std::filesystem::exists(dir, ec);
    return file_error(target.string(), file ? "cannot write: " + dir.string() + " is a file, not a folder"
                                            : "cannot write: folder " + dir.string() + " does not exist");
  }
  // Found here, not at the rename: a command fails before it has done any work or written any
  // other output.
  if (std::filesystem::is_directory(target_, ec)) return file_error(target.string(), "is a folder, not a file name for the output");
  // A device or a pipe (/dev/null, /dev/stdout, a FIFO) cannot be replaced: written straight into.
  const auto type = std::filesystem::status(target_, ec).type();
  direct_ = type == std::filesystem::file_type::character || type == std::filesystem::file_type::fifo ||
            type == std::filesystem::file_type::block || type == std::filesystem::file_type::socket;
  if (direct_) {
    out_.open(target_, binary ? std::ios::binary | std::ios::out : std::ios::out);
    if (!out_) return file_error(target.string(), std::string("cannot write: ") + std::strerror(errno));
    open_ = true;
    return {};
  }
  temp_ = dir / ("." + target_.filename().string() + ".tmp." + unique_suffix());
  out_.open(temp_, binary ? std::ios::binary | std::ios::trunc : std::ios::trunc);
  if (!out_) return file_error(target.string(), std::string("cannot write: ") + std::strerror(errno));
  open_ = true;
  sync_fd_ = ::open(temp_.c_str(), O_RDONLY | O_CLOEXEC);
  written_back_ = 0;
  return {};
}

void AtomicFile::start_writeback(std::uint64_t min_bytes) {
  if (!open_ || direct_ || sync_fd_ < 0) return;
  const auto at = out_.tellp();
  if (at < 0 || static_cast<std::uint64_t>(at) < written_back_ + min_bytes) return;
  out_.flush();
  const auto upto = static_cast<std::uint64_t>(at);
  // Linux: start the write-out of the range, do not wait (a hint: errors surface at the fsync).
  ::sync_file_range(sync_fd_, static_cast<off_t>(written_back_), static_cast<off_t>(upto - written_back_),
                    SYNC_FILE_RANGE_WRITE);
  written_back_ = upto;
}

Status AtomicFile::commit() {
  if (!open_) return file_error(target_.string(), "internal: commit without open");
  out_.flush();
  if (!out_) {
    abort();
    return file_error(target_.string(), "write failed (disk full?)");
  }
  out_.close();
  if (direct_) {
    open_ = false;
    return {};
  }
  // fsync the data before the rename so a crash cannot leave a renamed but empty file.
  int fd = sync_fd_ >= 0 ? sync_fd_ : ::open(temp_.c_str(), O_RDONLY | O_CLOEXEC);
  sync_fd_ = -1;
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
  std::error_code ec;
  std::filesystem::rename(temp_, target_, ec);
  if (ec) {
    abort();
    return file_error(target_.string(), "cannot replace file: " + ec.message());
  }
  open_ = false;
  return {};
}

void AtomicFile::abort() {
  if (sync_fd_ >= 0) ::close(sync_fd_);
  sync_fd_ = -1;
  if (!open_) return;
  out_.close();
  std::error_code ec;
  if (!direct_) std::filesystem::remove(temp_, ec);  // (what went into a device or pipe is gone)
  open_ = false;
}

Status write_file_atomically(const std::filesystem::path& target, std::string_view bytes) {
  AtomicFile f;
  if (auto s = f.open(target); !s) return s;
  f.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return f.commit();
}

}  // namespace imdial
