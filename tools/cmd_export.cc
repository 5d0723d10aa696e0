// imdial export: training sequences for VG, Q-gen and A-int, and the evaluation file.
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "imdial/converters/export.h"
#include "imdial/formats/input_file.h"
#include "imdial/formats/text.h"

namespace imdial::tools {

int run_export(int argc, char** argv) {
  converters::ExportOptions opt;
  std::string module;
  std::string layout, quant, compat;  // parsed when given
  std::string format;                 // the report format; ofa-tsv|jsonl: the old spelling of --as
  std::string prompts = "reference";  // converters::prompt_set_file resolves it
  std::size_t cache_mb = opt.image_cache_bytes >> 20;
  CommandApp app("export",
                 "Write the training files of the PROGrasp modules (VG, Q-gen, A-int) and the evaluation "
                 "file from an IM-Dial dataset, as OFA TSV or JSON Lines (converters/EXPORT.md).");
  app.add_option("module", module, "vg, qgen, aint, eval or all")->required();
  app.add_option("dataset", opt.dataset, "IM-Dial file")->required();
  app.add_option("-o,--output", opt.output_dir, "output folder (files appear atomically, when the run succeeded)")
      ->required();
  app.add_option("--as", layout,
                 choices_help("the files' layout: ofa-tsv (default: the reference layouts) or jsonl", opt.format,
                              converters::parse_export_format));
  app.add_option("--format", format,
                 "the report on stdout: text (default) or json (the manifest, export.json); ofa-tsv|jsonl: the old "
                 "spelling of --as, still taken");
  add_option_with_default(app, "--bins", opt.bins, "number of location bins (default {})");
  add_media_root_options(app, opt.roots, false);
  app.add_flag("--clip", opt.clip,
               "clip region boxes that reach outside their image to it, and count them (default: such a box is an "
               "error naming its record)");
  app.add_option("--quant", quant, "round or floor for every module (default round; floor for VG under --compat reference)");
  app.add_option("--prompts", prompts, "prompt set: reference (data/prompts/reference.json) or a JSON file");
  app.add_option("--compat", compat,
                 choices_help("reference: reproduce the reference preprocessing byte for byte; none (default)", opt.compat,
                              converters::parse_export_compat));
  add_option_with_default(app, "--shard-size", opt.shard_size, "rows per output file (default {}: one file per split and module)");
  add_option_with_default(app, "--image-cache-mb", cache_mb, "memory for images shared by several dialogues (default {})");
  if (int rc = parse(app, argc, argv); rc >= 0) return rc;

  auto modules = converters::parse_export_modules(module);
  if (!modules) return report_error(make_error(modules.error().message, "MODULE"));
  opt.modules = *modules;
  bool json_report = false;
  if (format == "json" || format == "text") {
    json_report = format == "json";
  } else if (!format.empty()) {
    if (!layout.empty()) return report_error(make_error("give the layout once, with --as", "--format"));
    if (auto f = converters::parse_export_format(format); !f)
      return report_error(make_error("'" + format + "': text or json (the files' layout is --as ofa-tsv|jsonl)", "--format"));
    report_warnings({"--format " + format + " is now --as " + format + " (--format is the report format, as in every command)"});
    layout = format;
  }
  if (!layout.empty()) {
    auto f = converters::parse_export_format(layout);
    if (!f) return report_error(make_error(f.error().message, "--as"));
    opt.format = *f;
  }
  if (!quant.empty()) {
    auto q = parse_quant_mode(quant);
    if (!q) return report_error(make_error(q.error().message, "--quant"));
    opt.quant = *q;
  }
  if (int rc = parse_if_given(app, "--compat", compat, converters::parse_export_compat, opt.compat); rc >= 0) return rc;
  opt.prompts = converters::prompt_set_file(prompts);
  opt.image_cache_bytes = cache_mb << 20;

  converters::ExportReport report = converters::export_dataset(opt);
  if (!report.errors.empty()) return report_errors(report.errors);
  report_warnings(report.warnings());
  if (json_report) {
    auto manifest = read_input(opt.output_dir / "export.json", "the export's manifest");
    if (!manifest) return report_error(manifest.error());
    std::cout << *manifest;
    return report.has_omissions() ? exit_code(ExitCode::kFindings) : 0;
  }
  std::size_t rows = 0;
  for (const auto& file : report.files) {
    std::cout << (opt.output_dir / file.name).string() << "  " << plural(file.rows, "row") << "\n";
    rows += file.rows;
  }
  std::cout << "wrote " << plural(rows, "row") << " from " << plural(report.records, "record") << " in "
            << plural(report.files.size(), "file") << " (" << converters::to_string(opt.format) << "); images read " << report.image_reads
            << ", from cache " << report.image_cache_hits << "\n";
  return report.has_omissions() ? exit_code(ExitCode::kFindings) : 0;
}

}  // namespace imdial::tools
