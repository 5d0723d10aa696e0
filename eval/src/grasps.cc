// --grasps: `imdial replay -o` output (grasp/README.md, "imdial replay") joined to the dataset by
// id. Only `id` and `failure` are read; "none" is a planned grasp, every other reason a failure.
#include <array>
#include <fstream>

#include <simdjson.h>

#include "evaluator.h"
#include "imdial/formats/input_file.h"
#include "imdial/formats/json_read.h"
#include "imdial/formats/limits.h"
#include "imdial/formats/lines.h"

namespace imdial::eval::internal {
namespace {

// The failure reasons replay writes (grasp/README.md, "Failure reasons"); "none" is success.
constexpr std::array<std::string_view, 9> kFailures = {"none",       "empty_box",  "no_valid_points",
                                                       "no_table",   "nothing_above_table", "no_cluster",
                                                       "too_wide",   "no_box",     "cloud_missing"};

}  // namespace

void Evaluator::add_grasps_file(std::size_t file, const std::filesystem::path& path) {
  if (grasps_.size() <= file) grasps_.resize(file + 1);
  std::vector<GraspOutcome>& outcome = grasps_[file];
  outcome.assign(targets_.size(), GraspOutcome::kNoLine);
  const std::string name = path.string();
  auto fail = [&](std::int64_t line, std::string field, std::string message) {
    errors_.push_back(at_line(make_error(std::move(message), std::move(field)), name, line));
  };
  std::ifstream in;
  if (auto s = open_input(path, "a grasps file (JSON Lines)", in); !s) {
    errors_.push_back(s.error());
    return;
  }
  std::vector<std::int64_t> seen_at(targets_.size(), 0);
  simdjson::dom::parser parser;
  LineReader lines(in, limits::kMaxRecordBytes);
  std::string_view text;
  bool overlong = false;
  while (lines.next(text, overlong)) {
    const std::int64_t n = lines.line_number();
    if (overlong) {
      fail(n, "", "line longer than " + std::to_string(limits::kMaxRecordBytes) + " bytes");
      continue;
    }
    if (is_blank_line(text)) continue;
    simdjson::dom::element doc;
    if (auto err = parser.parse(text.data(), text.size()).get(doc)) {
      fail(n, "", describe_json_error(err));
      continue;
    }
    FieldReader r;
    JsonObject o = r.object(doc, "");
    const std::string id = o.string("id");
    const std::string failure = o.string("failure");
    if (r.failed()) {
      fail(n, r.error().field, r.error().message);
      continue;
    }
    if (std::find(kFailures.begin(), kFailures.end(), failure) == kFailures.end()) {
      fail(n, "failure", "unknown failure reason '" + failure + "' (id '" + id + "')");
      continue;
    }
    const auto record = by_id_.find(id_of_, id);
    if (!record && outside_.count(id)) continue;  // a record the selection left out
    if (!record) {
      fail(n, "id", "'" + id + "' is not a record of the dataset");
      continue;
    }
    if (seen_at[*record] != 0) {
      fail(n, "id", "second grasps line for '" + id + "' (first at line " + std::to_string(seen_at[*record]) + ")");
      continue;
    }
    seen_at[*record] = n;
    outcome[*record] = failure == "none" ? GraspOutcome::kGraspable : GraspOutcome::kNotGraspable;
  }
  if (lines.bad()) fail(0, "--grasps", "read error");
}

}  // namespace imdial::eval::internal
