#include "cli.h"

#include <unistd.h>

#include <iostream>

namespace imdial::tools {

std::unique_ptr<CLI::App> make_app(std::string_view command, std::string_view description) {
  auto app = std::make_unique<CLI::App>(std::string(description), "imdial " + std::string(command));
  app->set_help_flag("-h,--help", "print this help and exit");
  return app;
}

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
  return -1;
}

int exit_code(ExitCode code) { return static_cast<int>(code); }

int report_error(const Error& error) {
  std::cerr << "imdial: " << error.str() << '\n';
  return exit_code(ExitCode::kInput);
}

int report_errors(const std::vector<Error>& errors) {
  for (const Error& e : errors) report_error(e);
  return exit_code(ExitCode::kInput);
}

void add_format_option(CLI::App& app, OutputFormat& format) {
  app.add_option_function<std::string>(
         "--format", [&format](const std::string& v) { format = v == "json" ? OutputFormat::kJson : OutputFormat::kText; },
         "output: text (default) or json")
      ->check(CLI::IsMember({"text", "json"}));
}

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

#include <charconv>

namespace imdial::tools {

Result<Size> parse_size(std::string_view text) {
  auto x = text.find('x');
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

Result<Box> parse_box(std::string_view text) { return box_from_text(text); }

}  // namespace imdial::tools
