#include "imdial/formats/lines.h"
#include "imdial/formats/line_blocks.h"

#include <algorithm>
#include <cstring>
#include <istream>

namespace imdial {
namespace {
constexpr std::size_t kBlock = 1 << 20;
}

LineReader::LineReader(std::istream& in, std::size_t max_line) : in_(in), max_line_(max_line) {}

bool LineReader::bad() const { return in_.bad(); }

bool LineReader::fill() {
  if (eof_) return false;
  if (begin_ > 0) {  // keep the unconsumed tail at the front
    std::memmove(buffer_.data(), buffer_.data() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  if (buffer_.size() - end_ < kBlock) buffer_.resize(std::max(buffer_.size() * 2, end_ + kBlock));
  const std::streamsize got =
      in_.rdbuf()->sgetn(buffer_.data() + end_, static_cast<std::streamsize>(buffer_.size() - end_));
  if (got <= 0) {
    eof_ = true;
    in_.setstate(std::ios::eofbit);
    return false;
  }
  end_ += static_cast<std::size_t>(got);
  return true;
}

bool LineReader::next(std::string_view& line, bool& overlong) {
  overlong = false;
  std::size_t scanned = begin_;  // bytes before this are known to hold no '\n'
  for (;;) {
    const char* start = buffer_.data() + begin_;
    const void* nl = end_ > scanned ? std::memchr(buffer_.data() + scanned, '\n', end_ - scanned) : nullptr;
    if (nl) {
      const std::size_t len = static_cast<const char*>(nl) - start;
      begin_ += len + 1;
      ++line_;
      if (overlong || len > max_line_) {
        overlong = true;
        line = {};
        return true;
      }
      line = std::string_view(start, len);
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      return true;
    }
    if (end_ - begin_ > max_line_) {  // drop what we have of an overlong line, keep looking
      overlong = true;
      begin_ = end_;
    }
    const std::size_t pending = end_ - begin_;
    if (!fill()) {
      if (pending == 0 && !overlong) return false;
      ++line_;
      line = overlong ? std::string_view() : std::string_view(buffer_.data() + begin_, pending);
      begin_ = end_;
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      return true;
    }
    scanned = begin_ + pending;
  }
}

bool read_line_block(LineReader& reader, LineBlock& block, std::size_t target_bytes) {
  block.text.clear();
  block.lines.clear();
  block.text.reserve(target_bytes + (64u << 10));  // one allocation per block in the common case
  std::string_view line;
  bool overlong = false;
  while (block.text.size() < target_bytes && reader.next(line, overlong)) {
    block.lines.push_back({block.text.size(), line.size(), reader.line_number(), overlong});
    block.text.append(line);
  }
  return !block.lines.empty();
}

bool is_blank_line(std::string_view line) {
  return line.find_first_not_of(" \t") == std::string_view::npos;
}

std::optional<std::string> json_document_not_lines(std::string_view first_line, std::string_view head) {
  const auto b = first_line.find_first_not_of(" \t\r\xEF\xBB\xBF");  // a UTF-8 BOM too
  if (b == std::string_view::npos) return std::nullopt;
  const std::string_view t = first_line.substr(b, first_line.find_last_not_of(" \t\r") + 1 - b);
  // "[1,2]" parses, and is reported as what it is ("expected an object, got an array").
  const bool opens_array = t[0] == '[' && t.back() != ']';
  if (!opens_array && t != "{") return std::nullopt;
  head = head.substr(0, std::size_t{1} << 16);
  const auto has = [&](std::string_view key) { return head.find(key) != std::string_view::npos; };
  if (has("\"annotations\"") || has("\"predictions\"") || has("\"data\""))
    return std::string("a Label Studio export (one JSON document), not JSON Lines: read it with `imdial ingest labelstudio`");
  if (has("\"bbox_cands\"") || has("\"instruction\""))
    return std::string("a PROGrasp JSON list (one JSON document), not JSON Lines: read it with `imdial convert --from prograsp`");
  return std::string("one JSON document, not JSON Lines (one JSON object per line)");
}

}  // namespace imdial
