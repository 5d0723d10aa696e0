#include <iostream>

#include "cli.h"
#include "commands.h"
#include "imdial/converters/dataset_formats.h"
#include "imdial/formats/json.h"
#include "imdial/formats/text.h"

namespace imdial::tools {

int run_convert(int argc, char** argv) {
  const converters::ConvertOptions defaults;
  converters::ConvertOptions opt;
  std::string split, size;  // parsed when given
  CommandApp app("convert", "Convert a dataset between formats (" + converters::dataset_format_names() + ").");
  app.add_option("input", opt.input, "input file")->required();
  app.add_option("-o,--output", opt.output, "output file (written atomically); for --to yolo a new folder")->required();
  add_option_with_default(app, "--from", opt.from, "input format: " + converters::dataset_format_names(converters::FormatUse::kRead) + " (default {})");
  add_option_with_default(app, "--to", opt.to, "output format: " + converters::dataset_format_names(converters::FormatUse::kWrite) +
                                                   " (default {}; Label Studio tasks: imdial labelstudio tasks)");
  app.add_option("--split", split, "split for formats that carry none (prograsp): train, val, test-seen, ...");
  app.add_option("--images", opt.context.images_dir, "folder of the images named by the input (size and sha256 are read)");
  app.add_option("--dataset", opt.context.dataset,
                 "with --from coco: the IM-Dial file whose records get the COCO boxes as regions (matched by image)");
  app.add_option("--size", size, with_default("image size assumed without --images (default {})", opt.context.image_size));
  app.add_format_option();
  if (int rc = parse(app, argc, argv); rc >= 0) return rc;
  if (opt.from.empty()) opt.from = defaults.from;
  if (opt.to.empty()) opt.to = defaults.to;
  if (int rc = parse_if_given(app, "--split", split, parse_split, opt.context.split); rc >= 0) return rc;
  if (int rc = parse_if_given(app, "--size", size, parse_size, opt.context.image_size); rc >= 0) return rc;

  converters::ConvertReport report = converters::convert(opt);
  if (!report.errors.empty()) return report_errors(report.errors);
  report_warnings(report.stats.warnings);
  if (app.format() == OutputFormat::kJson) {
    JsonWriter w;
    w.begin_object().key("records").value(static_cast<std::int64_t>(report.records));
    w.key("output").value(opt.output.string()).key("from").value(opt.from).key("to").value(opt.to);
    w.key("warnings").value(static_cast<std::int64_t>(report.stats.warnings.size())).end_object();
    std::cout << w.str() << '\n';
  } else {
    std::cout << "wrote " << plural(report.records, "record") << " (" << opt.to << ") to " << opt.output.string();
    if (!report.stats.warnings.empty()) std::cout << ", " << plural(report.stats.warnings.size(), "warning");
    std::cout << '\n';
  }
  return 0;
}

}  // namespace imdial::tools
