// Arbitrary bytes as a prograsp_{split}.json file: a list of records or errors, never a crash;
// whatever reads writes back and re-reads to the same records.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "imdial/converters/prograsp_json.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace imdial::converters;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  FormatContext ctx;
  imdial::LoadedDataset d = read_prograsp_json(in, "fuzz.json", ctx);
  if (!d.errors.empty()) return 0;
  std::ostringstream out;
  ConvertStats stats;
  if (!write_prograsp_json(out, d.records, ctx, stats).ok()) std::abort();
  std::istringstream again(out.str());
  imdial::LoadedDataset back = read_prograsp_json(again, "again.json", ctx);
  if (!back.errors.empty() || back.records.size() != d.records.size()) {
    std::fprintf(stderr, "re-read: %s\n%.2000s\n", back.errors.empty() ? "record count" : back.errors.front().str().c_str(),
                 out.str().c_str());
    std::abort();
  }
  for (std::size_t i = 0; i < d.records.size(); ++i) {
    if (back.records[i].utterance != d.records[i].utterance) std::abort();
    if (back.records[i].rounds != d.records[i].rounds) std::abort();
  }
  return 0;
}
