// imdial ingest labelstudio: a Label Studio export -> IM-Dial (converters::ingest_labelstudio).
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "imdial/converters/labelstudio.h"
#include "imdial/formats/text.h"

namespace imdial::tools {

int run_ingest(int argc, char** argv) {
  converters::IngestOptions opt;
  std::string annotations, split;  // parsed when given
  bool strict = false;
  OutputFormat format = OutputFormat::kText;
  CommandApp app("ingest", "Ingest annotations from an annotation tool into IM-Dial.");
  app.require_subcommand(1);
  CLI::App* ls = app.add_subcommand(
      "labelstudio", "A Label Studio JSON or JSON_MIN export (converters/LABELSTUDIO.md) -> IM-Dial.");
  ls->add_option("export", opt.input, "the export (a task array, or one task object)")->required();
  ls->add_option("-o,--output", opt.output, "IM-Dial output (written atomically, only when there are no errors)")
      ->required();
  auto* images = ls->add_option("--images", opt.images_dir, "folder the export's image references resolve under");
  ls->add_flag("--no-images", opt.no_images,
               "images are not on this machine (Label Studio's storage): sizes from original_width/original_height, "
               "image.file the task's reference, no sha256; commands that need pixels take --image-root DIR later")
      ->excludes(images);
  ls->add_option("--clouds", opt.clouds_dir,
                 "folder the tasks' point cloud references (data.cloud) resolve under; without it (and after it) a cloud "
                 "is looked for beside its image, then under --images");
  ls->add_option("--categories", opt.categories_file,
                 "map region categories to this list's names (data/categories.txt: names with synonyms); unknown ones are reported");
  ls->add_option("--mapping", opt.mapping_file,
                 "mapping of control names and labels to IM-Dial roles (default: data/labelstudio/imdial.mapping.json)");
  ls->add_option("--report", opt.report_file, "write every skipped task/region, warning and error here (JSON)");
  ls->add_option("--annotations", annotations,
                 choices_help("several annotations per task: single (default: more than one is an error), latest, ground-truth, each",
                              opt.annotations, converters::parse_annotation_choice));
  ls->add_flag("--use-predictions", opt.use_predictions, "treat predictions as annotations");
  ls->add_flag("--ignore-unknown", opt.ignore_unknown, "skip (and list) unknown controls and labels instead of failing");
  ls->add_flag("--round", opt.round_pixels, "round box corners to whole pixels (default: exact)");
  ls->add_flag("--strict", strict, "a point cloud that is not found is an error (default: a warning, the record is kept "
                                   "without it), and exit 1 when anything was skipped");
  add_option_with_default(*ls, "--max-errors", opt.max_errors, "stop after this many errors (default {})")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 30));
  add_option_with_default(*ls, "--threads", opt.threads, "worker threads (default {}: the hardware's, at most 8); the output is the same")
      ->check(CLI::Range(0u, 64u));
  ls->add_option("--split", split, with_default("split of tasks whose data has no imdial_split (default {})", to_string(opt.split)));
  add_format_option(*ls, format);
  if (int rc = parse(app, argc, argv); rc >= 0) return rc;
  if (opt.images_dir.empty() && !opt.no_images)
    return report_error(make_error("give --images DIR (the folder of the export's images) or --no-images", "--images"));
  if (int rc = parse_if_given(*ls, "--annotations", annotations, converters::parse_annotation_choice, opt.annotations); rc >= 0)
    return rc;
  if (int rc = parse_if_given(*ls, "--split", split, parse_split, opt.split); rc >= 0) return rc;

  opt.keep_records = false;  // stream to the output: memory stays flat however large the export
  opt.require_clouds = strict;
  converters::IngestReport report = converters::ingest_labelstudio(opt);
  // Nothing was read: the cause alone, no summary.
  if (report.fatal) return report_errors_summarised(report.errors);
  // Each kind of warning once, with its count and its first case.
  for (const auto& [kind, n] : report.warnings) {
    std::string first;
    for (const std::string& d : report.warning_details)
      if (d.size() > kind.size() && d.ends_with(": " + kind)) {
        first = d.substr(0, d.size() - kind.size() - 2);
        break;
      }
    std::cerr << "imdial: warning: " << kind << " (" << plural(n, "time") << (first.empty() ? "" : "; first: " + first)
              << ")\n";
  }
  if (!report.errors.empty()) {
    report_errors_summarised(report.errors);
    std::cerr << "imdial: " << report.summary() << '\n';  // last: it says where the reading stopped
    return exit_code(ExitCode::kInput);
  }
  std::cerr << "imdial: " << report.summary() << '\n';
  if (format == OutputFormat::kJson) {
    std::cout << report.to_json() << '\n';
  } else {
    std::cout << "wrote " << plural(report.records, "record") << " to " << opt.output.string() << '\n';
  }
  if (strict && !report.skipped.empty()) return exit_code(ExitCode::kFindings);
  return 0;
}

}  // namespace imdial::tools
