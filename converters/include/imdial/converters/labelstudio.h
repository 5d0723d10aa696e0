// Label Studio: ingesting exports into IM-Dial, the generic rectangle layer, and tasks back out.
// The conformance policy (what is repaired with a counted warning, what is skipped and listed,
// what is rejected), the image-reference rule and the mapping file format are in
// converters/LABELSTUDIO.md; the labeling config is data/labelstudio/imdial.xml.
//
// Coordinates: Label Studio stores x, y, width, height in percent of original_width/height.
// Pixels are x1 = x * W / 100, x2 = (x + width) * W / 100 (both corners in double), never
// rounded unless IngestOptions::round_pixels; a rotated rectangle (clockwise about its top-left
// corner, in pixel space) becomes the axis-aligned box enclosing it.
#pragma once

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "imdial/converters/dataset_formats.h"
#include "imdial/formats/box.h"
#include "imdial/formats/category_list.h"
#include "imdial/formats/error.h"
#include "imdial/formats/record.h"

namespace imdial::converters {

// ---------------------------------------------------------------------------------------------
// The mapping: which control names and labels of a Label Studio project mean which IM-Dial role.

// A role of a box: in R_n (kCandidate, round n; n = 0 is R_0), the asked region r^q_n (kAsk,
// n >= 1), or the target r*.
struct BoxRole {
  enum class Kind { kCandidate, kAsk, kTarget };
  Kind kind = Kind::kCandidate;
  int round = 0;
  friend bool operator==(const BoxRole&, const BoxRole&) = default;
};
// A role of a text: the utterance, or question/answer of round n >= 1.
struct TextRole {
  enum class Kind { kUtterance, kQuestion, kAnswer };
  Kind kind = Kind::kUtterance;
  int round = 0;
  friend bool operator==(const TextRole&, const TextRole&) = default;
};
// "candidate:0", "ask:1", "target", "utterance", "question:1", "answer:1".
Result<BoxRole> parse_box_role(std::string_view text);
Result<TextRole> parse_text_role(std::string_view text);
std::string to_string(const BoxRole& role);
std::string to_string(const TextRole& role);

struct LabelStudioMapping {
  std::string image_key = "image";  // task.data key holding the image reference
  std::string image_tag = "scene";  // the Image tag's name (results' to_name)
  std::string box_control = "box";  // the RectangleLabels tag's name
  std::vector<std::pair<std::string, std::vector<BoxRole>>> labels;  // label -> roles, in file order
  std::vector<std::pair<std::string, TextRole>> texts;               // TextArea name -> role
  std::string category_control = "category";  // per-region TextArea/Choices naming the object; "" = none
  std::vector<std::string> ignore;            // controls read and ignored (e.g. a review flag)
  std::vector<std::string> link_relations;    // relation labels meaning "same object" ([] = any relation)
  double iou_threshold = 0.5;                 // matching redrawn stage boxes to R_0 boxes
  std::string record_id_key = "imdial_id";    // task.data key that, when present, names the record
  std::string split_key = "imdial_split";     // task.data key that, when present, gives the split
  // The record's point cloud (or depth image) of the same view: a task.data key holding a file
  // reference like the image's ("" = none). One camera per project, so the format and, for
  // depth16-png, the intrinsics and depth scale are the mapping's, not the task's.
  std::string cloud_key = "cloud";
  CloudFormat cloud_format = CloudFormat::kPcd;
  std::optional<Intrinsics> cloud_intrinsics;
  std::optional<double> cloud_depth_scale;

  const std::vector<BoxRole>* roles_of(std::string_view label) const;
  const TextRole* text_role_of(std::string_view control) const;
  // The label whose roles are exactly `roles` (order-insensitive), or nullptr.
  const std::string* label_for(const std::vector<BoxRole>& roles) const;
  std::string text_control_for(const TextRole& role) const;  // "" when none
  Status check() const;
};

// The mapping that matches data/labelstudio/imdial.xml (the same as
// data/labelstudio/imdial.mapping.json; a test keeps them equal).
const LabelStudioMapping& default_labelstudio_mapping();
Result<LabelStudioMapping> parse_labelstudio_mapping(std::string_view json, std::string_view file_name);
Result<LabelStudioMapping> read_labelstudio_mapping(const std::filesystem::path& path);

// ---------------------------------------------------------------------------------------------
// Ingest: a Label Studio JSON (or JSON_MIN) export -> an IM-Dial file.

enum class AnnotationChoice {
  kSingle,       // the default: exactly one usable annotation per task, else an error
  kLatest,       // the one with the latest updated_at (then created_at); a tie is an error
  kGroundTruth,  // the one marked ground_truth (or the only one); several marked is an error
  kEach,         // one dialogue per usable annotation
};
Result<AnnotationChoice> parse_annotation_choice(std::string_view text);

struct IngestOptions {
  std::filesystem::path input;
  std::filesystem::path output;
  std::filesystem::path images_dir;  // the command needs it or no_images; empty = do not open images
  // --no-images: no image is opened; each record's size comes from the regions'
  // original_width/original_height (a task without them is an error naming it), image.file is the
  // task's image reference as written (resolved under --image-root by the commands that need
  // pixels: formats/labelstudio_reference.h), and no sha256 is recorded.
  bool no_images = false;
  std::filesystem::path clouds_dir;  // where data[cloud_key] resolves; empty = images_dir
  std::filesystem::path mapping_file;  // empty = default_labelstudio_mapping()
  std::filesystem::path report_file;   // empty = no report file
  // --categories FILE (formats/category_list.h): each region's category becomes the list's name
  // for it ("Coke cans " -> "coke can"); a category the list does not know is kept as written and
  // reported, one warning kind per category. Loaded from the file by the ingest when not given.
  std::filesystem::path categories_file;
  std::shared_ptr<const CategoryList> categories;
  AnnotationChoice annotations = AnnotationChoice::kSingle;
  bool use_predictions = false;  // predictions count as annotations
  bool ignore_unknown = false;   // unknown controls/labels: skip and list instead of failing
  bool round_pixels = false;     // round box corners to integers (off: exact percent -> pixel)
  // Keep every rectangle as drawn: outside the image or with a negative size it is neither refused,
  // clipped nor normalised. For the annotator's round trip, which validates what it gets; not
  // offered by `ingest`, whose output must be usable.
  bool keep_boxes_as_drawn = false;
  Split split = Split::kUnassigned;  // for tasks whose data has no split key
  std::size_t max_errors = 20;       // errors collected before giving up
  // A point cloud the export names but that cannot be found is an error (`--strict`); by default
  // it is a warning and the record is kept without a cloud (a cloud is optional in IM-Dial).
  bool require_clouds = false;
  // Also return the records in IngestReport::dataset. The command turns this off: the records then
  // stream to the output's temporary file, so memory does not grow with the export.
  bool keep_records = true;
  // Worker threads for parsing and assembling tasks (0 = the hardware's, at most 8). Results are
  // committed in file order, so the output and the report do not depend on it.
  unsigned threads = 0;
  Status check() const;
};

struct SkippedItem {
  std::string task;        // task id as written
  std::string annotation;  // annotation id, "" for the whole task
  std::string region;      // region id, "" for a whole annotation or task
  std::string reason;
};

// The warning kind of a point cloud that was not found (IngestReport::warnings).
inline constexpr std::string_view kCloudNotFound =
    "point cloud not found: record kept without one (give its folder with --clouds; --strict makes this an error)";

struct IngestReport {
  std::size_t tasks = 0;
  std::size_t records = 0;
  std::size_t bytes = 0;
  bool json_min = false;
  std::vector<Record> dataset;           // what was (or would be) written, with keep_records
  std::vector<SkippedItem> skipped;      // every skipped task, annotation or region
  std::map<std::string, std::size_t> warnings;  // repaired defects, counted by kind
  std::vector<std::string> warning_details;     // the first few, "task 17: ..."
  std::size_t ignored_predictions = 0;
  std::size_t ignored_drafts = 0;
  std::vector<Error> errors;  // rejected input: nothing is written when there are any
  bool fatal = false;         // the export could not be read at all (options, mapping, file): errors has the one cause
  bool stopped_at_max_errors = false;
  std::size_t tasks_not_read = 0;  // after the max_errors cut

  std::string summary() const;   // one line for stderr
  std::string to_json() const;   // the --report file
};

// Reads the export (streamed: one task in memory at a time), writes options.output atomically
// when there are no errors, and the report file when asked.
IngestReport ingest_labelstudio(const IngestOptions& options);
// The same on bytes in memory (no output file is written; tests and the dataset-format row).
IngestReport ingest_labelstudio_text(std::string_view text, std::string_view file_name, const IngestOptions& options);

// The read-only row of the dataset-format table (`imdial convert --from labelstudio`): default
// mapping and options, images from context.images_dir when set.
LoadedDataset read_labelstudio_format(std::istream& in, std::string_view file_name, const FormatContext& context);

// ---------------------------------------------------------------------------------------------
// The generic layer: every rectangle of any Label Studio image project, in pixels.

struct LabelStudioRect {
  std::string task;
  std::string annotation;  // "" in JSON_MIN exports without annotation_id
  bool prediction = false;
  std::string region;      // the result id ("" in JSON_MIN)
  std::string from_name;
  std::vector<std::string> labels;
  Size image;              // original_width, original_height
  double x = 0, y = 0, width = 0, height = 0;  // pixels, the unrotated rectangle (top-left, size)
  double rotation = 0;                          // degrees clockwise about (x, y)
  Box box;                 // axis-aligned box in the image (encloses the rotated rectangle)
  std::string image_ref;   // the task's reference to the image (data[to_name], else data.image); "" if none
  bool polygon = false;    // BoxesOptions::polygons_as_boxes: a polygon's enclosing box
};

struct BoxesOptions {
  std::filesystem::path input;
  bool include_predictions = false;
  // Cancelled annotations (was_cancelled) are skipped, as the ingest skips them; true lists them too.
  bool include_cancelled = false;
  // The image size of rectangles whose result has no original_width/height (results made through
  // the API): the decoded size of its image, looked for under `images_dir` as the ingest looks
  // (converters/LABELSTUDIO.md, "Image references"; an error naming the region when it is not
  // there), else `size`; without either they are counted and not listed.
  std::filesystem::path images_dir;
  std::optional<Size> size;
  // Polygons (JSON exports) listed as the box enclosing their points; otherwise counted only.
  bool polygons_as_boxes = false;
  // Worker threads reading the export (0 = the hardware's, at most 8); the listing is the same.
  unsigned threads = 0;
  Status check() const;
};

struct BoxesReport {
  std::size_t tasks = 0;
  std::size_t rects = 0;
  std::size_t without_size = 0;  // rectangles without original_width/height (and no BoxesOptions::size)
  std::size_t polygons = 0;      // of `rects`: polygons listed as their enclosing box (polygons_as_boxes)
  std::map<std::string, std::size_t> other_regions;  // non-rectangle results by type
  // Regions with impossible values (a size that is no image, a corner beyond it), one each with
  // task, annotation and region ids, the listing going on; then the error that stopped it, if any.
  std::vector<Error> errors;
};

// Calls `fn` for every rectangle, in file order. The export is read by the ingest's reader, so a
// malformed task is reported in the ingest's words; the listing stops at the first error.
BoxesReport labelstudio_boxes(const BoxesOptions& options, const std::function<void(const LabelStudioRect&)>& fn);
BoxesReport labelstudio_boxes_text(std::string_view text, std::string_view file_name, const BoxesOptions& options,
                                   const std::function<void(const LabelStudioRect&)>& fn);
// The same listing as lines of format_labelstudio_rect (each ending in '\n'), formatted on the
// worker threads and handed to `write` in file order, several lines at a time (the command's path).
BoxesReport labelstudio_boxes_lines(const BoxesOptions& options, const std::function<void(std::string_view)>& write);
// {"task":..,"annotation":..,"region":..,"labels":[..],"box":[x1,y1,x2,y2],"rotation":..,...}
std::string format_labelstudio_rect(const LabelStudioRect& rect);

// ---------------------------------------------------------------------------------------------
// Back to Label Studio: an import file whose tasks carry each dialogue as a prediction.

struct TasksOptions {
  std::filesystem::path input;   // IM-Dial dataset
  std::filesystem::path output;  // tasks.json
  std::string image_url;         // prefix; data.image = prefix + image file name
  std::string cloud_url;         // prefix of data.cloud (records with a cloud); empty = image_url
  std::filesystem::path mapping_file;
  std::string model_version = "imdial";
  Status check() const;
};

struct TasksReport {
  std::size_t tasks = 0;
  std::vector<std::string> warnings;
  std::vector<Error> errors;
};

TasksReport labelstudio_tasks(const TasksOptions& options);
// In memory: the import file's text for `records`.
Result<std::string> labelstudio_tasks_json(const std::vector<Record>& records, const TasksOptions& options,
                                           const LabelStudioMapping& mapping, std::vector<std::string>& warnings);

}  // namespace imdial::converters
