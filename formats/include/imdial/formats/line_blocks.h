// Parsing a JSON Lines file on several threads with results in file order: the calling thread
// reads blocks of whole lines (LineReader, so the line limit holds) and an OrderedPool parses
// them, so output, error order and "first seen" rules are those of a sequential read.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <istream>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "imdial/formats/input_file.h"
#include "imdial/formats/error.h"
#include "imdial/formats/limits.h"
#include "imdial/formats/lines.h"
#include "imdial/formats/ordered_pool.h"

namespace imdial {

struct LineBlock {
  struct Line {
    std::size_t offset = 0, size = 0;
    std::int64_t number = 0;  // 1-based line number in the file
    bool overlong = false;    // longer than the limit: no text
  };
  std::string text;
  std::vector<Line> lines;
  std::string_view view(const Line& l) const { return std::string_view(text).substr(l.offset, l.size); }
};

// Whether a file is a JSON document given where JSON Lines belong is decided by its first
// non-blank line (json_document_not_lines); only the block that holds line 1 can contain it.
// One per block, told about each non-blank line in order.
class JsonDocumentCheck {
 public:
  explicit JsonDocumentCheck(const LineBlock& block)
      : block_(block), armed_(!block.lines.empty() && block.lines.front().number == 1) {}
  // The one error for the whole file when `l` is the file's first non-blank line, did not parse
  // and opens a JSON document; nullopt otherwise.
  std::optional<Error> document_error(const LineBlock::Line& l, bool parsed, std::string_view file) {
    if (!std::exchange(armed_, false) || parsed || l.overlong) return std::nullopt;
    auto message = json_document_not_lines(block_.view(l), block_.text);
    if (!message) return std::nullopt;
    return at_line(make_error(std::move(*message)), file, l.number);
  }

 private:
  const LineBlock& block_;
  bool armed_;
};

// Fills `block` with the next lines, about `target_bytes` of text; false when there were none.
bool read_line_block(LineReader& reader, LineBlock& block, std::size_t target_bytes = 4u << 20);

// work(const LineBlock&) -> Out runs on `threads` worker threads (inline when threads <= 1);
// consume(Out&&) runs on the calling thread in block order; when it returns a bool, false stops
// the reading (later blocks are neither read nor consumed). Returns false on a read error;
// `lines_read`, when given, gets the number of the last line read.
template <class Work, class Consume>
bool for_each_line_block(std::istream& in, std::size_t max_line, unsigned threads, Work work, Consume consume,
                         std::size_t block_bytes = 4u << 20, std::int64_t* lines_read = nullptr) {
  using Out = decltype(work(std::declval<const LineBlock&>()));
  LineReader reader(in, max_line);
  OrderedPool<LineBlock, Out> pool(
      threads, [&](LineBlock& block, unsigned) { return work(block); },
      [&](Out&& out) {
        if constexpr (std::is_same_v<decltype(consume(std::move(out))), bool>) {
          return consume(std::move(out));
        } else {
          consume(std::move(out));
          return true;
        }
      });
  for (LineBlock block = pool.recycle(); !pool.stopped() && read_line_block(reader, block, block_bytes);
       block = pool.recycle())
    pool.submit(std::move(block));
  pool.finish();
  if (lines_read) *lines_read = reader.line_number();
  return !reader.bad();
}

// The same over a file, with the JSON Lines limit and the default thread count. Errors: those of
// open_input (input_file.h; `what` as it takes it, "a predictions file"), nothing consumed, or
// "read error" at the last line read.
template <class Work, class Consume>
Status for_each_line_block_in_file(const std::filesystem::path& path, std::string_view what, Work work,
                                   Consume consume) {
  std::ifstream in;
  if (auto s = open_input(path, what, in); !s) return s;
  std::int64_t lines = 0;
  if (for_each_line_block(in, limits::kMaxRecordBytes, default_parse_threads(), std::move(work), std::move(consume),
                          4u << 20, &lines))
    return {};
  return at_line(make_error("read error"), path.string(), lines);
}

}  // namespace imdial
