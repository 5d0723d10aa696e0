// imdial: one binary, one command table (commands.cc). This file only dispatches.
#include <exception>
#include <iostream>
#include <string>

#include "commands.h"
#include "imdial/formats/error.h"
#include "imdial/formats/image_codecs.h"
#include "imdial/formats/record.h"

namespace {

void print_usage(std::ostream& out) {
  out << "imdial: build, check and use the IM-Dial dataset and the PROGrasp system\n\n"
         "usage: imdial COMMAND [options]      (imdial COMMAND --help for its options)\n\n"
         "commands:\n";
  for (const auto& c : imdial::tools::commands()) {
    std::string name(c.name);
    name.resize(std::max<std::size_t>(name.size() + 2, 14), ' ');
    out << "  " << name << c.summary << '\n';
  }
  out << "\nexit codes: 0 ok, 1 the command found problems, 2 usage or input error (one line: FILE:LINE: field: message),\n"
         "3 a broken invariant only (\"internal error\": a bug in imdial, please report it; or a broken installation)\n";
}

}  // namespace

int main(int argc, char** argv) {
  using imdial::ExitCode;
  if (argc < 2) {
    print_usage(std::cerr);
    return static_cast<int>(ExitCode::kInput);
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    if (name == "help" && argc > 2) {
      if (const auto* c = imdial::tools::find_command(argv[2])) {
        char help[] = "--help";
        char* args[] = {argv[2], help, nullptr};
        return c->run(2, args);
      }
    }
    print_usage(std::cout);
    return 0;
  }
  if (name == "--version" || name == "-V") {
    std::cout << "imdial " << IMDIAL_VERSION << " (IM-Dial format v" << imdial::kImdialVersion
              << "; malloc: " << IMDIAL_ALLOCATOR_NAME << ")\n";
    return 0;
  }
  const auto* command = imdial::tools::find_command(name);
  if (!command) {
    std::cerr << "imdial: unknown command '" << name << "'";
    auto hint = imdial::tools::suggest_command(name);
    if (!hint.empty()) std::cerr << ", did you mean '" << hint << "'?";
    std::cerr << " (see imdial --help)\n";
    return static_cast<int>(ExitCode::kInput);
  }
  try {
    return command->run(argc - 1, argv + 1);
  } catch (const imdial::InputError& e) {
    std::cerr << "imdial: " << e.error.str() << '\n';
    return static_cast<int>(ExitCode::kInput);
  } catch (const imdial::image_codecs::ImageCodecsUnavailable& e) {
    // A broken build or installation, not a user mistake or a bug: say what is missing.
    std::cerr << "imdial: " << e.what() << '\n';
    return static_cast<int>(ExitCode::kInvariant);
  } catch (const std::bad_alloc&) {
    std::cerr << "imdial: out of memory\n";
    return static_cast<int>(ExitCode::kInput);
  } catch (const std::exception& e) {
    // A broken invariant inside imdial, not a user mistake: say so plainly.
    std::cerr << "imdial: internal error: " << e.what() << '\n';
    return static_cast<int>(ExitCode::kInvariant);
  }
}
