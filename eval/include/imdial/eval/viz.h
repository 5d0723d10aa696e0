// --viz DIR: one PNG per (method, dialogue) — the image with the target (green), the prediction
// (red) and the candidates (thin), the dialogue as caption — and DIR/index.html listing them,
// failures first.
#pragma once

#include <filesystem>
#include <vector>

#include "imdial/eval/evaluate.h"
#include "imdial/eval/predictions.h"
#include "imdial/formats/media_paths.h"
#include "imdial/formats/record.h"

namespace imdial::eval {

struct VizOptions {
  std::filesystem::path dir;
  std::filesystem::path dataset_file;  // images are resolved relative to it
  MediaRoots roots;                    // or under --image-root
  double tau = 0.5;                    // a dialogue is a failure when the prediction misses at tau
};

struct VizSummary {
  std::size_t images = 0;
  std::size_t failures = 0;
};

// Errors: an image that cannot be read (named with the record id), an unwritable folder.
// `report` supplies the missing predictions (drawn without a red box, listed as failures).
Result<VizSummary> write_viz(const std::vector<Record>& records, const std::vector<Prediction>& predictions,
                             const Report& report, const VizOptions& options);

}  // namespace imdial::eval
