// imdial export: training sequences for VG, Q-gen and A-int, and the evaluation file.
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "imdial/converters/export.h"

namespace imdial::tools {

int run_export(int argc, char** argv) {
  converters::ExportOptions opt;
  std::string module;
  std::string format, quant, compat;  // parsed when given
  std::string prompts = "reference";  // resolved in data_dir() below
  std::size_t cache_mb = opt.image_cache_bytes >> 20;
  CommandApp app("export",
                 "Write the training files of the PROGrasp modules (VG, Q-gen, A-int) and the evaluation "
                 "file from an IM-Dial dataset, as OFA TSV or JSON Lines (converters/EXPORT.md).");
  app.add_option("module", module, "vg, qgen, aint, eval or all")->required();
  app.add_option("dataset", opt.dataset, "IM-Dial file")->required();
  app.add_option("-o,--output", opt.output_dir, "output folder (files appear atomically, when the run succeeded)")
      ->required();
  app.add_option("--format", format,
                 choices_help("ofa-tsv (default: the reference layouts) or jsonl", opt.format, converters::parse_export_format));
  add_option_with_default(app, "--bins", opt.bins, "number of location bins (default {})");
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
  if (int rc = parse_if_given(app, "--format", format, converters::parse_export_format, opt.format); rc >= 0) return rc;
  if (!quant.empty()) {
    auto q = parse_quant_mode(quant);
    if (!q) return report_error(make_error(q.error().message, "--quant"));
    opt.quant = *q;
  }
  if (int rc = parse_if_given(app, "--compat", compat, converters::parse_export_compat, opt.compat); rc >= 0) return rc;
  opt.prompts = prompts == "reference" ? data_dir() / "prompts" / "reference.json" : std::filesystem::path(prompts);
  opt.image_cache_bytes = cache_mb << 20;

  converters::ExportReport report = converters::export_dataset(opt);
  if (!report.errors.empty()) return report_errors(report.errors);
  report_warnings(report.warnings());
  std::size_t rows = 0;
  for (const auto& file : report.files) {
    std::cout << (opt.output_dir / file.name).string() << "  " << file.rows << " rows\n";
    rows += file.rows;
  }
  std::cout << "wrote " << rows << " rows from " << report.records << " records in " << report.files.size()
            << " files (" << converters::to_string(opt.format) << "); images read " << report.image_reads
            << ", from cache " << report.image_cache_hits << "\n";
  return report.has_omissions() ? exit_code(ExitCode::kFindings) : 0;
}

}  // namespace imdial::tools
