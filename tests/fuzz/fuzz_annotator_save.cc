// Arbitrary bytes as the body of the annotator's save request (POST /api/records/N), handed to
// the Store the HTTP handler calls (annotator/src/store.h), no sockets. The Store edits a
// two-record IM-Dial file in a temporary folder: record 0 a plain one-round dialogue, record 1
// one with a quantised view, a cloud and provenance. "@REV@" in the input stands for the
// record's current revision, so that inputs get past the revision check. Every input is saved
// to both records. Invariants:
//  * the reply is 200, 400, 404, 409 or 422 and its body is a JSON object; any other status
//    has an "error" string of one line;
//  * a save that changed the record left a file that re-reads, whose record is the one GET
//    returns with the revision GET names; and saving GET's result back (when the record is
//    still editable) is accepted as unchanged.
// After a changing save the file and the Store are put back, so every input starts the same.
#include <simdjson.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "imdial/formats/imdial_io.h"
#include "imdial/formats/quantize.h"
#include "store.h"

namespace {

namespace fs = std::filesystem;
using namespace imdial;
using namespace imdial::annotator;

Record base_record(int i) {
  Record r;
  r.id = "d" + std::to_string(i);
  r.split = Split::kTrain;
  r.image.file = "images/s" + std::to_string(i) + ".png";
  r.image.width = 640;
  r.image.height = 480;
  r.regions = {{{10, 10, 110, 110}, "cup", {}}, {{200, 200, 300, 320}, "bottle", {}}, {{400, 50, 500, 150}, "banana", {}}};
  r.utterance = "I am thirsty";
  r.candidates = {0, 1, 2};
  r.rounds.push_back(Round{0, "Do you want the cup?", "No, something to drink from a bottle.", {1}});
  r.target = 1;
  return r;
}

struct Setup {
  fs::path dir;
  fs::path dataset;
  std::string original;  // the file's bytes
  std::unique_ptr<Store> store;
  std::vector<std::string> revisions;

  void open() {
    {
      std::ofstream f(dataset, std::ios::binary | std::ios::trunc);
      f << original;
    }
    store.reset();
    auto s = Store::open(dataset, dir / "images", fs::path(IMDIAL_SOURCE_DIR) / "data");
    if (!s) {
      std::fprintf(stderr, "fuzz_annotator_save: %s\n", s.error().str().c_str());
      std::abort();
    }
    store = std::move(*s);
  }
};

Setup* g = nullptr;

void cleanup() {
  if (!g) return;
  g->store.reset();
  std::error_code ec;
  fs::remove_all(g->dir, ec);
}

std::string replace_all(std::string s, std::string_view from, const std::string& to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
  return s;
}

// The reply's body as a JSON object (aborts otherwise).
simdjson::dom::object reply_object(simdjson::dom::parser& parser, const Reply& reply) {
  simdjson::dom::object o;
  if (parser.parse(reply.body).get(o) != simdjson::SUCCESS) std::abort();
  return o;
}

void check_error(simdjson::dom::object o) {
  std::string_view message;
  if (o["error"].get(message) != simdjson::SUCCESS) std::abort();
  if (message.empty() || message.find('\n') != std::string_view::npos) std::abort();
}

// After a save that changed record `index`: the file, GET and a second save agree.
void check_saved(std::size_t index) {
  LoadedDataset on_disk = read_imdial_file(g->dataset);
  if (!on_disk.ok() || on_disk.records.size() != 2) std::abort();
  simdjson::dom::parser parser;
  Reply got = g->store->get(index);
  if (got.status != 200) std::abort();
  simdjson::dom::object o = reply_object(parser, got);
  std::string_view revision;
  bool editable = false;
  simdjson::dom::element record, result;
  if (o["revision"].get(revision) || o["editable"].get(editable) || o["record"].get(record) ||
      o.at_pointer("/task/annotations/0/result").get(result))
    std::abort();
  auto rec = parse_imdial_record(simdjson::minify(record));
  if (!rec || !(*rec == on_disk.records[index]) || revision_of(*rec) != revision) std::abort();
  if (!editable) return;
  const std::string again = "{\"revision\":\"" + std::string(revision) + "\",\"result\":" + simdjson::minify(result) + "}";
  Reply second = g->store->save(index, again);
  if (second.status != 200) std::abort();
  bool unchanged = false;
  if (reply_object(parser, second)["unchanged"].get(unchanged) || !unchanged) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g = new Setup;
  // Under the system's temporary folder ($TMPDIR), as the tests' own TempDir.
  std::string tmpl = (fs::temp_directory_path() / "fuzz_annotator_save.XXXXXX").string();
  if (!::mkdtemp(tmpl.data())) std::abort();
  g->dir = tmpl;
  std::atexit(cleanup);
  fs::create_directories(g->dir / "images");
  for (int i = 0; i < 2; ++i) std::ofstream(g->dir / "images" / ("s" + std::to_string(i) + ".png")) << "\x89PNG fake";
  std::vector<Record> records = {base_record(0), base_record(1)};
  Record& q = records[1];
  q.cloud = CloudRef{"scenes/s1.pcd", CloudFormat::kPcd, std::nullopt, std::nullopt};
  q.source = {{"tool", std::string("fuzz")}, {"task", std::int64_t{7}}, {"reviewed", true}};
  q.quant = QuantInfo{1000, "round"};
  add_quantized_view(q, Quantizer{1000, QuantMode::kRound});
  g->dataset = g->dir / "dialogues.imdial.jsonl";
  for (const Record& r : records) g->original += format_imdial_record(r) + "\n";
  g->open();
  for (const Record& r : records) g->revisions.push_back(revision_of(r));
  // Both records must be editable, or the fuzzer never gets past the read-only check.
  simdjson::dom::parser parser;
  for (std::size_t i = 0; i < records.size(); ++i) {
    bool editable = false;
    if (reply_object(parser, g->store->get(i))["editable"].get(editable) || !editable) {
      std::fprintf(stderr, "fuzz_annotator_save: record %zu is not editable\n", i);
      std::abort();
    }
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string body(reinterpret_cast<const char*>(data), size);
  simdjson::dom::parser parser;
  for (std::size_t index = 0; index < 2; ++index) {
    Reply reply = g->store->save(index, replace_all(body, "@REV@", g->revisions[index]));
    simdjson::dom::object o = reply_object(parser, reply);
    switch (reply.status) {
      case 200: break;
      case 400:
      case 404:
      case 409:
      case 422: check_error(o); continue;
      default: std::abort();
    }
    bool unchanged = false;
    std::string_view revision;
    if (o["unchanged"].get(unchanged) || o["revision"].get(revision)) std::abort();
    if (unchanged) {
      if (revision != g->revisions[index]) std::abort();
      continue;
    }
    check_saved(index);
    g->open();
  }
  return 0;
}
