// Reading text line by line in large blocks (JSON Lines files: IM-Dial records, predictions,
// traces, recordings). std::getline and per-byte reads cost more than parsing the JSON; this
// reads 1 MiB at a time and finds line ends with memchr, handing out views into its buffer.
#pragma once

#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace imdial {

class LineReader {
 public:
  // Lines longer than `max_line` bytes are not kept: next() reports them as overlong (their
  // bytes are consumed and dropped), so one huge line cannot exhaust memory.
  explicit LineReader(std::istream& in, std::size_t max_line);

  // The next line, without its '\n' and without one trailing '\r'. The view stays valid until
  // the next call. False at the end of the input (a last line without '\n' is still a line).
  bool next(std::string_view& line, bool& overlong);
  // 1-based number of the line last returned.
  std::int64_t line_number() const { return line_; }
  // True when reading failed (not at the end of the input).
  bool bad() const;

 private:
  bool fill();  // reads more after the unconsumed bytes; false when nothing more came

  std::istream& in_;
  std::size_t max_line_;
  std::vector<char> buffer_;
  std::size_t begin_ = 0;  // unconsumed bytes are [begin_, end_)
  std::size_t end_ = 0;
  bool eof_ = false;
  std::int64_t line_ = 0;
};

// True when a line holds only spaces and tabs (JSON Lines readers skip such lines).
bool is_blank_line(std::string_view line);

// A JSON document spread over lines, given where JSON Lines are expected (a Label Studio export:
// "[" alone on the first line, then indented tasks), fails on every line; the readers say so once
// instead. `first_line` is the first non-blank line, which did not parse; `head` the text from the
// start of the file (the first block is plenty). The message, naming the command that reads such
// a file, or nullopt when the line does not open a document ('[' that does not parse, or '{'
// alone).
std::optional<std::string> json_document_not_lines(std::string_view first_line, std::string_view head);

}  // namespace imdial
