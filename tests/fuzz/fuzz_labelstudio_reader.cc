// Arbitrary bytes as a Label Studio export, through both readers (no images are opened):
//  * ingest_labelstudio_text, with the default options and with the permissive ones (every
//    annotation, predictions, unknown controls skipped, rounded pixels): errors render as one
//    line, the summary is one line, the --report JSON parses, and every record it would write
//    formats, re-reads to the same record and formats to the same line;
//  * labelstudio_boxes_text (with predictions, cancelled annotations and polygons as boxes), which reads through the
//    same reader: errors render as one line and every rectangle's `imdial labelstudio boxes` line
//    is valid JSON with finite corners, x1 <= x2, y1 <= y2.
#include <simdjson.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "imdial/converters/labelstudio.h"
#include "imdial/formats/imdial_io.h"

namespace {

using namespace imdial;
using namespace imdial::converters;

void one_line(const std::string& s) {
  if (s.find('\n') != std::string::npos) std::abort();
}

void valid_json(simdjson::dom::parser& parser, const std::string& text) {
  simdjson::dom::element root;
  if (auto err = parser.parse(text).get(root)) {
    std::fprintf(stderr, "not JSON (%s): %.2000s\n", simdjson::error_message(err), text.c_str());
    std::abort();
  }
}

void ingest(std::string_view text, const IngestOptions& options, simdjson::dom::parser& parser) {
  IngestReport rep = ingest_labelstudio_text(text, "fuzz.json", options);
  for (const Error& e : rep.errors) one_line(e.str());
  one_line(rep.summary());
  valid_json(parser, rep.to_json());
  if (!rep.errors.empty()) return;
  if (rep.records != rep.dataset.size()) std::abort();
  for (const Record& r : rep.dataset) {
    const std::string line = format_imdial_record(r);
    auto back = parse_imdial_record(line);
    if (!back.ok() || !(*back == r) || format_imdial_record(*back) != line) std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  simdjson::dom::parser parser;

  IngestOptions strict;
  strict.input = "fuzz.json";
  ingest(text, strict, parser);
  IngestOptions loose = strict;
  loose.annotations = AnnotationChoice::kEach;
  loose.use_predictions = true;
  loose.ignore_unknown = true;
  loose.round_pixels = true;
  loose.split = Split::kTrain;
  ingest(text, loose, parser);

  BoxesOptions bopt;
  bopt.input = "fuzz.json";
  bopt.include_predictions = true;
  bopt.include_cancelled = true;
  bopt.polygons_as_boxes = true;  // polygons too (their points are read only then)
  std::size_t seen = 0;
  BoxesReport boxes = labelstudio_boxes_text(text, "fuzz.json", bopt, [&](const LabelStudioRect& r) {
    ++seen;
    const Box& b = r.box;
    if (!std::isfinite(b.x1) || !std::isfinite(b.y1) || !std::isfinite(b.x2) || !std::isfinite(b.y2)) std::abort();
    if (!(b.x1 <= b.x2) || !(b.y1 <= b.y2)) std::abort();
    valid_json(parser, format_labelstudio_rect(r));
  });
  for (const Error& e : boxes.errors) one_line(e.str());
  if (seen != boxes.rects) std::abort();
  return 0;
}
