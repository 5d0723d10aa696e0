// The IM-Dial reader: every command reads IM-Dial files through it, so every command reports the
// same errors the same way (formats/IMDIAL.md, "Reading and writing"):
//   FILE: no such file | is a folder, not an IM-Dial file | cannot open file
//   FILE:LINE: FIELD: MESSAGE   one per bad line (syntax, types, limits, references), reading goes on
//   FILE:LINE: id: duplicate record id 'X'   a later record of a repeated id (check_unique_ids)
//   FILE:1: a Label Studio export (one JSON document), not JSON Lines: read it with ...
//                               a JSON document where JSON Lines belong: once, stopping the read
//   FILE: no records            nothing but blank lines (unless ReadOptions::allow_empty)
//   FILE:LINE: read error
// The file is read in blocks of lines that worker threads parse (line_blocks.h); records and
// errors reach the caller in file order on the calling thread, so what a caller sees does not
// depend on the thread count. imdial_io.h has the convenience forms (read_imdial_file, ...).
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <istream>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "imdial/formats/error.h"
#include "imdial/formats/id_index.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/formats/line_blocks.h"
#include "imdial/formats/lines.h"

namespace imdial {

class ImdialReader {
 public:
  // `threads` parse blocks of about `block_bytes` of lines (neither changes what is read).
  explicit ImdialReader(ReadOptions options = {}, unsigned threads = default_parse_threads(),
                        std::size_t block_bytes = 4u << 20)
      : options_(options), threads_(threads), block_bytes_(block_bytes) {}

  // Reads every record of `file`. For each good record, in file order, on the calling thread:
  // consume(project(std::move(record)), line). `project` runs on the parsing threads: a caller
  // that keeps only part of each record (eval keeps its target) drops the rest there. When
  // consume runs, errors() holds the errors of the lines before the record, so a caller can stop
  // producing output after the first one. When consume returns a bool, false stops the reading
  // there (nothing after that record is read or reported). Ids must be unique within one call.
  // Returns the error that stopped the reading (the file cannot be opened, or a read error); bad
  // lines are not such errors, they are in errors().
  template <class Project, class Consume>
  Status read(const std::filesystem::path& file, Project project, Consume consume);
  template <class Project, class Consume>
  Status read(std::istream& in, std::string_view name, Project project, Consume consume);
  // The same, keeping whole records: consume(Record&&, line).
  template <class Consume>
  Status read(const std::filesystem::path& file, Consume consume) {
    return read(file, keep_record, std::move(consume));
  }
  template <class Consume>
  Status read(std::istream& in, std::string_view name, Consume consume) {
    return read(in, name, keep_record, std::move(consume));
  }

  // The bad lines so far, in line order.
  const std::vector<Error>& errors() const { return errors_; }
  std::vector<Error> take_errors() { return std::move(errors_); }

  // Opens `file` for reading: "no such file", "is a folder, not an IM-Dial file" or "cannot open
  // file" (with the file set) when it cannot.
  static Status open(const std::filesystem::path& file, std::ifstream& in);

 private:
  static Record keep_record(Record&& r) { return std::move(r); }

  // Ids seen in one read, kept in one arena (a set of half a million strings costs more than
  // parsing them).
  class SeenIds {
   public:
    bool insert(std::string_view id);  // false: seen before

   private:
    std::string arena_;
    std::vector<std::pair<std::size_t, std::size_t>> spans_;  // (offset, size) in arena_
    IdIndex index_;
  };

  Error duplicate_id(std::string_view id, std::string_view name, std::int64_t line) const;

  ReadOptions options_;
  unsigned threads_;
  std::size_t block_bytes_;
  std::vector<Error> errors_;
};

template <class Project, class Consume>
Status ImdialReader::read(const std::filesystem::path& file, Project project, Consume consume) {
  std::ifstream in;
  if (auto s = open(file, in); !s) return s;
  return read(in, file.string(), std::move(project), std::move(consume));
}

template <class Project, class Consume>
Status ImdialReader::read(std::istream& in, std::string_view name, Project project, Consume consume) {
  using Item = std::decay_t<decltype(project(std::declval<Record&&>()))>;
  struct Parsed {
    // (line, id, projected record); the id is kept for the duplicate check, which runs in order.
    std::vector<std::tuple<std::int64_t, std::string, Item>> items;
    std::vector<Error> errors;
    std::optional<Error> document;  // the file is a JSON document, not JSON Lines
  };
  const std::string file(name);
  SeenIds seen;
  std::int64_t last_line = 0;
  bool any_line = false;
  std::optional<Error> document;
  const bool ok = for_each_line_block(
      in, limits::kMaxRecordBytes, threads_,
      [&](const LineBlock& block) {
        Parsed out;
        out.items.reserve(block.lines.size());
        JsonDocumentCheck document_check(block);
        for (const LineBlock::Line& l : block.lines) {
          auto rec = parse_imdial_line(block.view(l), l.overlong, options_, file, l.number);
          if (!rec) continue;  // a blank line holds no record
          if ((out.document = document_check.document_error(l, rec->ok(), file))) return out;
          if (!*rec) {
            out.errors.push_back(std::move(rec->error()));
            continue;
          }
          std::string id = (*rec)->id;
          out.items.emplace_back(l.number, std::move(id), project(std::move(**rec)));
        }
        return out;
      },
      [&](Parsed&& block) {
        if (block.document) {
          document = std::move(block.document);
          return false;
        }
        any_line = any_line || !block.items.empty() || !block.errors.empty();
        // Errors and records of one block are merged by line, so errors stay in file order and a
        // record sees only the errors before it.
        auto e = block.errors.begin();
        for (auto& [line, id, item] : block.items) {
          for (; e != block.errors.end() && e->line < line; ++e) errors_.push_back(std::move(*e));
          if (options_.check_unique_ids && !seen.insert(id)) {
            errors_.push_back(duplicate_id(id, file, line));
            continue;
          }
          if constexpr (std::is_same_v<decltype(consume(std::move(item), line)), bool>) {
            if (!consume(std::move(item), line)) return false;
          } else {
            consume(std::move(item), line);
          }
        }
        for (; e != block.errors.end(); ++e) errors_.push_back(std::move(*e));
        return true;
      },
      block_bytes_, &last_line);
  if (!ok) return at_line(make_error("read error"), file, last_line);
  if (document) return std::move(*document);
  if (!any_line && errors_.empty() && !options_.allow_empty) {
    return file_error(file, "no records");
  }
  return {};
}

}  // namespace imdial
