// --where EXPR and --ids FILE, the record selection that filter, stats, validate and eval share
// (validators/select.h; the language: validators/README.md "Selecting records").
#pragma once

#include <filesystem>
#include <string>

#include "cli.h"
#include "imdial/validators/select.h"

namespace imdial::tools {

struct SelectionArgs {
  std::string where;
  std::filesystem::path ids;
  CLI::Option* where_option = nullptr;  // set by add_selection_options: `--where ""` is an error, not "all"
};

void add_selection_options(CLI::App& app, SelectionArgs& args, const std::string& what);

// After parsing: the selection (inactive when neither was given); errors name the option.
Result<validators::Selection> selection_from(const SelectionArgs& args);

}  // namespace imdial::tools
