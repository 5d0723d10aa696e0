#include "imdial/converters/dataset_formats.h"

#include <fstream>

#include "imdial/converters/coco.h"
#include "imdial/converters/labelstudio.h"
#include "imdial/converters/prograsp_json.h"
#include "imdial/formats/atomic_file.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/formats/input_file.h"

namespace imdial::converters {
namespace {

LoadedDataset read_imdial_entry(std::istream& in, std::string_view file_name, const FormatContext&, ConvertStats&) {
  return read_imdial(in, file_name);
}

// A reader that has no warnings to give.
template <LoadedDataset (*Read)(std::istream&, std::string_view, const FormatContext&)>
LoadedDataset quiet(std::istream& in, std::string_view file_name, const FormatContext& context, ConvertStats&) {
  return Read(in, file_name, context);
}

Status write_imdial_entry(std::ostream& out, const std::vector<Record>& records, const FormatContext&,
                          ConvertStats&) {
  write_imdial(out, records);
  return {};
}

// The one table of dataset formats.
constexpr DatasetFormat kFormats[] = {
    {"imdial", "IM-Dial v1 JSON Lines (formats/IMDIAL.md)", ".imdial.jsonl", &read_imdial_entry,
     &write_imdial_entry},
    {"prograsp", "the reference prograsp_{split}.json list (converters/PROGRASP.md)", ".json",
     &quiet<read_prograsp_json>, &write_prograsp_json},
    {"labelstudio", "a Label Studio JSON / JSON_MIN export, read-only (converters/LABELSTUDIO.md)", ".json",
     &quiet<read_labelstudio_format>, nullptr},
    {"coco", "COCO detection JSON, dialogues under images[].imdial; --from coco --dataset D adds its boxes to D (converters/COCO.md)",
     ".json", &read_coco, &write_coco},
    {"yolo", "a YOLO folder (Ultralytics layout: data.yaml, images/, labels/), write-only (converters/COCO.md)", "",
     nullptr, nullptr, &write_yolo},
};

}  // namespace

std::span<const DatasetFormat> dataset_formats() { return kFormats; }

const DatasetFormat* find_dataset_format(std::string_view name) {
  for (const DatasetFormat& f : kFormats)
    if (f.name == name) return &f;
  return nullptr;
}

std::string dataset_format_names(FormatUse use) {
  std::string out;
  for (const DatasetFormat& f : kFormats) {
    if ((use == FormatUse::kWrite && !f.writable()) || (use == FormatUse::kRead && !f.readable())) continue;
    if (!out.empty()) out += ", ";
    out += f.name;
  }
  return out;
}

Status ConvertOptions::check() const {
  const DatasetFormat* f = find_dataset_format(from);
  if (!f) return make_error("unknown format '" + from + "' (known: " + dataset_format_names() + ")", "--from");
  if (!f->readable())
    return make_error("format '" + from + "' is write-only (readable: " + dataset_format_names(FormatUse::kRead) + ")", "--from");
  const DatasetFormat* t = find_dataset_format(to);
  if (!t) return make_error("unknown format '" + to + "' (known: " + dataset_format_names(FormatUse::kWrite) + ")", "--to");
  if (!t->writable()) {
    if (to == "labelstudio")
      return make_error("'labelstudio' is read-only here: Label Studio tasks are written by `imdial labelstudio tasks D -o "
                        "tasks.json --image-url PREFIX` (writable: " + dataset_format_names(FormatUse::kWrite) + ")", "--to");
    return make_error("format '" + to + "' cannot be written (writable: " + dataset_format_names(FormatUse::kWrite) + ")", "--to");
  }
  // As ingest: the images are where sizes and hashes come from; without them, ingest --no-images.
  if (from == "labelstudio" && context.images_dir.empty())
    return make_error("give --images DIR (the folder of the export's images); for images kept in Label Studio's storage, "
                      "imdial ingest labelstudio EXPORT --no-images",
                      "--images");
  if (!context.dataset.empty() && from != "coco")
    return make_error("only --from coco adds to a dataset's records", "--dataset");
  if (input.empty()) return make_error("no input file", "INPUT");
  if (output.empty()) return make_error("no output file", "-o");
  return {};
}

ConvertReport convert(const ConvertOptions& options) {
  ConvertReport report;
  if (auto s = options.check(); !s) {
    report.errors.push_back(s.error());
    return report;
  }
  const DatasetFormat& from = *find_dataset_format(options.from);
  const DatasetFormat& to = *find_dataset_format(options.to);
  std::ifstream in;
  if (auto s = open_input(options.input, "a " + std::string(from.name) + " file", in); !s) {
    report.errors.push_back(s.error());
    return report;
  }
  FormatContext ctx = options.context;
  ctx.output_path = options.output;
  ctx.input_path = options.input;
  LoadedDataset data = from.read(in, options.input.string(), ctx, report.stats);
  report.errors = std::move(data.errors);
  if (!report.errors.empty()) return report;
  report.records = data.records.size();
  // An input without records is no dataset, whatever its format (README "Exit codes"); with
  // --dataset, a detections file without a box would rewrite D unchanged.
  if (data.records.empty()) {
    report.errors.push_back(file_error(options.input.string(), "no records"));
    return report;
  }
  if (to.write_folder) {
    if (auto s = to.write_folder(options.output, data.records, ctx, report.stats); !s) report.errors.push_back(s.error());
    return report;
  }
  AtomicFile out;
  if (auto s = out.open(options.output); !s) {
    report.errors.push_back(s.error());
    return report;
  }
  if (auto s = to.write(out.stream(), data.records, ctx, report.stats); !s) {
    report.errors.push_back(s.error());
    return report;
  }
  if (auto s = out.commit(); !s) report.errors.push_back(s.error());
  return report;
}

}  // namespace imdial::converters
