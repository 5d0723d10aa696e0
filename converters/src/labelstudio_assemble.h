// Assembling one dialogue: one annotation's items (labelstudio_item.h) -> an IM-Dial record, a
// skip or an error, by the rules of converters/LABELSTUDIO.md ("Assembling one dialogue" and the
// conformance rows about boxes, texts, regions and rounds). A pure function: no files, no
// threads, no report; what it repairs comes back as warnings, what it leaves out as skipped items.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "labelstudio_item.h"

namespace imdial::converters::ls {

// Percent (0..100 of W, H) -> pixels: the box enclosing the rectangle with top-left (x, y),
// size (w, h) before rotation, turned `rotation` degrees clockwise about (x, y) in pixel space.
// Unrotated boxes use x2 = (x + w) * W / 100 so both corners come from the percent values
// directly. `imdial labelstudio boxes` prints its rectangles with it too.
struct PixelRect {
  double x = 0, y = 0, w = 0, h = 0;  // pixels, unrotated
  Box box;                            // enclosing axis-aligned box
};
PixelRect percent_to_pixels(double x, double y, double w, double h, double rotation, Size size);

// The task's image as far as assembly needs it. The caller resolved and opened it (or there is
// no --images folder); its decode may still be running.
struct ImageFacts {
  std::string_view file;    // the record's image.file
  std::string_view sha256;  // "" when not opened
  bool opened = false;  // read from --images: the decoded size is the truth
  std::optional<Size> decoded;  // its decoded size, when known
};

// The rest of what assembly reads: who and where (messages, the record's id and source), the task
// data the mapping names, and the resolved cloud.
struct DialogueContext {
  std::string_view task_id;                  // as written
  std::optional<std::int64_t> task_number;   // the id when it is an integer (source.task)
  const AnnotationMeta* annotation = nullptr;
  bool several = false;                      // one of several dialogues of the task
  std::string_view where;                    // "task T: annotation A", for messages
  std::optional<std::string_view> record_id;  // data[record_id_key], when a string
  std::optional<std::string_view> split;      // data[split_key], when a string
  std::optional<CloudRef> cloud;
};

struct AssembledDialogue {
  // Exactly one of: a record, a skip reason, an error (field path and message; the caller adds
  // the file and the task's offset), or needs_decoded_size.
  std::optional<Record> record;
  std::string skip;
  std::optional<Error> error;
  // The image was opened and the export gives no size: call again with ImageFacts::decoded.
  bool needs_decoded_size = false;
  // With a record from an opened image: the size the export gives, to check against the decoded
  // image when the record is committed.
  std::optional<Size> check_size;
  // Repairs and regions left out, in order; they count even when the outcome is a skip or an error.
  std::vector<Warning> warnings;
  std::vector<SkippedItem> skipped;
};

// `items` in result order; reads options.ignore_unknown, round_pixels and split.
AssembledDialogue assemble_dialogue(std::span<const Item> items, const LabelStudioMapping& mapping,
                                    const ImageFacts& image, const DialogueContext& context,
                                    const IngestOptions& options);

}  // namespace imdial::converters::ls
