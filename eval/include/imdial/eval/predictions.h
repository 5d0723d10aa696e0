// Predictions (and runtime traces): JSON Lines, one dialogue per line, documented in
// eval/PREDICTIONS.md. Reading reports every bad line as FILE:LINE: field: message and keeps the
// good ones; writing is canonical (the runtime writes its traces through format_prediction).
#pragma once

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "imdial/formats/box.h"
#include "imdial/formats/error.h"

namespace imdial::eval {

struct PredictedRound {
  std::optional<Box> box;       // the prediction after this interaction; nullopt = none
  std::vector<Box> candidates;  // the accumulated candidate set after this interaction
  std::string question;         // optional, for the viz caption
  std::string answer;
  friend bool operator==(const PredictedRound&, const PredictedRound&) = default;
};

struct Prediction {
  std::string id;
  std::string method;           // empty = not given in the line
  std::optional<Box> box;       // the final prediction; nullopt = no prediction (a miss)
  std::vector<PredictedRound> rounds;
  std::string settings_json;    // the "settings" object verbatim (minified), or empty
  // Where it came from, for messages.
  std::string file;
  std::int64_t line = 0;
  friend bool operator==(const Prediction&, const Prediction&) = default;
};

// One line (without '\n') to a Prediction; `file` and `line` locate errors and are stored.
Result<Prediction> parse_prediction(std::string_view line, std::string_view file = {}, std::int64_t line_number = 0);

// One line as the readers take it (`overlong`: longer than the line limit, from LineReader):
// nullopt for a blank line, else the prediction or the line's error.
std::optional<Result<Prediction>> parse_prediction_line(std::string_view line, bool overlong,
                                                        std::string_view file, std::int64_t line_number);

// The canonical one-line JSON (no trailing '\n'); parse_prediction(format_prediction(p)) == p
// apart from file/line. `extra_json`, when not empty, is the text of further members
// ("\"scores\":[...]") appended inside the object, for traces.
std::string format_prediction(const Prediction& prediction, std::string_view extra_json = {});

struct LoadedPredictions {
  std::vector<Prediction> predictions;
  std::vector<Error> errors;  // one per bad line
};

// Every line of the stream or file; blank lines are skipped. `default_method` fills `method`
// when a line has none.
LoadedPredictions read_predictions(std::istream& in, std::string_view name, std::string_view default_method = {});
LoadedPredictions read_predictions_file(const std::filesystem::path& path, std::string_view default_method = {});

// "runs/prograsp.pred.jsonl" -> "prograsp": the file name up to its first '.'.
std::string method_from_path(const std::filesystem::path& path);

}  // namespace imdial::eval
