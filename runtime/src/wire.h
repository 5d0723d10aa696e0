// JSON of module calls and results, shared by the process protocol, the server and recordings.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "imdial/formats/json.h"
#include "imdial/formats/json_read.h"
#include "imdial/runtime/modules.h"

namespace imdial::runtime::wire {

void write_dialogue(JsonWriter& w, const Dialogue& d);
void write_calls(JsonWriter& w, const std::vector<ModuleCall>& calls);
// Members "record", "image", "width", "height", "regions" of the open object.
void write_scene_members(JsonWriter& w, const Scene& scene);
void write_results(JsonWriter& w, const std::vector<ModuleResult>& results, const std::vector<ModuleCall>& calls);

std::vector<ModuleCall> read_calls(FieldReader& r, simdjson::dom::element e, const std::string& path);
Scene read_scene(FieldReader& r, JsonObject& o);
// With `sum_scores`, each result with scores must carry "lengths" and scores are divided by them.
std::vector<ModuleResult> read_results(FieldReader& r, simdjson::dom::element e, const std::vector<ModuleCall>& calls,
                                       const std::string& path, bool sum_scores);

// A number JSON cannot carry in `text`, a line that does not parse: NaN, Infinity, -Infinity
// (as Python's json.dumps writes them), nan and inf (as printf does), or a literal beyond a double
// (1e999). `token` is the first such, as written; `path` is where it stands ("results[0].scores[1]")
// when the line parses with those tokens taken out, else empty.
struct NonFinite {
  std::string token;
  std::string path;
};
std::optional<NonFinite> find_non_finite(std::string_view text);

}  // namespace imdial::runtime::wire
