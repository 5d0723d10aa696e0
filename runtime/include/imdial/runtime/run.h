// `imdial run`: a dataset through the runtime, traces out (atomically).
#pragma once

#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>

#include "imdial/formats/error.h"
#include "imdial/runtime/dialogue.h"
#include "imdial/runtime/users.h"

namespace imdial::runtime {

struct RunOptions {
  std::filesystem::path dataset;
  MediaRoots roots;                   // --image-root: where the images resolve
  std::string modules;                // backend SPEC (modules.h)
  std::string user = "oracle";        // oracle | dataset | terminal
  bool oracle_hint = false;
  std::string id;                     // run only this record
  std::filesystem::path output;       // traces (JSON Lines)
  std::filesystem::path record;       // optional: record module trips here
  std::filesystem::path draw;         // optional: image with candidates and r_hat (needs one record)
  double timeout_seconds = 120;
  DialogueOptions dialogue;
  std::istream* terminal_in = nullptr;   // terminal user (default std::cin / std::cout)
  std::ostream* terminal_out = nullptr;
  Status check() const;
};

struct RunSummary {
  std::size_t dialogues = 0;
  std::size_t hits = 0;        // final box hits r* at 0.5 (reference test)
  std::size_t with_target = 0;
  std::size_t trips = 0;
};

Result<RunSummary> run(const RunOptions& options);

// Draws the scene image with the candidates (thin, grey), r^q of each round (blue), r_hat (red)
// and r* when known (green), the dialogue as caption; writes a PNG atomically.
Status draw_trace(const Trace& trace, const Record& record, const std::filesystem::path& image,
                  const std::filesystem::path& output);

}  // namespace imdial::runtime
