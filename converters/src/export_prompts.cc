#include "imdial/converters/export_prompts.h"

#include "imdial/formats/atomic_file.h"
#include "imdial/formats/input_file.h"
#include "imdial/formats/install_layout.h"
#include "imdial/formats/json_read.h"

namespace imdial::converters {
namespace {

// Python's str.isspace() for ASCII: \t \n \v \f \r, the separators \x1c..\x1f, and space.
bool is_py_space(unsigned char c) { return c == ' ' || (c >= '\t' && c <= '\r') || (c >= 0x1c && c <= 0x1f); }

void replace_all(std::string& s, std::string_view from, std::string_view to) {
  if (from.empty()) return;
  std::string out;
  std::size_t pos = 0;
  while (true) {
    std::size_t hit = s.find(from, pos);
    if (hit == std::string::npos) break;
    out.append(s, pos, hit - pos);
    out += to;
    pos = hit + from.size();
  }
  if (pos == 0) return;
  out.append(s, pos, std::string::npos);
  s = std::move(out);
}

Status check_placeholders(const std::string& tmpl, std::initializer_list<std::string_view> names,
                          const std::string& field) {
  for (std::string_view n : names) {
    const std::string ph = "{" + std::string(n) + "}";
    if (tmpl.find(ph) == std::string::npos) return make_error("template has no " + ph + " placeholder", field);
  }
  return {};
}

}  // namespace

std::string normalise_prompt_text(std::string_view text, const PromptNormalisation& rules) {
  std::string s(text);
  if (rules.lower_case)
    for (char& c : s)
      if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  if (!rules.strip_leading.empty()) s.erase(0, s.find_first_not_of(rules.strip_leading));
  for (const auto& [from, to] : rules.replace) replace_all(s, from, to);
  if (rules.collapse_whitespace) {
    std::string out;
    out.reserve(s.size());
    for (std::size_t i = 0; i < s.size();) {
      std::size_t j = i;
      while (j < s.size() && is_py_space(static_cast<unsigned char>(s[j]))) ++j;
      if (j - i >= 2) {  // \s{2,}: a single whitespace character stays as it is
        out += ' ';
        i = j;
      } else {
        out += s[i++];
      }
    }
    s = std::move(out);
  }
  if (rules.trim) {
    while (!s.empty() && s.back() == '\n') s.pop_back();
    std::size_t b = s.find_first_not_of(' ');
    if (b == std::string::npos) s.clear();
    else s = s.substr(b, s.find_last_not_of(' ') - b + 1);
  }
  if (rules.max_words > 0) {
    std::size_t pos = 0;
    for (int w = 0; w < rules.max_words; ++w) {
      pos = s.find(' ', pos);
      if (pos == std::string::npos) break;
      if (w + 1 < rules.max_words) ++pos;
    }
    if (pos != std::string::npos) s.resize(pos);
  }
  return s;
}

namespace {

void read_prompt_set(FieldReader& r, JsonObject& o, PromptSet& p) {
  p.name = o.string("name");
  (void)o.opt_string("about");
  JsonObject h = o.object("history");
  p.instruction = h.string("instruction");
  p.question = h.string("question");
  p.answer = h.string("answer");
  h.no_other_keys();
  JsonObject n = o.object("normalisation");
  PromptNormalisation& nr = p.normalisation;
  nr.lower_case = r.boolean(n.required("lower_case"), n.path_of("lower_case"));
  nr.strip_leading = n.string("strip_leading");
  JsonArray rep = n.array("replace");
  if (rep.valid()) {
    std::size_t i = 0;
    for (auto e : rep.raw()) {
      JsonArray pair = r.array(e, index_path(rep.path(), i++));
      auto v = pair.strings();
      if (r.failed()) break;
      if (v.size() != 2 || v[0].empty()) {
        r.fail(pair.path(), "expected [\"from\", \"to\"] with a non-empty \"from\"");
        break;
      }
      nr.replace.emplace_back(v[0], v[1]);
    }
  }
  nr.collapse_whitespace = r.boolean(n.required("collapse_whitespace"), n.path_of("collapse_whitespace"));
  nr.trim = r.boolean(n.required("trim"), n.path_of("trim"));
  nr.max_words = static_cast<int>(n.integer("max_words"));
  if (n.valid() && nr.max_words < 0) r.fail(n.path_of("max_words"), "must be >= 0 (0 = no limit)");
  n.no_other_keys();
  auto read_template = [&](std::string_view key, PromptTemplate& t) {
    JsonObject to = o.object(key);
    t.text = to.string("template");
    t.normalise = r.boolean(to.required("normalise"), to.path_of("normalise"));
    to.no_other_keys();
  };
  read_template("vg", p.vg);
  read_template("qgen", p.qgen);
  read_template("aint", p.aint);
  o.no_other_keys();
  if (!r.failed()) {
    for (auto [text, field] : {std::pair{&p.instruction, "history.instruction"}, {&p.question, "history.question"},
                               {&p.answer, "history.answer"}})
      if (auto s = check_placeholders(*text, {"text"}, field); !s) r.fail(s.error().field, s.error().message);
  }
  if (!r.failed()) {
    Status s = check_placeholders(p.vg.text, {"dialogue"}, "vg.template");
    if (s) s = check_placeholders(p.qgen.text, {"history", "region"}, "qgen.template");
    if (s) s = check_placeholders(p.aint.text, {"question", "region"}, "aint.template");
    if (!s) r.fail(s.error().field, s.error().message);
  }
}

}  // namespace

Result<PromptSet> parse_prompt_set(std::string_view json, std::string_view file_name) {
  return read_json_document<PromptSet>(json, file_name, read_prompt_set);
}

Result<PromptSet> load_prompt_set(const std::filesystem::path& path) {
  auto text = read_input(path, "a prompt file (JSON)", false);
  if (!text) return text.error();
  return parse_prompt_set(*text, path.string());
}

std::filesystem::path prompt_set_file(std::string_view name_or_path) {
  if (name_or_path == "reference") return data_dir() / "prompts" / "reference.json";
  return std::filesystem::path(name_or_path);
}

std::string fill_placeholder(std::string_view tmpl, std::string_view name, std::string_view value) {
  std::string s(tmpl);
  replace_all(s, "{" + std::string(name) + "}", value);
  return s;
}

std::string compose_history(const PromptSet& prompts, std::span<const std::string> texts) {
  std::string out;
  for (std::size_t i = 0; i < texts.size(); ++i) {
    const std::string& piece = i == 0 ? prompts.instruction : (i % 2 == 1 ? prompts.question : prompts.answer);
    out += fill_placeholder(piece, "text", texts[i]);
  }
  return out;
}

std::string vg_source(const PromptSet& p, std::span<const std::string> history_texts) {
  std::string d = compose_history(p, history_texts);
  if (p.vg.normalise) d = normalise_prompt_text(d, p.normalisation);
  return fill_placeholder(p.vg.text, "dialogue", d);
}

std::string qgen_source(const PromptSet& p, std::span<const std::string> history_texts,
                        std::string_view region_tokens) {
  std::string h = compose_history(p, history_texts);
  if (p.qgen.normalise) h = normalise_prompt_text(h, p.normalisation);
  // The region first, so a history that happens to contain "{region}" is not replaced.
  return fill_placeholder(fill_placeholder(p.qgen.text, "region", region_tokens), "history", h);
}

std::string aint_source(const PromptSet& p, std::string_view question, std::string_view region_tokens) {
  std::string q(question);
  if (p.aint.normalise) q = normalise_prompt_text(q, p.normalisation);
  return fill_placeholder(fill_placeholder(p.aint.text, "region", region_tokens), "question", q);
}

}  // namespace imdial::converters
