// What every subcommand shares: the command line with CLI11 and one-line usage errors, help
// texts that take defaults from the options structs, printing errors and warnings, the --format
// option, the data folder, and progress on stderr when it is a terminal.
#pragma once

#include <CLI/CLI.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>
#include <ranges>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "imdial/formats/install_layout.h"
#include "imdial/formats/atomic_file.h"
#include "imdial/formats/box.h"
#include "imdial/formats/error.h"
#include "imdial/formats/media_paths.h"

namespace imdial::tools {

// The report format of the commands that take --format.
enum class OutputFormat { kText, kJson };

// "wrote N records to FILE" (or {"records": N, "output": FILE} with --format json): the summary of
// a command whose product is one IM-Dial file.
void print_records_written(std::size_t records, const std::filesystem::path& output, OutputFormat format);

// --image-root DIR and, for the commands that open clouds, --cloud-root DIR (formats/media_paths.h).
void add_media_root_options(CLI::App& app, MediaRoots& roots, bool clouds);

// Where a command's report (or its stream of lines) goes: stdout, or with `-o FILE` that file,
// written atomically. The rule of every command (README, "Outputs"): a command whose product is
// a file or folder requires -o; one whose product is a report or a line stream prints it and
// takes -o to write it instead. open() comes before the work, so an output that cannot be
// written fails first, and a command that fails leaves it as it was.
class ReportOutput {
 public:
  ReportOutput(CLI::App& app, std::string_view what);  // adds -o,--output
  Status open();
  std::ostream& stream();
  Status commit();  // nothing to do for stdout
  bool to_file() const { return !path_.empty(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  AtomicFile file_;
};

// "imdial CMD" with the conventions of the binary (help flag, no config files).
class CommandApp : public CLI::App {
 public:
  CommandApp(std::string_view command, std::string description);
  // --format text|json, for the commands that report; format() is the choice after parse().
  void add_format_option();
  OutputFormat format() const { return format_; }

 private:
  OutputFormat format_ = OutputFormat::kText;
};

// Parses; on --help prints help to stdout and returns 0; on a usage error prints one line and
// returns 2; otherwise returns -1 (carry on).
int parse(CLI::App& app, int argc, char** argv);

// Prints "imdial: <error>" on stderr, one line each; returns ExitCode::kInput.
int report_errors(const std::vector<Error>& errors);
int report_error(const Error& error);
// The lines report_errors prints for errors that repeat one cause many times (a missing folder
// hit by every task): the first `keep` of each cause as they are, then one line for the rest,
// "... and N more like the last (<cause>)". The cause is the message with its quoted names and
// its parenthesised details left out. Order is kept.
std::vector<std::string> summarised_error_lines(const std::vector<Error>& errors, std::size_t keep = 3);
// Prints summarised_error_lines on stderr; returns ExitCode::kInput.
int report_errors_summarised(const std::vector<Error>& errors);
int exit_code(ExitCode code);
// Prints "imdial: warning: <warning>" on stderr, one line each.
void report_warnings(const std::vector<std::string>& warnings);

// Adds --format text|json.
void add_format_option(CLI::App& app, OutputFormat& format);

// The shipped data (word lists, prompts, Label Studio configs) is imdial::data_dir()
// (formats/install_layout.h): $IMDIAL_DATA_DIR, else share/imdial/data beside the program.

// ---- Help texts that name defaults ----------------------------------------------------------
// A command binds its options to the members of a default-constructed options struct, so while
// it builds its help each bound variable still holds its default. These helpers read it from
// there: the help cannot name a default the struct does not have.

// `text` with its one "{}" replaced by `value` as it is now: numbers in their shortest form
// ("{:.2f}": fixed, 2 decimals), strings as they are, a Size as WxH, a list comma-separated.
//   with_default("port (default {}; 0 = any free port)", opt.port)
template <class T>
std::string with_default(std::string_view text, const T& value);

// app.add_option(name, variable, help) with `help`'s "{}" replaced by the variable's value now,
// its default (as with_default does).
template <class T>
CLI::Option* add_option_with_default(CLI::App& app, std::string name, T& variable, std::string_view help);

// Help that lists choices and marks the default in place: "round (default) or floor", "paper
// (IoU > 0.5, default) or reference". Returns `text` after checking that the choice marked is
// the default: `parse(marked)` gives `default_value` (or, for names, the marked name is
// `default_name`). Throws std::logic_error when it is not, so any run of the command shows it.
template <class T, class Parse>
std::string choices_help(std::string text, const T& default_value, Parse parse);
std::string choices_help(std::string text, std::string_view default_name);

// `names` joined by `separator`, with " (default)" after `default_name`, which must be one of them.
std::string choice_list(std::span<const std::string_view> names, std::string_view separator,
                        std::string_view default_name);

// Choices taken as text are parsed once the command line is, and only when given, so that the
// options struct's default stays the only default: when option `name` was given, `parse(text)`
// goes into `field`. Returns -1 to carry on, else reports the error (on `name` when it names no
// field of its own) and returns its exit code.
template <class T, class Parse>
int parse_if_given(const CLI::App& app, const std::string& name, const std::string& text, Parse parse, T& field);

// A line on stderr that updates in place, only when stderr is a terminal.
class Progress {
 public:
  explicit Progress(std::string label);
  ~Progress();
  void update(std::size_t done, std::size_t total = 0);

 private:
  std::string label_;
  bool enabled_;
  std::size_t last_ = 0;
  bool shown_ = false;
};

}  // namespace imdial::tools

namespace imdial::tools {
// "640x480" -> Size, and back.
Result<Size> parse_size(std::string_view text);
std::string format_size(Size size);

}  // namespace imdial::tools

// ---- implementation of the templates --------------------------------------------------------
namespace imdial::tools::detail {

// `text` with its placeholder replaced by format(decimals): decimals is -1 for "{}", N for "{:.Nf}".
std::string fill_placeholder(std::string_view text, const std::function<std::string(int decimals)>& format);
// `text` after checking that the choice it marks "(default...)" satisfies `is_default`.
std::string check_marked_default(std::string text, const std::function<bool(std::string_view)>& is_default);
std::string format_number(double value, int decimals);

template <class T>
std::string default_text(const T& value, int decimals) {
  if constexpr (std::is_same_v<T, bool>) {
    static_assert(!std::is_same_v<T, bool>, "a flag has no default to show");
  } else if constexpr (std::is_integral_v<T>) {
    return std::to_string(value);
  } else if constexpr (std::is_floating_point_v<T>) {
    return format_number(value, decimals);
  } else if constexpr (std::is_convertible_v<const T&, std::string_view>) {
    return std::string(std::string_view(value));
  } else if constexpr (std::is_same_v<T, Size>) {
    return format_size(value);
  } else {
    static_assert(std::ranges::range<T>, "with_default: a number, a string, a Size or a list of them");
    std::string out;
    for (const auto& v : value) {
      if (!out.empty()) out += ',';
      out += default_text(v, decimals);
    }
    return out;
  }
}

}  // namespace imdial::tools::detail

namespace imdial::tools {

template <class T>
std::string with_default(std::string_view text, const T& value) {
  return detail::fill_placeholder(text, [&](int decimals) { return detail::default_text(value, decimals); });
}

template <class T>
CLI::Option* add_option_with_default(CLI::App& app, std::string name, T& variable, std::string_view help) {
  return app.add_option(std::move(name), variable, with_default(help, variable));
}

template <class T, class Parse>
std::string choices_help(std::string text, const T& default_value, Parse parse) {
  return detail::check_marked_default(std::move(text), [&](std::string_view name) {
    auto parsed = parse(name);
    return parsed.ok() && *parsed == default_value;
  });
}

template <class T, class Parse>
int parse_if_given(const CLI::App& app, const std::string& name, const std::string& text, Parse parse, T& field) {
  if (!app.count(name)) return -1;
  auto parsed = parse(text);
  if (!parsed) {
    Error e = parsed.error();
    if (e.field.empty()) e.field = name;
    return report_error(e);
  }
  field = *parsed;
  return -1;
}

}  // namespace imdial::tools
