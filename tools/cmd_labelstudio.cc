// imdial labelstudio config | boxes | tasks: the labeling config, the generic rectangle layer
// (converters::labelstudio_boxes_lines) and tasks back out (converters::labelstudio_tasks).
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "imdial/converters/labelstudio.h"
#include "imdial/formats/atomic_file.h"
#include "imdial/formats/input_file.h"
#include "imdial/formats/json.h"
#include "imdial/formats/text.h"

namespace imdial::tools {

int run_labelstudio(int argc, char** argv) {
  CommandApp app("labelstudio", "Label Studio: the IM-Dial labeling config, rectangles of any export, tasks.");
  app.require_subcommand(1);

  bool mapping = false;
  CLI::App* config = app.add_subcommand("config", "print data/labelstudio/imdial.xml (the labeling config)");
  config->add_flag("--mapping", mapping, "print the default mapping file instead");

  converters::BoxesOptions boxes;
  CLI::App* bx = app.add_subcommand("boxes", "every rectangle of any Label Studio image export, in pixels (JSON lines); "
                                             "cancelled annotations are skipped, as ingest skips them");
  bx->add_option("export", boxes.input, "the JSON or JSON_MIN export")->required();
  bx->add_flag("--predictions", boxes.include_predictions, "include predictions");
  bx->add_flag("--include-cancelled", boxes.include_cancelled, "include cancelled annotations (was_cancelled)");
  std::string boxes_size;
  bx->add_option("--images", boxes.images_dir, "folder of the images: the size of a rectangle without "
                                                "original_width/height is its image's (looked up as ingest does)")
      ->check(CLI::ExistingDirectory);
  bx->add_option("--size", boxes_size, "image size WIDTHxHEIGHT of rectangles without original_width/height "
                                       "(after --images)");
  std::string polygons = "count";
  bx->add_option("--polygons", polygons, "polygons: count them (count) or list each as its enclosing box (bbox)")
      ->check(CLI::IsMember({"count", "bbox"}))
      ->capture_default_str();
  ReportOutput boxes_output(*bx, "the JSON lines (only when there are no errors)");
  OutputFormat boxes_format = OutputFormat::kText;
  add_format_option(*bx, boxes_format);

  converters::TasksOptions tasks;
  CLI::App* tk = app.add_subcommand("tasks", "an IM-Dial dataset -> a Label Studio import file (dialogues as predictions)");
  tk->add_option("dataset", tasks.input, "IM-Dial dataset")->required();
  tk->add_option("-o,--output", tasks.output, "tasks.json (written atomically)")->required();
  tk->add_option("--image-url", tasks.image_url, "prefix of data.image, e.g. /data/local-files/?d=imdial/images/")->required();
  tk->add_option("--cloud-url", tasks.cloud_url, "prefix of data.cloud for records with a cloud (default: --image-url)");
  tk->add_option("--mapping", tasks.mapping_file, "mapping file (default: the one matching imdial.xml)");

  if (int rc = parse(app, argc, argv); rc >= 0) return rc;

  if (config->parsed()) {
    auto text = read_input(data_dir() / "labelstudio" / (mapping ? "imdial.mapping.json" : "imdial.xml"),
                           "a file of imdial's data folder");
    if (!text) return report_error(text.error());
    std::cout << *text;
    return 0;
  }
  if (bx->parsed()) {
    if (boxes_format == OutputFormat::kJson && !boxes_output.to_file())
      return report_error(make_error("the JSON summary needs -o FILE (stdout holds the rectangles)", "--format"));
    boxes.polygons_as_boxes = polygons == "bbox";
    if (!boxes_size.empty()) {
      auto s = parse_size(boxes_size);
      if (!s) return report_error(s.error());
      boxes.size = *s;
    }
    if (auto s = boxes_output.open(); !s) return report_error(s.error());
    std::ostream& out = boxes_output.stream();
    auto report = converters::labelstudio_boxes_lines(
        boxes, [&out](std::string_view lines) { out.write(lines.data(), static_cast<std::streamsize>(lines.size())); });
    out.flush();
    // Nothing was read (no such file, not an export): the cause alone, no summary.
    if (report.tasks == 0 && !report.errors.empty()) return report_errors(report.errors);
    std::string other;
    for (const auto& [type, n] : report.other_regions) other += ", " + std::to_string(n) + " " + type + " (not rectangles)";
    if (report.without_size)
      other += ", " + plural(report.without_size, "rectangle") +
               " without original_width/height not listed (give --images DIR or --size WxH)";
    // Polygons listed as boxes (--polygons bbox) are counted apart from the rectangles.
    const std::string listed =
        plural(report.rects - report.polygons, "rectangle") +
        (report.polygons ? ", " + plural(report.polygons, "polygon") +
                               (report.polygons == 1 ? " as its enclosing box" : " as their enclosing boxes")
                         : "");
    if (!report.errors.empty()) {
      report_errors_summarised(report.errors);
      std::cerr << "imdial: labelstudio boxes: " << plural(report.tasks, "task") << ", " << listed << other << "; "
                << plural(report.errors.size(), "error") << (boxes_output.to_file() ? ", nothing written" : "")
                << '\n';
      return exit_code(ExitCode::kInput);
    }
    if (auto s = boxes_output.commit(); !s) return report_error(s.error());
    if (boxes_format == OutputFormat::kJson) {
      JsonWriter w;
      w.begin_object().key("tasks").value(static_cast<std::int64_t>(report.tasks));
      w.key("rectangles").value(static_cast<std::int64_t>(report.rects - report.polygons));
      w.key("polygons").value(static_cast<std::int64_t>(report.polygons));
      w.key("without_size").value(static_cast<std::int64_t>(report.without_size)).key("other_regions").begin_object();
      for (const auto& [type, n] : report.other_regions) w.key(type).value(static_cast<std::int64_t>(n));
      w.end_object().key("output").value(boxes_output.path().string()).end_object();
      std::cout << w.str() << '\n';
      return 0;
    }
    std::cerr << "imdial: labelstudio boxes: " << plural(report.tasks, "task") << ", " << listed << other << '\n';
    return 0;
  }
  auto report = converters::labelstudio_tasks(tasks);
  report_warnings(report.warnings);
  if (!report.errors.empty()) return report_errors(report.errors);
  std::cout << "wrote " << plural(report.tasks, "task") << " to " << tasks.output.string() << '\n';
  return 0;
}

}  // namespace imdial::tools
