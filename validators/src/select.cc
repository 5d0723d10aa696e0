// --where and --ids (select.h): the expression's tokens, a recursive-descent parser into a small
// tree, and its evaluation on one record. Pure but for read_id_list and findings_by_record.
#include "imdial/validators/select.h"

#include <fnmatch.h>
#include <re2/re2.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <variant>

#include "imdial/formats/input_file.h"
#include "imdial/formats/text.h"
#include "imdial/validators/dataset.h"
#include "imdial/validators/lexicon.h"
#include "imdial/validators/validate.h"

namespace imdial::validators {

enum class Field { kSplit, kId, kImage, kCategory, kTargetCategory, kRegions, kCandidates, kRounds, kUtterance,
                   kQuestion, kAnswer, kFinding, kHasCloud };
enum class Op { kEq, kNe, kLt, kLe, kGt, kGe, kContains, kMatches };

namespace {

struct FieldInfo {
  std::string_view name;
  Field field;
  enum Kind { kText, kNumber, kSplitName, kRule, kFlag } kind;
};
constexpr std::array<FieldInfo, 13> kFields = {{
    {"split", Field::kSplit, FieldInfo::kSplitName},
    {"id", Field::kId, FieldInfo::kText},
    {"image", Field::kImage, FieldInfo::kText},
    {"category", Field::kCategory, FieldInfo::kText},
    {"target.category", Field::kTargetCategory, FieldInfo::kText},
    {"regions", Field::kRegions, FieldInfo::kNumber},
    {"candidates", Field::kCandidates, FieldInfo::kNumber},
    {"rounds", Field::kRounds, FieldInfo::kNumber},
    {"utterance", Field::kUtterance, FieldInfo::kText},
    {"question", Field::kQuestion, FieldInfo::kText},
    {"answer", Field::kAnswer, FieldInfo::kText},
    {"finding", Field::kFinding, FieldInfo::kRule},
    {"has_cloud", Field::kHasCloud, FieldInfo::kFlag},
}};

struct Token {
  enum Kind { kWord, kString, kOp, kOpen, kClose, kEnd } kind = kEnd;
  std::string text;
  std::size_t offset = 0;
};

}  // namespace

struct RecordFilter::Node {
  enum Kind { kAnd, kOr, kNot, kTest } kind = kTest;
  std::vector<std::shared_ptr<const Node>> children;
  Field field = Field::kId;
  Op op = Op::kEq;
  std::string value;  // for text: lower-cased for category, as given otherwise
  std::int64_t number = 0;
  Split split = Split::kUnassigned;
  // contains and matches: RE2 (linear time in the text, no recursion: a long utterance or a
  // pattern like (.*)*x cannot crash or hang a command), UTF-8, case folded.
  std::shared_ptr<const re2::RE2> regex;
};

namespace {

using Node = RecordFilter::Node;

std::string category_pattern(std::string_view text);

class Parser {
 public:
  Parser(std::string_view text, std::string_view option) : text_(text), option_(option) {}

  Result<std::shared_ptr<const Node>> parse() {
    if (auto s = tokenize(); !s) return s.error();
    if (tokens_.size() == 1) return fail(0, "an empty expression (e.g. split == val and category == \"coke can\")");
    auto root = expr();
    if (!error_ && peek().kind != Token::kEnd) fail(peek().offset, "unexpected '" + peek().text + "' (expected and, or or the end)");
    if (error_) return *error_;
    return root;
  }
  bool needs_findings = false;

 private:
  Error fail(std::size_t offset, const std::string& message) {
    if (!error_) {
      std::int64_t line = 1, column = 1;
      for (std::size_t i = 0; i < offset && i < text_.size(); ++i) {
        if (text_[i] == '\n') {
          ++line;
          column = 1;
        } else {
          ++column;
        }
      }
      error_ = make_error(std::to_string(line) + ":" + std::to_string(column) + ": " + message, std::string(option_));
    }
    return *error_;
  }

  static bool word_byte(char c) {
    // Bytes of UTF-8 sequences are letters too: `id == café*` is one word.
    return std::isalnum(static_cast<unsigned char>(c)) || static_cast<unsigned char>(c) >= 0x80 ||
           std::string_view("-_.*?[]/").find(c) != std::string_view::npos;
  }

  Status tokenize() {
    std::size_t i = 0;
    while (i < text_.size()) {
      const char c = text_[i];
      if (std::isspace(static_cast<unsigned char>(c))) {
        ++i;
      } else if (c == '(' || c == ')') {
        tokens_.push_back({c == '(' ? Token::kOpen : Token::kClose, std::string(1, c), i++});
      } else if (c == '"' || c == '\'') {
        const std::size_t start = i++;
        std::string s;
        while (i < text_.size() && text_[i] != c) {
          if (text_[i] == '\\' && i + 1 < text_.size()) ++i;
          s += text_[i++];
        }
        if (i >= text_.size()) return fail(start, "a string without its closing " + std::string(1, c));
        ++i;
        tokens_.push_back({Token::kString, s, start});
      } else if (std::string_view("=!<>").find(c) != std::string_view::npos) {
        const std::size_t start = i;
        std::string op(1, c);
        if (i + 1 < text_.size() && text_[i + 1] == '=') op += '=';
        i += op.size();
        if (op == "=" || op == "!") return fail(start, "'" + op + "' is not an operator (==, !=, <, <=, >, >=)");
        tokens_.push_back({Token::kOp, op, start});
      } else if (word_byte(c)) {
        const std::size_t start = i;
        while (i < text_.size() && word_byte(text_[i])) ++i;
        tokens_.push_back({Token::kWord, std::string(text_.substr(start, i - start)), start});
      } else {
        return fail(i, "unexpected character '" + std::string(1, c) + "'");
      }
    }
    tokens_.push_back({Token::kEnd, "the end", text_.size()});
    return {};
  }

  const Token& peek() const { return tokens_[pos_]; }
  const Token& next() { return tokens_[std::min(pos_++, tokens_.size() - 1)]; }
  bool keyword(std::string_view k) const { return peek().kind == Token::kWord && peek().text == k; }

  std::shared_ptr<const Node> combine(Node::Kind kind, std::shared_ptr<const Node> a, std::shared_ptr<const Node> b) {
    auto n = std::make_shared<Node>();
    n->kind = kind;
    n->children = {std::move(a), std::move(b)};
    return n;
  }

  std::shared_ptr<const Node> expr() {
    auto left = term();
    while (!error_ && keyword("or")) {
      next();
      left = combine(Node::kOr, left, term());
    }
    return left;
  }
  std::shared_ptr<const Node> term() {
    auto left = factor();
    while (!error_ && keyword("and")) {
      next();
      left = combine(Node::kAnd, left, factor());
    }
    return left;
  }
  std::shared_ptr<const Node> factor() {
    if (error_) return nullptr;
    // Deep nesting would overflow the stack (here, and when the tree is evaluated or freed).
    if (++depth_ > kMaxDepth) {
      fail(peek().offset, "nested deeper than " + std::to_string(kMaxDepth) + " levels");
      return nullptr;
    }
    struct Leave {
      int& d;
      ~Leave() { --d; }
    } leave{depth_};
    if (keyword("not")) {
      next();
      auto n = std::make_shared<Node>();
      n->kind = Node::kNot;
      n->children = {factor()};
      return n;
    }
    if (peek().kind == Token::kOpen) {
      next();
      auto inner = expr();
      if (!error_ && peek().kind != Token::kClose) fail(peek().offset, "expected ')' before '" + peek().text + "'");
      next();
      return inner;
    }
    return test();
  }

  std::shared_ptr<const Node> test() {
    // A long and/or chain is a deep tree too (left-deep): bound the tests as well.
    if (++tests_ > kMaxTests) {
      fail(peek().offset, "more than " + std::to_string(kMaxTests) + " tests in one expression (use --ids FILE for long lists)");
      return nullptr;
    }
    const Token& f = next();
    if (f.kind != Token::kWord) {
      fail(f.offset, "expected a field (" + field_names() + "), got '" + f.text + "'");
      return nullptr;
    }
    const FieldInfo* info = nullptr;
    for (const FieldInfo& x : kFields)
      if (x.name == f.text) info = &x;
    if (!info) {
      std::string_view best;
      // A suggestion only when the typo is close for its length ("x" is not a typo of "id").
      std::size_t best_d = std::min<std::size_t>(3, std::max<std::size_t>(1, f.text.size() / 3)) + 1;
      for (const FieldInfo& x : kFields)
        if (std::size_t d = edit_distance(f.text, x.name); d < best_d) best_d = d, best = x.name;
      fail(f.offset, "unknown field '" + f.text + "'" + (best.empty() ? " (fields: " + field_names() + ")" : ", did you mean '" + std::string(best) + "'?"));
      return nullptr;
    }
    auto n = std::make_shared<Node>();
    n->field = info->field;
    if (info->kind == FieldInfo::kFlag) return n;
    const Token& o = next();
    static const std::array<std::pair<std::string_view, Op>, 8> kOps = {{{"==", Op::kEq}, {"!=", Op::kNe}, {"<", Op::kLt},
        {"<=", Op::kLe}, {">", Op::kGt}, {">=", Op::kGe}, {"contains", Op::kContains}, {"matches", Op::kMatches}}};
    bool known = false;
    for (const auto& [text, op] : kOps)
      if ((o.kind == Token::kOp || o.kind == Token::kWord) && o.text == text) n->op = op, known = true;
    if (!known) {
      fail(o.offset, "expected an operator after '" + f.text + "', got '" + o.text + "'");
      return nullptr;
    }
    const bool ordering = n->op == Op::kLt || n->op == Op::kLe || n->op == Op::kGt || n->op == Op::kGe;
    const bool text_op = n->op == Op::kContains || n->op == Op::kMatches;
    if ((info->kind == FieldInfo::kNumber && text_op) || (info->kind != FieldInfo::kNumber && ordering) ||
        ((info->kind == FieldInfo::kSplitName || info->kind == FieldInfo::kRule) && text_op)) {
      fail(o.offset, "'" + f.text + "' takes " +
                         (info->kind == FieldInfo::kNumber ? "==, !=, <, <=, >, >=" : info->kind == FieldInfo::kText ? "==, !=, contains, matches" : "== and !=") +
                         ", not '" + o.text + "'");
      return nullptr;
    }
    const Token& v = next();
    if (v.kind != Token::kWord && v.kind != Token::kString) {
      fail(v.offset, "expected a value after '" + o.text + "', got '" + v.text + "'");
      return nullptr;
    }
    n->value = v.text;
    switch (info->kind) {
      case FieldInfo::kNumber: {
        auto [p, ec] = std::from_chars(v.text.data(), v.text.data() + v.text.size(), n->number);
        if (ec != std::errc() || p != v.text.data() + v.text.size() || n->number < 0)
          fail(v.offset, "'" + f.text + "' is a count: '" + v.text + "' is not a whole number");
        break;
      }
      case FieldInfo::kSplitName: {
        auto s = parse_split(v.text);
        if (!s) fail(v.offset, s.error().message);
        else n->split = *s;
        break;
      }
      case FieldInfo::kRule:
        needs_findings = true;
        if (!find_rule(v.text)) {
          const std::string_view close = suggest_rule(v.text);
          fail(v.offset, "unknown rule '" + v.text + "'" + (close.empty() ? " (validators/RULES.md)" : ", did you mean '" + std::string(close) + "'?"));
        }
        break;
      case FieldInfo::kText:
        if (n->field == Field::kCategory || n->field == Field::kTargetCategory) n->value = category_pattern(v.text);
        if (n->op == Op::kMatches || n->op == Op::kContains) {
          re2::RE2::Options o;
          o.set_case_sensitive(false);
          o.set_log_errors(false);
          o.set_literal(n->op == Op::kContains);
          o.set_max_mem(kRegexMemory);
          auto re = std::make_shared<const re2::RE2>(v.text, o);
          if (!re->ok()) fail(v.offset, "not a regular expression: " + re->error());
          n->regex = std::move(re);
        }
        break;
      case FieldInfo::kFlag: break;
    }
    return n;
  }

  static std::string field_names() {
    std::string out;
    for (const FieldInfo& x : kFields) out += (out.empty() ? "" : ", ") + std::string(x.name);
    return out;
  }

  static constexpr int kMaxDepth = 200;
  static constexpr int kMaxTests = 1000;
  static constexpr std::int64_t kRegexMemory = 8 << 20;  // RE2's budget for one compiled pattern
  int tests_ = 0;
  int depth_ = 0;
  std::string_view text_;
  std::string_view option_;
  std::vector<Token> tokens_;
  std::size_t pos_ = 0;
  std::optional<Error> error_;
};

// A category value as the categories are compared (normalise_words), its glob characters kept:
// each run between them is normalised alone ("Coke_C*" -> "coke c*").
std::string category_pattern(std::string_view text) {
  std::string out, run;
  auto flush = [&] {
    // Keep the spaces at the run's ends that separate words from a glob ("coke *").
    if (run.empty()) return;
    const bool lead = std::isspace(static_cast<unsigned char>(run.front())) || run.front() == '_';
    const bool trail = std::isspace(static_cast<unsigned char>(run.back())) || run.back() == '_';
    const std::string n = normalise_words(run);
    if (lead && !out.empty()) out += ' ';
    out += n;
    if (trail && !n.empty()) out += ' ';
    run.clear();
  };
  for (char c : text) {
    if (c == '*' || c == '?' || c == '[' || c == ']') {
      flush();
      out += c;
    } else {
      run += c;
    }
  }
  flush();
  return out;
}

// One text against a text test: == and != are globs (`ls-4*`), contains looks for the text and
// matches searches a regular expression (RE2 syntax), both ignoring case (Unicode's folding).
bool text_test(const Node& n, const std::string& text) {
  switch (n.op) {
    case Op::kEq: return fnmatch(n.value.c_str(), text.c_str(), 0) == 0;
    case Op::kContains:
    case Op::kMatches: return re2::RE2::PartialMatch(text, *n.regex);
    default: return false;
  }
}

bool number_test(const Node& n, std::int64_t x) {
  switch (n.op) {
    case Op::kEq: return x == n.number;
    case Op::kLt: return x < n.number;
    case Op::kLe: return x <= n.number;
    case Op::kGt: return x > n.number;
    case Op::kGe: return x >= n.number;
    default: return false;
  }
}

bool evaluate(const Node& n, const Record& r, std::span<const std::string> findings) {
  switch (n.kind) {
    case Node::kAnd: return evaluate(*n.children[0], r, findings) && evaluate(*n.children[1], r, findings);
    case Node::kOr: return evaluate(*n.children[0], r, findings) || evaluate(*n.children[1], r, findings);
    case Node::kNot: return !evaluate(*n.children[0], r, findings);
    case Node::kTest: break;
  }
  if (n.op == Op::kNe) {  // the negation of ==, for every field
    Node eq = n;
    eq.op = Op::kEq;
    return !evaluate(eq, r, findings);
  }
  auto any_text = [&](auto&& texts) {
    for (const std::string& t : texts)
      if (text_test(n, t)) return true;
    return false;
  };
  switch (n.field) {
    case Field::kSplit: return r.split == n.split;
    case Field::kId: return text_test(n, r.id);
    case Field::kImage: return text_test(n, r.image.file);
    case Field::kCategory: {
      std::vector<std::string> c;
      for (const Region& g : r.regions) c.push_back(normalise_words(g.category));
      return any_text(c);
    }
    case Field::kTargetCategory:
      return r.target >= 0 && static_cast<std::size_t>(r.target) < r.regions.size() &&
             text_test(n, normalise_words(r.regions[static_cast<std::size_t>(r.target)].category));
    case Field::kRegions: return number_test(n, static_cast<std::int64_t>(r.regions.size()));
    case Field::kCandidates: return number_test(n, static_cast<std::int64_t>(r.candidates.size()));
    case Field::kRounds: return number_test(n, static_cast<std::int64_t>(r.rounds.size()));
    case Field::kUtterance: return text_test(n, r.utterance);
    case Field::kQuestion: {
      std::vector<std::string> q;
      for (const Round& x : r.rounds) q.push_back(x.question);
      return any_text(q);
    }
    case Field::kAnswer: {
      std::vector<std::string> a;
      for (const Round& x : r.rounds) a.push_back(x.answer);
      return any_text(a);
    }
    case Field::kFinding: return std::find(findings.begin(), findings.end(), n.value) != findings.end();
    case Field::kHasCloud: return r.cloud.has_value();
  }
  return false;
}

}  // namespace

Result<RecordFilter> RecordFilter::parse(std::string_view expression, std::string_view option) {
  Parser p(expression, option);
  auto root = p.parse();
  if (!root) return root.error();
  RecordFilter f;
  f.root_ = std::move(*root);
  f.text_ = std::string(expression);
  f.needs_findings_ = p.needs_findings;
  return f;
}

bool RecordFilter::matches(const Record& record, std::span<const std::string> findings) const {
  return evaluate(*root_, record, findings);
}

Result<std::map<std::string, std::int64_t>> read_id_list(const std::filesystem::path& file) {
  auto read = read_input(file, "a list of record ids");
  if (!read) return read.error();
  const std::string_view text = without_bom(*read);
  std::map<std::string, std::int64_t> ids;
  std::int64_t line_no = 0;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string line(text.substr(start, end - start));
    ++line_no;
    if (auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
    std::size_t lead = 0;
    while (lead < line.size() && std::isspace(static_cast<unsigned char>(line[lead]))) ++lead;
    if (lead < line.size()) ids.emplace(line.substr(lead), line_no);
    start = end + 1;
  }
  if (ids.empty()) return file_error(file.string(), "no ids");
  return ids;
}

bool Selection::selects(const Record& record, std::span<const std::string> findings) const {
  if (ids && !ids->count(record.id)) return false;
  return !where || where->matches(record, findings);
}

Result<Selection> make_selection(const std::string& where, const std::filesystem::path& ids_file) {
  Selection s;
  if (!where.empty()) {
    auto f = RecordFilter::parse(where);
    if (!f) return f.error();
    s.where = std::move(*f);
  }
  if (!ids_file.empty()) {
    auto ids = read_id_list(ids_file);
    if (!ids) return ids.error();
    s.ids = std::move(*ids);
    s.ids_file = ids_file;
  }
  return s;
}

Result<std::vector<std::vector<std::string>>> findings_by_record(const std::vector<Record>& records,
                                                                 const std::filesystem::path& dataset_file,
                                                                 const std::filesystem::path& data_dir) {
  ValidateOptions o;
  o.data_dir = data_dir;
  auto report = validate_records(records, dataset_file, o);
  if (!report) return report.error();
  std::vector<std::vector<std::string>> out(records.size());
  for (const Finding& f : report->findings)
    if (f.line >= 1 && static_cast<std::size_t>(f.line) <= records.size()) out[f.line - 1].emplace_back(f.rule->id);
  return out;
}

Result<std::vector<std::size_t>> select_records(const Selection& s, const std::vector<Record>& records,
                                                const std::filesystem::path& dataset_file,
                                                const std::filesystem::path& data_dir,
                                                const std::vector<std::vector<std::string>>* known_findings) {
  if (s.ids) {
    std::map<std::string, std::int64_t> missing = *s.ids;
    for (const Record& r : records) missing.erase(r.id);
    if (!missing.empty()) {  // the first by line
      const auto first = std::min_element(missing.begin(), missing.end(),
                                          [](const auto& a, const auto& b) { return a.second < b.second; });
      return at_line(make_error("id '" + first->first + "' is no record of " + dataset_file.string() +
                                    (missing.size() > 1 ? " (and " + std::to_string(missing.size() - 1) + " more)" : ""),
                                ""),
                     s.ids_file.string(), first->second);
    }
  }
  std::vector<std::vector<std::string>> findings;
  if (s.needs_findings() && known_findings) {
    findings = *known_findings;
  } else if (s.needs_findings()) {
    auto f = findings_by_record(records, dataset_file, data_dir);
    if (!f) return f.error();
    findings = std::move(*f);
  }
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < records.size(); ++i)
    if (s.selects(records[i], findings.empty() ? std::span<const std::string>() : std::span<const std::string>(findings[i])))
      out.push_back(i);
  return out;
}

}  // namespace imdial::validators
