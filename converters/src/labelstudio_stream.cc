// Streaming the root of a Label Studio export: the array is cut into its elements by a small
// bracket/string scanner (SSE2, baseline on x86-64), and each element is parsed on its own with
// simdjson's DOM parser (which picks the fastest kernel at run time). Memory stays at one chunk
// plus one task, whatever the file size.
#include <cmath>
#include <cstring>
#include <fstream>

#include "labelstudio_internal.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace imdial::converters::ls {
namespace {

bool is_ws(char c) { return c == ' ' || c == '\n' || c == '\r' || c == '\t'; }

// Scans an object element from its state; returns the index one past its closing brace, or
// npos when the buffer ends first (state kept for the next call).
struct ElementScanner {
  int depth = 0;
  bool in_string = false;
  std::size_t skip_to = 0;  // an escaped character: positions below this are not structural

  // [i, n) of buf; i is where the previous call stopped.
  std::size_t scan(const char* buf, std::size_t i, std::size_t n) {
    if (skip_to > i) i = skip_to;
#if defined(__SSE2__)
    const __m128i q = _mm_set1_epi8('"'), bs = _mm_set1_epi8('\\'), lb = _mm_set1_epi8('{'),
                  rb = _mm_set1_epi8('}'), la = _mm_set1_epi8('['), ra = _mm_set1_epi8(']');
    while (i + 16 <= n) {
      const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(buf + i));
      __m128i m = _mm_or_si128(_mm_cmpeq_epi8(v, q), _mm_cmpeq_epi8(v, bs));
      if (!in_string)
        m = _mm_or_si128(m, _mm_or_si128(_mm_or_si128(_mm_cmpeq_epi8(v, lb), _mm_cmpeq_epi8(v, rb)),
                                         _mm_or_si128(_mm_cmpeq_epi8(v, la), _mm_cmpeq_epi8(v, ra))));
      unsigned bits = static_cast<unsigned>(_mm_movemask_epi8(m));
      std::size_t block_end = i + 16;
      while (bits) {
        const std::size_t p = i + static_cast<std::size_t>(__builtin_ctz(bits));
        bits &= bits - 1;
        if (p < skip_to) continue;
        const char c = buf[p];
        if (in_string) {
          if (c == '\\') skip_to = p + 2;
          else if (c == '"') {
            in_string = false;
            // Brackets in the rest of this block were masked out while in the string: rescan.
            block_end = p + 1;
            break;
          }
        } else if (c == '"') {
          in_string = true;
        } else if (c == '{' || c == '[') {
          ++depth;
        } else if (c == '}' || c == ']') {
          if (--depth == 0) return p + 1;
        }
      }
      i = block_end;
      if (skip_to > i) i = skip_to;
    }
#endif
    for (; i < n; ++i) {
      if (i < skip_to) continue;
      const char c = buf[i];
      if (in_string) {
        if (c == '\\') skip_to = i + 2;
        else if (c == '"') in_string = false;
      } else if (c == '"') {
        in_string = true;
      } else if (c == '{' || c == '[') {
        ++depth;
      } else if (c == '}' || c == ']') {
        if (--depth == 0) return i + 1;
      }
    }
    return std::string_view::npos;
  }
};

// A byte for a message: 'c' when printable ASCII, else its hex value (the message stays one line
// of valid UTF-8 whatever the file holds).
std::string shown(char c) {
  const auto u = static_cast<unsigned char>(c);
  if (u > 0x20 && u < 0x7F) return std::string("'") + c + "'";
  static constexpr char kHex[] = "0123456789abcdef";
  return std::string("byte 0x") + kHex[u >> 4] + kHex[u & 0xF];
}

Error at(std::string_view file, std::uint64_t offset, std::string message) {
  Error e = make_error(std::move(message));
  e.file = std::string(file);
  e.offset = static_cast<std::int64_t>(offset);
  return e;
}

// The root-level state machine over a buffer that is refilled from `more` (returns false at EOF).
class RootSplitter {
 public:
  RootSplitter(std::string_view file, const std::function<bool(const TaskText&)>& fn) : file_(file), fn_(fn) {}

  // buf[0, n) holds bytes from file offset `base`. Returns how many leading bytes are consumed
  // (the rest is an element in progress that must be kept), or an error.
  Result<std::size_t> feed(const char* buf, std::size_t n, std::uint64_t base, bool eof) {
    std::size_t i = resume_;
    resume_ = 0;
    std::size_t consumed = 0;
    while (true) {
      if (state_ == State::kInElement) {
        std::size_t end = scanner_.scan(buf, i, n);
        if (end == std::string_view::npos) {
          if (eof) return at(file_, base + n, "unexpected end of file inside task " + std::to_string(index_));
          // Keep the element from its start; the scanner resumes where it stopped.
          const std::size_t start = element_start_;
          resume_ = n - start;
          scanner_.skip_to = scanner_.skip_to > start ? scanner_.skip_to - start : 0;
          element_start_ = 0;
          return start;
        }
        TaskText t{std::string_view(buf + element_start_, end - element_start_), base + element_start_, index_++};
        if (!fn_(t)) {
          stopped_ = true;
          return n;
        }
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
          if (state_ == State::kBeforeRoot) return at(file_, base + n, "empty file (expected a JSON array of tasks or one task object)");
          if (state_ != State::kAfterRoot)
            return at(file_, base + n, "unexpected end of file (the task array is not closed with ']')");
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
            return at(file_, base + i, "expected '[' (a task array) or '{' (one task), got " + shown(c));
          }
          break;
        case State::kFirstElement:
          if (c == ']') {
            state_ = State::kAfterRoot;
            ++i;
          } else if (c == '{') {
            start_element(i);
          } else {
            return at(file_, base + i, "expected a task object '{', got " + shown(c));
          }
          break;
        case State::kNextElement:
          if (c == '{') start_element(i);
          else return at(file_, base + i, "expected a task object '{' after ',', got " + shown(c));
          break;
        case State::kAfterElement:
          if (c == ',') {
            state_ = State::kNextElement;
            ++i;
          } else if (c == ']') {
            state_ = State::kAfterRoot;
            ++i;
          } else {
            return at(file_, base + i, std::string("expected ',' or ']' after task ") + std::to_string(index_ - 1) +
                                           ", got " + shown(c));
          }
          break;
        case State::kAfterRoot:
          return at(file_, base + i, "unexpected content after the end of the JSON document");
        case State::kInElement: break;
      }
      consumed = i;
    }
  }
  bool stopped() const { return stopped_; }

 private:
  enum class State { kBeforeRoot, kFirstElement, kNextElement, kAfterElement, kAfterRoot, kInElement };
  void start_element(std::size_t i) {
    state_ = State::kInElement;
    element_start_ = i;
    scanner_ = ElementScanner{};
  }

  std::string_view file_;
  const std::function<bool(const TaskText&)>& fn_;
  State state_ = State::kBeforeRoot;
  bool root_is_array_ = false;
  bool stopped_ = false;
  ElementScanner scanner_;
  std::size_t element_start_ = 0;
  std::size_t resume_ = 0;  // where scanning restarts in the next buffer
  std::size_t index_ = 0;
};

}  // namespace

Status for_each_task_in_text(std::string_view text, std::string_view file_name,
                             const std::function<bool(const TaskText&)>& fn) {
  RootSplitter s(file_name, fn);
  auto r = s.feed(text.data(), text.size(), 0, true);
  if (!r) return r.error();
  return {};
}

Status for_each_task_in_file(const std::filesystem::path& path, const std::function<bool(const TaskText&)>& fn,
                             std::uint64_t* bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    Error e = make_error("cannot open file");
    e.file = path.string();
    return e;
  }
  const std::string name = path.string();
  RootSplitter s(name, fn);
  std::size_t chunk = std::size_t{4} << 20;
  std::string buf(chunk, '\0');
  std::size_t have = 0;       // bytes in buf
  std::uint64_t base = 0;     // file offset of buf[0]
  bool eof = false;
  while (!eof) {
    if (have == buf.size()) buf.resize(buf.size() * 2);  // one task larger than the buffer
    in.read(buf.data() + have, static_cast<std::streamsize>(buf.size() - have));
    const std::size_t got = static_cast<std::size_t>(in.gcount());
    if (in.bad()) {
      Error e = make_error("read error");
      e.file = name;
      return e;
    }
    have += got;
    eof = got == 0 || in.eof();
    auto consumed = s.feed(buf.data(), have, base, eof);
    if (!consumed) return consumed.error();
    if (s.stopped()) break;
    const std::size_t keep = have - *consumed;
    if (*consumed > 0 && keep > 0) std::memmove(buf.data(), buf.data() + *consumed, keep);
    base += *consumed;
    have = keep;
  }
  if (bytes) *bytes = base + have;
  return {};
}

Result<simdjson::dom::element> TaskParser::parse(const TaskText& task, std::string_view file_name) {
  simdjson::dom::element e;
  auto err = parser_.parse(task.text.data(), task.text.size()).get(e);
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
