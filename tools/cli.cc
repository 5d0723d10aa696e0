#include "cli.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <stdexcept>

#include "imdial/formats/input_file.h"
#include "imdial/formats/json.h"
#include "imdial/formats/media_paths.h"
#include "imdial/formats/text.h"

namespace imdial::tools {

CommandApp::CommandApp(std::string_view command, std::string description)
    : CLI::App(std::move(description), "imdial " + std::string(command)) {
  set_help_flag("-h,--help", "print this help and exit");
}

namespace {

// An output option (-o, --report, --record, --draw) names a file no other option of the command
// names: not an input (a path, or the PATH of a KIND:PATH such as baseline:model.json), not
// another output, and no image or cloud inside a folder the command reads (--images, ...);
// writing it would destroy what the command reads. An empty -o is no file name. Checked for every
// command at once, by the parsed values.
bool is_output_option(const CLI::Option& o) {
  for (const char* name : {"-o", "--report", "--record", "--draw"})
    if (o.check_name(name)) return true;
  return false;
}

bool is_input_folder_option(const CLI::Option& o) {
  for (const char* name : {"--images", "--clouds", "--image-root", "--cloud-root"})
    if (o.check_name(name)) return true;
  return false;
}

// An image or a cloud: what a command reads from its --images / --clouds folders (a dataset kept
// beside its images is no such file).
bool is_media_file(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* e : {".png", ".jpg", ".jpeg", ".pcd", ".bmp", ".tif", ".tiff"})
    if (ext == e) return true;
  return false;
}

// The paths a value may name: itself, and PATH of KIND:PATH.
std::vector<std::string> paths_in(const std::string& value) {
  std::vector<std::string> out = {value};
  const auto colon = value.find(':');
  if (colon != std::string::npos && colon > 0 && colon + 1 < value.size() &&
      std::all_of(value.begin(), value.begin() + static_cast<std::ptrdiff_t>(colon), [](char c) { return std::isalnum(static_cast<unsigned char>(c)); }))
    out.push_back(value.substr(colon + 1));
  return out;
}

std::optional<Error> output_over_input(const CLI::App& app) {
  for (const CLI::App* sub : app.get_subcommands())
    if (auto e = output_over_input(*sub)) return e;
  for (const CLI::Option* out : app.get_options()) {
    if (!is_output_option(*out) || out->count() == 0) continue;
    const std::string field = out->check_name("-o") ? "-o" : out->get_name();
    const std::string output = out->results().front();
    if (output.empty()) return make_error("an empty file name", field);
    std::error_code ec;
    const bool output_exists = std::filesystem::exists(output, ec);
    for (const CLI::Option* o : app.get_options()) {
      if (o == out || o->get_expected_max() == 0) continue;  // flags hold no paths
      const bool named = o->get_name().rfind('-', 0) == 0;
      const std::string name = named ? o->get_name() : std::string();
      for (const std::string& value : o->results())
        for (const std::string& path : paths_in(value)) {
          if (path.empty()) continue;
          if (is_input_folder_option(*o) && output_exists && is_media_file(output) && std::filesystem::is_directory(path, ec)) {
            const auto rel = real_path(output).lexically_relative(real_path(path));
            if (!rel.empty() && *rel.begin() != "..")
              return make_error(output + " is inside " + name + " " + path + " (a folder this command reads): write the output elsewhere",
                                field);
          }
          if (!same_file(path, output)) continue;
          if (is_output_option(*o))
            return make_error(output + " is also " + name + ": give each output its own file", field);
          if (std::filesystem::exists(path, ec))
            return make_error("the output is also an input (" + path + (named ? ", " + name : std::string()) + "): write the output elsewhere",
                              field);
          return make_error(output + " is also " + (named ? name : "'" + value + "'") + ": give each output its own file", field);
        }
    }
  }
  return std::nullopt;
}

}  // namespace

int parse(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::ParseError& e) {
    std::cerr << app.get_name() << ": error: " << e.what() << " (see --help)\n";
    return exit_code(ExitCode::kInput);
  }
  if (auto e = output_over_input(app)) return report_error(*e);
  return -1;
}

int exit_code(ExitCode code) { return static_cast<int>(code); }

int report_error(const Error& error) {
  std::cerr << "imdial: " << error.str() << '\n';
  return exit_code(ExitCode::kInput);
}

namespace {

// "point cloud 'a' not found under --images (tried x, y)" -> "point cloud '…' not found under --images"
std::string cause_of(const Error& e) {
  std::string out;
  int depth = 0;
  bool quoted = false;
  for (char c : e.message) {
    if (c == '\'' && depth == 0) {
      quoted = !quoted;
      if (quoted) out += "'…'";
      continue;
    }
    if (quoted) continue;
    if (c == '(') ++depth;
    if (depth == 0) out += c;
    if (c == ')' && depth > 0) --depth;
  }
  for (const char* gap : {" ;", " ,", "  "})
    for (auto at = out.find(gap); at != std::string::npos; at = out.find(gap)) out.erase(at, 1);
  while (!out.empty() && out.back() == ' ') out.pop_back();
  const auto colon = e.field.rfind(": ");
  const std::string field = colon == std::string::npos ? e.field : e.field.substr(colon + 2);
  return field.empty() ? out : field + ": " + out;
}

}  // namespace

std::vector<std::string> summarised_error_lines(const std::vector<Error>& errors, std::size_t keep) {
  std::map<std::string, std::size_t> count;
  for (const Error& e : errors) ++count[cause_of(e)];
  std::map<std::string, std::size_t> shown;
  std::vector<std::string> out;
  for (const Error& e : errors) {
    const std::string cause = cause_of(e);
    const std::size_t n = ++shown[cause];
    if (n <= keep) out.push_back("imdial: " + e.str());
    if (n == keep && count[cause] > keep)
      out.push_back("imdial: ... and " + std::to_string(count[cause] - keep) + " more like the last (" + cause + ")");
  }
  return out;
}

int report_errors_summarised(const std::vector<Error>& errors) {
  for (const std::string& line : summarised_error_lines(errors)) std::cerr << line << '\n';
  return exit_code(ExitCode::kInput);
}

int report_errors(const std::vector<Error>& errors) {
  for (const Error& e : errors) report_error(e);
  return exit_code(ExitCode::kInput);
}

void report_warnings(const std::vector<std::string>& warnings) {
  for (const std::string& w : warnings) std::cerr << "imdial: warning: " << w << '\n';
}

void CommandApp::add_format_option() { tools::add_format_option(*this, format_); }

void add_format_option(CLI::App& app, OutputFormat& format) {
  const bool json_default = format == OutputFormat::kJson;
  app.add_option_function<std::string>(
         "--format", [&format](const std::string& v) { format = v == "json" ? OutputFormat::kJson : OutputFormat::kText; },
         choices_help("output: text (default) or json", json_default ? "json" : "text"))
      ->check(CLI::IsMember({"text", "json"}));
}

std::string choices_help(std::string text, std::string_view default_name) {
  return detail::check_marked_default(std::move(text), [&](std::string_view name) { return name == default_name; });
}

std::string choice_list(std::span<const std::string_view> names, std::string_view separator,
                        std::string_view default_name) {
  std::string out;
  bool marked = false;
  for (std::string_view name : names) {
    if (!out.empty()) out += separator;
    out += name;
    if (name == default_name) {
      out += " (default)";
      marked = true;
    }
  }
  if (!marked) throw std::logic_error("help: the default '" + std::string(default_name) + "' is not among " + out);
  return out;
}

namespace detail {

std::string fill_placeholder(std::string_view text, const std::function<std::string(int decimals)>& format) {
  const auto open = text.find('{');
  const auto close = open == std::string_view::npos ? open : text.find('}', open);
  int decimals = -1;
  bool ok = close != std::string_view::npos && text.find('{', open + 1) == std::string_view::npos;
  if (ok && close != open + 1) {
    // "{:.Nf}"
    const std::string_view spec = text.substr(open + 1, close - open - 1);
    ok = spec.size() == 4 && spec.substr(0, 2) == ":." && spec[2] >= '0' && spec[2] <= '9' && spec[3] == 'f';
    if (ok) decimals = spec[2] - '0';
  }
  if (!ok) throw std::logic_error("help text '" + std::string(text) + "' needs one {} or {:.Nf} for its default");
  return std::string(text.substr(0, open)) + format(decimals) + std::string(text.substr(close + 1));
}

std::string check_marked_default(std::string text, const std::function<bool(std::string_view)>& is_default) {
  // The marked choice is the word just before the parenthesis that holds "default".
  const auto at = text.find("default");
  const auto open = at == std::string::npos ? at : text.rfind('(', at);
  std::string_view name;
  if (open != std::string::npos && open >= 2 && text[open - 1] == ' ' && text.find("default", at + 1) == std::string::npos &&
      text.find(')', open) > at) {
    std::size_t begin = open - 1;
    auto is_name_char = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_'; };
    while (begin > 0 && is_name_char(text[begin - 1])) --begin;
    name = std::string_view(text).substr(begin, open - 1 - begin);
  }
  if (name.empty() || !is_default(name))
    throw std::logic_error("help text '" + text + "' marks '" + std::string(name) + "' as the default, which it is not");
  return text;
}

std::string format_number(double value, int decimals) {
  if (decimals < 0) {
    std::string out;
    append_json_number(out, value);
    return out;
  }
  char buf[64];
  auto [p, ec] = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::fixed, decimals);
  if (ec != std::errc()) throw std::logic_error("help: cannot format a default");
  return std::string(buf, p);
}

}  // namespace detail

Progress::Progress(std::string label) : label_(std::move(label)), enabled_(::isatty(2) == 1) {}

Progress::~Progress() {
  if (shown_) std::cerr << "\r\033[K" << std::flush;
}

void Progress::update(std::size_t done, std::size_t total) {
  if (!enabled_ || (done - last_ < 1000 && done != total)) return;
  last_ = done;
  shown_ = true;
  std::cerr << "\r" << label_ << ": " << done;
  if (total) std::cerr << " / " << total;
  std::cerr << std::flush;
}

}  // namespace imdial::tools

namespace imdial::tools {

Result<Size> parse_size(std::string_view text) {
  auto x = text.find_first_of("xX");  // 640x480 or 640X480
  Size s;
  if (x != std::string_view::npos) {
    auto a = std::from_chars(text.data(), text.data() + x, s.width);
    auto b = std::from_chars(text.data() + x + 1, text.data() + text.size(), s.height);
    if (a.ec == std::errc() && a.ptr == text.data() + x && b.ec == std::errc() &&
        b.ptr == text.data() + text.size() && s.width > 0 && s.height > 0)
      return s;
  }
  return make_error("'" + std::string(text) + "' is not a size WIDTHxHEIGHT (e.g. 640x480)", "--size");
}

std::string format_size(Size size) { return std::to_string(size.width) + "x" + std::to_string(size.height); }

ReportOutput::ReportOutput(CLI::App& app, std::string_view what) {
  app.add_option("-o,--output", path_, "write " + std::string(what) + " to FILE (atomically) instead of stdout");
}

Status ReportOutput::open() { return to_file() ? file_.open(path_) : Status{}; }

std::ostream& ReportOutput::stream() { return to_file() ? file_.stream() : std::cout; }

Status ReportOutput::commit() {
  if (!to_file()) {
    std::cout.flush();
    return {};
  }
  return file_.commit();
}

void add_media_root_options(CLI::App& app, MediaRoots& roots, bool clouds) {
  app.add_option("--image-root", roots.images,
                 "the folder the records' relative image paths are relative to (default: the dataset file's)")
      ->check(CLI::ExistingDirectory);
  if (clouds)
    app.add_option("--cloud-root", roots.clouds, "the same for cloud paths (default: --image-root)")
        ->check(CLI::ExistingDirectory);
}

void print_records_written(std::size_t records, const std::filesystem::path& output, OutputFormat format) {
  if (format == OutputFormat::kJson) {
    JsonWriter w;
    w.begin_object().key("records").value(static_cast<std::int64_t>(records)).key("output").value(output.string());
    w.end_object();
    std::cout << w.take() << '\n';
  } else {
    std::cout << "wrote " << plural(records, "record") << " to " << output.string() << '\n';
  }
}

}  // namespace imdial::tools
