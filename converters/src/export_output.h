// What `imdial export` writes its rows into and reads its images through (private to
// converters/src/export.cc): the output files, staged in a private folder and moved into place only
// when the whole run succeeded; and the images' base64, each file read once (converters/EXPORT.md,
// "Streaming, images read once, atomic output").
#pragma once

#include <unistd.h>

#include <filesystem>
#include <initializer_list>
#include <list>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "imdial/converters/export.h"
#include "imdial/formats/atomic_file.h"
#include "imdial/formats/input_file.h"
#include "imdial/formats/hash.h"

namespace imdial::converters {

// Base64 of image files by path, least recently used first out, within a byte budget.
class Base64ImageCache {
 public:
  explicit Base64ImageCache(std::size_t budget) : budget_(budget) {}

  struct Entry {
    std::shared_ptr<const std::string> base64;
    std::string sha256;
  };

  Result<Entry> get(const std::filesystem::path& path, const std::string& expected_sha256, ExportReport& report) {
    const std::string key = path.lexically_normal().string();
    if (auto it = index_.find(key); it != index_.end()) {
      lru_.splice(lru_.begin(), lru_, it->second);
      ++report.image_cache_hits;
      Entry& e = it->second->second;
      if (!expected_sha256.empty() && !e.sha256.empty() && e.sha256 != expected_sha256) return mismatch(path);
      return e;
    }
    auto bytes = read_input(path, "an image file");
    if (!bytes) return bytes.error();
    ++report.image_reads;
    if (!seen_.insert(std::hash<std::string>{}(key)).second) ++report.image_rereads;
    Entry e;
    if (!expected_sha256.empty()) {
      e.sha256 = sha256_hex(*bytes);
      if (e.sha256 != expected_sha256) return mismatch(path);
    }
    e.base64 = std::make_shared<const std::string>(base64_encode(*bytes));
    bytes->clear();
    bytes->shrink_to_fit();
    bytes_ += e.base64->size();
    report.peak_cache_bytes = std::max(report.peak_cache_bytes, bytes_);
    lru_.emplace_front(key, e);
    index_[key] = lru_.begin();
    // Keep the newest entry even when it alone exceeds the budget; it leaves with the next one.
    while (bytes_ > budget_ && lru_.size() > 1) {
      bytes_ -= lru_.back().second.base64->size();
      index_.erase(lru_.back().first);
      lru_.pop_back();
    }
    return e;
  }

 private:
  static Error mismatch(const std::filesystem::path& path) {
    return file_error(path.string(), "image bytes do not match image.sha256 (the file changed after the dataset was written)");
  }
  std::size_t budget_;
  std::size_t bytes_ = 0;
  std::list<std::pair<std::string, Entry>> lru_;
  std::unordered_map<std::string, std::list<std::pair<std::string, Entry>>::iterator> index_;
  // Hashes of the paths read so far, to count re-reads (8 bytes per distinct image).
  std::unordered_set<std::size_t> seen_;
};

// The output files of one run, written into a private staging folder inside the output folder and
// moved into place only when the whole run succeeded.
class OutputSet {
 public:
  OutputSet(std::filesystem::path dir, std::string extension, std::size_t shard_size, ExportReport& report)
      : dir_(std::move(dir)), ext_(std::move(extension)), shard_size_(shard_size), report_(report) {}
  ~OutputSet() { discard(); }

  Status open() {
    std::error_code ec;
    // The folders this creates, deepest first: a failed export removes them again, so it leaves
    // no empty output folder behind.
    for (auto p = dir_; !p.empty() && !std::filesystem::exists(p, ec); p = p.parent_path()) {
      created_.push_back(p);
      if (p == p.parent_path()) break;
    }
    std::filesystem::create_directories(dir_, ec);
    if (ec) return dir_error("cannot create the output folder: " + ec.message());
    std::random_device rd;
    staging_ = dir_ / (".imdial-export." + std::to_string(::getpid()) + "." + std::to_string(rd() % 1000000));
    if (!std::filesystem::create_directory(staging_, ec) || ec)
      return dir_error("cannot create a staging folder: " + (ec ? ec.message() : std::string("exists")));
    return {};
  }

  // One row, given in pieces (so the image's base64 is not copied into a row buffer).
  Status write(const std::string& stem, ExportModule m, std::initializer_list<std::string_view> pieces) {
    Sink& s = sinks_[{stem, static_cast<int>(m)}];
    if (!s.file || (shard_size_ && s.rows == shard_size_)) {
      if (s.file)
        if (auto st = finish(s); !st) return st;
      std::string name = stem + "_" + std::string(reference_file_part(m));
      if (shard_size_) {
        char num[16];
        std::snprintf(num, sizeof num, "-%05d", s.shard++);
        name += num;
      }
      name += ext_;
      s.file = std::make_unique<AtomicFile>();
      if (auto st = s.file->open(staging_ / name); !st) return st;
      s.rows = 0;
      s.file_index = report_.files.size();
      ExportFile f;
      f.name = name;
      f.split = stem;
      f.module = m;
      report_.files.push_back(f);
    }
    std::size_t bytes = 0;
    for (std::string_view piece : pieces) {
      s.file->stream().write(piece.data(), static_cast<std::streamsize>(piece.size()));
      bytes += piece.size();
    }
    // Each 8 MiB, the kernel starts writing it out: the disk works while the rows are made, and
    // the fsync at the end has little left to wait for (bench/RESULTS.md, the export's disk row).
    s.file->start_writeback();
    ++s.rows;
    report_.files[s.file_index].rows++;
    report_.files[s.file_index].bytes += bytes;
    return {};
  }

  // Commits every file and moves them (and `extra` files) into the output folder.
  Status commit(const std::vector<std::pair<std::string, std::string>>& extra) {
    for (auto& [key, s] : sinks_)
      if (s.file)
        if (auto st = finish(s); !st) return st;
    for (const auto& [name, bytes] : extra)
      if (auto st = write_file_atomically(staging_ / name, bytes); !st) return st;
    std::vector<std::string> names;
    for (const ExportFile& f : report_.files) names.push_back(f.name);
    for (const auto& [name, bytes] : extra) names.push_back(name);
    for (const std::string& name : names) {
      std::error_code ec;
      std::filesystem::rename(staging_ / name, dir_ / name, ec);
      if (ec) {
        Error e = make_error("cannot move the finished file into place: " + ec.message());
        e.file = (dir_ / name).string();
        return e;
      }
    }
    created_.clear();  // the output is in place: its folders stay
    discard();
    return {};
  }

  void discard() {
    sinks_.clear();  // AtomicFile removes uncommitted temporaries
    std::error_code ec;
    if (!staging_.empty()) std::filesystem::remove_all(staging_, ec);
    staging_.clear();
    for (const auto& p : created_) std::filesystem::remove(p, ec);  // removes only empty folders
    created_.clear();
  }

 private:
  struct Sink {
    std::unique_ptr<AtomicFile> file;
    std::size_t rows = 0;
    int shard = 0;
    std::size_t file_index = 0;
  };
  Status finish(Sink& s) {
    Status st = s.file->commit();
    s.file.reset();
    return st;
  }
  Error dir_error(std::string message) const {
    Error e = make_error(std::move(message));
    e.file = dir_.string();
    return e;
  }

  std::filesystem::path dir_;
  std::string ext_;
  std::size_t shard_size_;
  ExportReport& report_;
  std::filesystem::path staging_;
  std::vector<std::filesystem::path> created_;
  std::map<std::pair<std::string, int>, Sink> sinks_;
};

}  // namespace imdial::converters
