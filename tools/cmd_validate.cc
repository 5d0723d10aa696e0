// imdial validate: the rule catalogue over one or more IM-Dial files (validators/RULES.md).
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "imdial/formats/json.h"
#include "imdial/validators/validate.h"
#include "selection_options.h"

namespace imdial::tools {
namespace {

std::vector<std::string> split_ids(const std::string& text) {
  std::vector<std::string> ids;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t comma = text.find(',', start);
    if (comma == std::string::npos) comma = text.size();
    if (comma > start) ids.push_back(text.substr(start, comma - start));
    start = comma + 1;
  }
  return ids;
}

void print_rules(OutputFormat format) {
  if (format == OutputFormat::kJson) {
    JsonWriter w;
    w.begin_array();
    for (const auto& r : validators::rules())
      w.begin_object().key("id").value(r.id).key("severity").value(validators::to_string(r.severity))
          .key("summary").value(r.summary).key("hint").value(r.hint).key("needs_images").value(r.needs_images).end_object();
    w.end_array();
    std::cout << w.str() << '\n';
    return;
  }
  // Three aligned columns: id, severity (and whether it needs --images), summary.
  auto severity = [](const validators::Rule& r) {
    return std::string(validators::to_string(r.severity)) + (r.needs_images ? " (--images)" : "");
  };
  std::size_t id_width = 0, severity_width = 0;
  for (const auto& r : validators::rules()) {
    id_width = std::max(id_width, r.id.size());
    severity_width = std::max(severity_width, severity(r).size());
  }
  for (const auto& r : validators::rules()) {
    std::string id(r.id), sev = severity(r);
    id.resize(id_width + 2, ' ');
    sev.resize(severity_width + 2, ' ');
    std::cout << id << sev << r.summary << '\n';
  }
}

}  // namespace

int run_validate(int argc, char** argv) {
  validators::ValidateOptions opt;
  bool list = false;
  CommandApp app("validate",
                 "Check IM-Dial files against the rule catalogue (validators/RULES.md); every finding is "
                 "reported. Exit 0 clean, 1 errors (or warnings with --strict), 2 unreadable input.");
  app.add_option("dataset", opt.inputs, "IM-Dial files, validated together (ids and splits across files)");
  app.add_flag("--images", opt.images, "open the images: existence, sha256, size, near-duplicates across splits");
  add_media_root_options(app, opt.roots, false);
  app.add_flag("--strict", opt.strict, "warnings count: exit 1 when there are any");
  // Taken as one string each and split here: a vector option would swallow the DATASET after it.
  std::string only, skip;
  app.add_option("--only", only, "run only these rules (comma-separated ids)");
  app.add_option("--skip", skip, "skip these rules (comma-separated ids)");
  add_option_with_default(app, "--min-box", opt.min_box_side, "box-too-small: minimum width and height in pixels (default {})");
  add_option_with_default(app, "--phash-distance", opt.phash_max_distance,
                          "split-near-duplicate: largest pHash Hamming distance of 64 bits (default {})");
  SelectionArgs selection;
  add_selection_options(app, selection, "report");
  app.add_option("--categories", opt.categories_file,
                 "a list of canonical categories with synonyms (data/categories.txt): category-not-in-list checks against it");
  app.add_flag("--list-rules", list, "print the rule catalogue and exit");
  ReportOutput output(app, "the report");
  app.add_format_option();
  if (int rc = parse(app, argc, argv); rc >= 0) return rc;
  if (list) {
    print_rules(app.format());
    return 0;
  }
  opt.only = split_ids(only);
  opt.skip = split_ids(skip);
  opt.data_dir = data_dir();
  auto selected = selection_from(selection);
  if (!selected) return report_error(selected.error());
  opt.selection = std::move(*selected);
  if (!opt.roots.images.empty()) opt.images = true;  // a root is given to open the images
  if (auto s = output.open(); !s) return report_error(s.error());
  auto report = validators::validate(opt);
  if (!report) return report_error(report.error());
  output.stream() << (app.format() == OutputFormat::kJson ? validators::format_report_json(*report) + "\n"
                                                          : validators::format_report_text(*report));
  if (auto s = output.commit(); !s) return report_error(s.error());
  return exit_code(report->exit_code(opt.strict));
}

}  // namespace imdial::tools
