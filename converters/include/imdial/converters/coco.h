// COCO detection files and YOLO label folders, rows of the dataset formats table
// (dataset_formats.h; what each keeps and loses: converters/COCO.md).
#pragma once

#include <filesystem>
#include <iosfwd>
#include <string_view>
#include <vector>

#include "imdial/converters/dataset_formats.h"

namespace imdial::converters {

// The category (COCO) and class (YOLO) of regions without one: both formats need one on every box.
// COCO marks it, so that reading it back gives the empty category again.
inline constexpr std::string_view kNoCategory = "unlabelled";

// IM-Dial -> one COCO file: images (file names relative to the output, sizes, and each image's
// dialogues under "imdial"), one annotation per distinct region of an image, categories by name.
Status write_coco(std::ostream& out, const std::vector<Record>& records, const FormatContext& context, ConvertStats& stats);
// COCO -> IM-Dial: the dialogues of a COCO file imdial wrote (regions from the annotations they
// name, so boxes edited in another tool come back edited); with context.dataset, a COCO file's
// boxes (a detector's, an annotation tool's) added as regions to the records of that dataset
// whose image they belong to.
LoadedDataset read_coco(std::istream& in, std::string_view file, const FormatContext& context, ConvertStats& stats);

// IM-Dial -> a YOLO folder (the Ultralytics layout): data.yaml, classes.txt, and per split
// images/SPLIT/NAME (links to the images) and labels/SPLIT/STEM.txt ("class cx cy w h",
// normalised). `dir` is a new folder, written whole or not at all.
Status write_yolo(const std::filesystem::path& dir, const std::vector<Record>& records, const FormatContext& context,
                  ConvertStats& stats);

}  // namespace imdial::converters
