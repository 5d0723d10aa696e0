// The IM-Dial v1 data model: one Record per dialogue. Regions are stored once per record and
// referenced by index everywhere else. Field-by-field documentation and invariants: formats/IMDIAL.md.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "imdial/formats/box.h"
#include "imdial/formats/error.h"

namespace imdial {

inline constexpr int kImdialVersion = 1;

enum class Split { kTrain, kVal, kTestSeen, kTestUnseen, kTestCluttered, kUnassigned };
Result<Split> parse_split(std::string_view text);
std::string_view to_string(Split split);
bool is_test_split(Split split);  // test splits may have no rounds

struct ImageRef {
  std::string file;    // relative to the dataset file's folder (or absolute)
  int width = 0;
  int height = 0;
  std::string sha256;  // lower-case hex of the file's bytes; empty = not recorded
  Size size() const { return {width, height}; }
  friend bool operator==(const ImageRef&, const ImageRef&) = default;
};

struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  friend bool operator==(const Intrinsics&, const Intrinsics&) = default;
};
// Finite values and fx, fy > 0: what every reader of intrinsics (IM-Dial, the Label Studio mapping,
// `replay --intrinsics`) requires. The field is left for the caller to set.
Status check_intrinsics(const Intrinsics& intrinsics);

enum class CloudFormat { kPcd, kDepth16Png };
Result<CloudFormat> parse_cloud_format(std::string_view text);
std::string_view to_string(CloudFormat format);

struct CloudRef {
  std::string file;
  CloudFormat format = CloudFormat::kPcd;
  std::optional<Intrinsics> intrinsics;  // required for depth16-png
  std::optional<double> depth_scale;     // metres per depth unit; required for depth16-png
  friend bool operator==(const CloudRef&, const CloudRef&) = default;
};

struct Region {
  Box box;                                 // pixels in the record's image
  std::string category;                    // empty = unknown
  std::optional<std::array<int, 4>> bins;  // quantised view (see Record::quant)
  friend bool operator==(const Region&, const Region&) = default;
};

struct Round {
  int ask = 0;                  // index of r^q_n in regions
  std::string question;         // q_n
  std::string answer;           // a_n
  std::vector<int> candidates;  // R_n, indices into regions
  friend bool operator==(const Round&, const Round&) = default;
};

// How the optional `bins` of the regions were made.
struct QuantInfo {
  int bins = 1000;
  std::string mode = "round";
  friend bool operator==(const QuantInfo&, const QuantInfo&) = default;
};

// A provenance value: a string, an integer or a boolean.
using SourceValue = std::variant<std::string, std::int64_t, bool>;

struct Record {
  std::string id;
  Split split = Split::kUnassigned;
  ImageRef image;
  std::optional<CloudRef> cloud;
  std::vector<Region> regions;
  std::string utterance;        // the intention-oriented utterance ℓ
  std::vector<int> candidates;  // R_0
  std::vector<Round> rounds;    // N >= 0 question-answer rounds
  int target = 0;               // index of r* in regions
  std::optional<QuantInfo> quant;
  // Provenance, in the order written (e.g. tool, task, annotation, annotator).
  std::vector<std::pair<std::string, SourceValue>> source;

  // R_N: the candidates of the last round, or R_0 when there are no rounds.
  const std::vector<int>& final_candidates() const {
    return rounds.empty() ? candidates : rounds.back().candidates;
  }
  friend bool operator==(const Record&, const Record&) = default;
};

// The region boxes of `rec` checked against its image (box_fault), for the commands that use
// them (export, quantize). With `clip`, a box reaching outside is clipped and counted in
// `clipped`; every other fault is an error "record 'ID': box B: FAULT" at regions[i].box, with
// the --clip hint where clipping would help. Errors carry no file: the caller places them.
std::vector<Error> check_region_boxes(Record& rec, bool clip, std::size_t& clipped);

}  // namespace imdial
