// Streaming the root of a Label Studio export: the file is read in chunks, each chunk is cut
// into its elements by a bracket/string scanner (SSE2, baseline on x86-64), and each element is
// parsed on its own, in place, with simdjson's DOM parser (which picks the fastest kernel at run
// time). Memory is the chunks in use, whatever the file size.
#include <cmath>
#include <cstring>
#include <fstream>

#include "imdial/formats/input_file.h"
#include "labelstudio_stream.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace imdial::converters::ls {
namespace {

bool is_ws(char c) { return c == ' ' || c == '\n' || c == '\r' || c == '\t'; }

// Finds where an object element ends, 64 bytes at a time, without a branch per quote: the
// string and escape masks are computed for the whole block the way simdjson's stage 1 does it
// (simdjson's escape_scanner and prefix-xor; Apache-2.0/MIT), and only the brackets outside
// strings are walked one by one to track the depth. A backslash escapes the next byte wherever
// it is (outside a string it is invalid JSON, which the parser then reports).
struct ElementScanner {
  int depth = 0;
  bool in_string = false;     // at the scan position
  bool next_escaped = false;  // the byte at the scan position is escaped

  // Scans buf[i, n); returns the index one past the closing bracket, or npos when the buffer
  // ends first (the state then holds at n, for the next call to resume there).
  std::size_t scan(const char* buf, std::size_t i, std::size_t n) {
#if defined(__SSE2__)
    for (; i + 64 <= n; i += 64) {
      const Masks m = masks(buf + i);
      const std::uint64_t escaped = escaped_bytes(m.backslash);
      const std::uint64_t quote = m.quote & ~escaped;
      const std::uint64_t strings = prefix_xor(quote) ^ (in_string ? ~std::uint64_t{0} : 0);
      std::uint64_t brackets = (m.open | m.close) & ~strings;
      while (brackets) {
        const int bit = __builtin_ctzll(brackets);
        brackets &= brackets - 1;
        if ((m.open >> bit) & 1) {
          ++depth;
        } else if (--depth == 0) {
          return i + static_cast<std::size_t>(bit) + 1;  // the state is dropped with the element
        }
      }
      in_string = strings >> 63;
    }
#endif
    for (; i < n; ++i) {
      if (next_escaped) {
        next_escaped = false;
        continue;
      }
      const char c = buf[i];
      if (c == '\\') next_escaped = true;
      else if (c == '"') in_string = !in_string;
      else if (in_string) continue;
      else if (c == '{' || c == '[') ++depth;
      else if ((c == '}' || c == ']') && --depth == 0) return i + 1;
    }
    return std::string_view::npos;
  }

 private:
#if defined(__SSE2__)
  struct Masks {
    std::uint64_t quote = 0, backslash = 0, open = 0, close = 0;
  };
  static Masks masks(const char* p) {
    const __m128i q = _mm_set1_epi8('"'), bs = _mm_set1_epi8('\\'), lb = _mm_set1_epi8('{'),
                  rb = _mm_set1_epi8('}'), la = _mm_set1_epi8('['), ra = _mm_set1_epi8(']');
    Masks m;
    for (int k = 0; k < 4; ++k) {
      const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16 * k));
      auto bits = [&](__m128i x) {
        return static_cast<std::uint64_t>(static_cast<unsigned>(_mm_movemask_epi8(x))) << (16 * k);
      };
      m.quote |= bits(_mm_cmpeq_epi8(v, q));
      m.backslash |= bits(_mm_cmpeq_epi8(v, bs));
      m.open |= bits(_mm_or_si128(_mm_cmpeq_epi8(v, lb), _mm_cmpeq_epi8(v, la)));
      m.close |= bits(_mm_or_si128(_mm_cmpeq_epi8(v, rb), _mm_cmpeq_epi8(v, ra)));
    }
    return m;
  }
  // The bytes escaped by a backslash: in a run of backslashes every second one is escaped, and
  // an odd run also escapes the byte after it.
  std::uint64_t escaped_bytes(std::uint64_t backslash) {
    if (!backslash) {
      const std::uint64_t e = next_escaped ? 1 : 0;
      next_escaped = false;
      return e;
    }
    constexpr std::uint64_t kOdd = 0xAAAAAAAAAAAAAAAAull;
    const std::uint64_t first = next_escaped ? 1 : 0;
    const std::uint64_t potential = backslash & ~first;
    const std::uint64_t code = (((potential << 1) | kOdd) - potential) ^ (kOdd | potential);
    const std::uint64_t escaped = code ^ (backslash | first);
    next_escaped = ((code & backslash) >> 63) != 0;
    return escaped;
  }
  // Bit k = xor of bits 0..k: set from an opening quote up to (not including) its closing one.
  static std::uint64_t prefix_xor(std::uint64_t x) {
    x ^= x << 1;
    x ^= x << 2;
    x ^= x << 4;
    x ^= x << 8;
    x ^= x << 16;
    x ^= x << 32;
    return x;
  }
#endif
};

// A byte for a message: 'c' when printable ASCII, else its hex value (the message stays one line
// of valid UTF-8 whatever the file holds).
std::string shown(char c) {
  const auto u = static_cast<unsigned char>(c);
  if (u > 0x20 && u < 0x7F) return std::string("'") + c + "'";
  static constexpr char kHex[] = "0123456789abcdef";
  return std::string("byte 0x") + kHex[u >> 4] + kHex[u & 0xF];
}

// The root-level state machine over a buffer that is refilled from `more` (returns false at EOF).
class RootSplitter {
 public:
  // Each element found goes to `out`.
  RootSplitter(std::string_view file, std::vector<TaskText>& out) : file_(file), out_(out) {}

  // buf[0, n) holds bytes from file offset `base`, and buf[0, readable) may be read (readable >= n:
  // padding after the data). Returns how many leading bytes are consumed (the rest is an element
  // in progress that must be kept), or an error.
  Result<std::size_t> feed(const char* buf, std::size_t n, std::size_t readable, std::uint64_t base, bool eof) {
    std::size_t i = resume_;
    resume_ = 0;
    std::size_t consumed = 0;
    while (true) {
      if (state_ == State::kInElement) {
        std::size_t end = scanner_.scan(buf, i, n);
        if (end == std::string_view::npos) {
          if (eof) return error_at(base + n, "unexpected end of file inside task " + std::to_string(index_));
          // Keep the element from its start; the scanner resumes where it stopped.
          const std::size_t start = element_start_;
          resume_ = n - start;
          element_start_ = 0;
          return start;
        }
        out_.push_back({std::string_view(buf + element_start_, end - element_start_), base + element_start_, index_++,
                        end + simdjson::SIMDJSON_PADDING <= readable});
        state_ = root_is_array_ ? State::kAfterElement : State::kAfterRoot;
        i = end;
        consumed = end;
        continue;
      }
      while (i < n && is_ws(buf[i])) ++i;
      if (i >= n) {
        consumed = n;
        resume_ = 0;
        if (eof) {
          if (state_ == State::kBeforeRoot) return error_at(base + n, "empty file (expected a JSON array of tasks or one task object)");
          if (state_ != State::kAfterRoot)
            return error_at(base + n, "unexpected end of file (the task array is not closed with ']')");
        }
        return consumed;
      }
      const char c = buf[i];
      switch (state_) {
        case State::kBeforeRoot:
          if (c == '[') {
            root_is_array_ = true;
            state_ = State::kFirstElement;
            ++i;
          } else if (c == '{') {
            start_element(i);
          } else {
            return error_at(base + i, "expected '[' (a task array) or '{' (one task), got " + shown(c));
          }
          break;
        case State::kFirstElement:
          if (c == ']') {
            state_ = State::kAfterRoot;
            ++i;
          } else if (c == '{') {
            start_element(i);
          } else {
            return error_at(base + i, "expected a task object '{', got " + shown(c));
          }
          break;
        case State::kNextElement:
          if (c == '{') start_element(i);
          else return error_at(base + i, "expected a task object '{' after ',', got " + shown(c));
          break;
        case State::kAfterElement:
          if (c == ',') {
            state_ = State::kNextElement;
            ++i;
          } else if (c == ']') {
            state_ = State::kAfterRoot;
            ++i;
          } else {
            return error_at(base + i, std::string("expected ',' or ']' after task ") + std::to_string(index_ - 1) +
                                           ", got " + shown(c));
          }
          break;
        case State::kAfterRoot:
          return error_at(base + i, "unexpected content after the end of the JSON document");
        case State::kInElement: break;
      }
      consumed = i;
    }
  }

 private:
  Error error_at(std::uint64_t offset, std::string message) const {
    return at_offset(make_error(std::move(message)), file_, static_cast<std::int64_t>(offset));
  }
  enum class State { kBeforeRoot, kFirstElement, kNextElement, kAfterElement, kAfterRoot, kInElement };
  void start_element(std::size_t i) {
    state_ = State::kInElement;
    element_start_ = i;
    scanner_ = ElementScanner{};
  }

  std::string_view file_;
  std::vector<TaskText>& out_;
  State state_ = State::kBeforeRoot;
  bool root_is_array_ = false;
  ElementScanner scanner_;
  std::size_t element_start_ = 0;
  std::size_t resume_ = 0;  // where scanning restarts in the next buffer
  std::size_t index_ = 0;
};

}  // namespace

Status for_each_task_chunk_in_text(std::string_view text, std::string_view file_name, const TaskChunkFn& fn,
                                   std::size_t chunk_bytes) {
  TaskChunk chunk;
  RootSplitter s(file_name, chunk.tasks);
  // Views into `text`, cut into chunks of about chunk_bytes; the splitter sees one window at a time.
  std::size_t at = 0;    // where the last window ended
  std::size_t done = 0;  // bytes before this are consumed (done <= at)
  while (true) {
    const std::size_t end = std::min(text.size(), at + chunk_bytes);
    const bool eof = end == text.size();
    auto consumed = s.feed(text.data() + done, end - done, text.size() - done, done, eof);
    if (!chunk.tasks.empty() && !fn(chunk)) return {};
    chunk.tasks.clear();
    if (!consumed) return consumed.error();
    if (eof) return {};
    done += *consumed;
    at = end;
  }
}

Status for_each_task_chunk_in_file(const std::filesystem::path& path, const TaskChunkFn& fn, std::uint64_t* bytes,
                                   std::size_t chunk_bytes) {
  constexpr std::size_t kPad = simdjson::SIMDJSON_PADDING;
  std::ifstream in;
  if (auto s = open_input(path, "a Label Studio export (JSON)", in); !s) return s;
  const std::string name = path.string();
  TaskChunk chunk;
  std::string carry;          // an element in progress, moved to the next chunk's buffer
  RootSplitter s(name, chunk.tasks);
  std::size_t have = 0;       // bytes in chunk.bytes
  std::uint64_t base = 0;     // file offset of chunk.bytes[0]
  bool eof = false;
  while (!eof) {
    // Data fills at most size - kPad, so every element is padded. Growing is safe: the chunk
    // holds no elements yet (one task larger than the buffer).
    if (chunk.bytes.size() < chunk_bytes + kPad) chunk.bytes.resize(chunk_bytes + kPad);
    if (have == chunk.bytes.size() - kPad) chunk.bytes.resize(2 * have + kPad);
    in.read(chunk.bytes.data() + have, static_cast<std::streamsize>(chunk.bytes.size() - kPad - have));
    const std::size_t got = static_cast<std::size_t>(in.gcount());
    if (in.bad()) {
      Error e = make_error("read error");
      e.file = name;
      return e;
    }
    have += got;
    eof = got == 0 || in.eof();
    auto consumed = s.feed(chunk.bytes.data(), have, chunk.bytes.size(), base, eof);
    const std::size_t used = consumed ? *consumed : have;
    const std::size_t keep = have - used;
    if (!chunk.tasks.empty()) {
      carry.assign(chunk.bytes.data() + used, keep);
      if (!fn(chunk)) return {};
      chunk.tasks.clear();
      if (chunk.bytes.size() < std::max(chunk_bytes, keep) + kPad) chunk.bytes.resize(std::max(chunk_bytes, keep) + kPad);
      std::memcpy(chunk.bytes.data(), carry.data(), keep);
    } else if (used > 0 && keep > 0) {
      std::memmove(chunk.bytes.data(), chunk.bytes.data() + used, keep);
    }
    if (!consumed) return consumed.error();
    base += used;
    have = keep;
  }
  if (bytes) *bytes = base + have;
  return {};
}

Result<simdjson::dom::element> TaskParser::parse(const TaskText& task, std::string_view file_name) {
  simdjson::dom::element e;
  // In place when padded; otherwise simdjson first copies the text into its own padded buffer.
  auto err = parser_.parse(task.text.data(), task.text.size(), !task.padded).get(e);
  if (!err) return e;
  Error out = make_error(describe_json_error(err), "task " + std::to_string(task.index));
  out.file = std::string(file_name);
  auto off = json_error_offset(task.text);
  out.offset = static_cast<std::int64_t>(task.offset + (off ? *off : 0));
  return out;
}

std::optional<std::string> id_text(simdjson::dom::element e) {
  std::int64_t i = 0;
  std::uint64_t u = 0;
  std::string_view s;
  double d = 0;
  if (e.get(i) == simdjson::SUCCESS) return std::to_string(i);
  if (e.get(u) == simdjson::SUCCESS) return std::to_string(u);
  if (e.get(s) == simdjson::SUCCESS) return std::string(s);
  if (e.get(d) == simdjson::SUCCESS && std::floor(d) == d && std::fabs(d) < 9e15)
    return std::to_string(static_cast<std::int64_t>(d));
  return std::nullopt;
}

}  // namespace imdial::converters::ls
