#include "imdial/formats/imdial_io.h"
#include "imdial/formats/imdial_reader.h"

#include <cmath>
#include <fstream>
#include <istream>
#include <ostream>

#include "imdial/formats/atomic_file.h"
#include "imdial/formats/json.h"
#include "imdial/formats/json_read.h"
#include "imdial/formats/limits.h"
#include "imdial/formats/quantize.h"

namespace imdial {
namespace {

bool is_lower_hex_sha256(std::string_view s) {
  if (s.size() != 64) return false;
  for (char c : s) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

ImageRef read_image(FieldReader& r, JsonObject o) {
  ImageRef img;
  img.file = o.string("file");
  img.width = static_cast<int>(o.integer("width"));
  img.height = static_cast<int>(o.integer("height"));
  if (auto sha = o.opt_string("sha256")) {
    if (!is_lower_hex_sha256(*sha) && o.valid()) r.fail(o.path_of("sha256"), "expected 64 lower-case hex digits");
    img.sha256 = *sha;
  }
  o.no_other_keys();
  if (!o.valid()) return img;
  if (img.file.empty()) r.fail(o.path_of("file"), "empty file name");
  else if (img.width <= 0) r.fail(o.path_of("width"), "must be positive, got " + std::to_string(img.width));
  else if (img.height <= 0) r.fail(o.path_of("height"), "must be positive, got " + std::to_string(img.height));
  return img;
}

CloudRef read_cloud(FieldReader& r, JsonObject o) {
  CloudRef c;
  c.file = o.string("file");
  std::string format = o.string("format");
  if (o.valid()) {
    auto f = parse_cloud_format(format);
    if (!f) r.fail(o.path_of("format"), f.error().message);
    else c.format = *f;
  }
  if (auto e = o.get("intrinsics")) {
    JsonObject in = r.object(*e, o.path_of("intrinsics"));
    c.intrinsics = read_intrinsics(in);
  }
  c.depth_scale = o.opt_number("depth_scale");
  o.no_other_keys();
  if (!o.valid()) return c;
  if (c.file.empty()) r.fail(o.path_of("file"), "empty file name");
  else if (c.depth_scale && *c.depth_scale <= 0) r.fail(o.path_of("depth_scale"), "must be positive");
  else if (c.format == CloudFormat::kDepth16Png && !c.intrinsics)
    r.fail(o.path_of("intrinsics"), "missing (required for depth16-png)");
  else if (c.format == CloudFormat::kDepth16Png && !c.depth_scale)
    r.fail(o.path_of("depth_scale"), "missing (required for depth16-png)");
  return c;
}

void read_regions(FieldReader& r, JsonArray a, std::vector<Region>& out) {
  out.reserve(a.size());
  a.for_each_object([&](JsonObject& o) {
    Region region;
    region.box = o.box("box");
    if (auto cat = o.opt_string("category")) region.category = *cat;
    if (auto b = o.get("bins")) {
      JsonArray ba = r.array(*b, o.path_of("bins"));
      auto k = ba.indices();
      if (ba.valid() && k.size() != 4) r.fail(ba.path(), "expected 4 bins, got " + std::to_string(k.size()));
      else if (ba.valid()) region.bins = std::array<int, 4>{k[0], k[1], k[2], k[3]};
    }
    o.no_other_keys();
    if (!r.failed()) out.push_back(std::move(region));
  });
}

void read_rounds(FieldReader& r, JsonArray a, std::vector<Round>& out) {
  a.for_each_object([&](JsonObject& o) {
    Round round;
    round.ask = o.index("ask");
    round.question = o.string("question");
    round.answer = o.string("answer");
    round.candidates = o.array("candidates").indices();
    o.no_other_keys();
    if (!r.failed()) out.push_back(std::move(round));
  });
}

void read_source(FieldReader& r, JsonObject o, Record& rec) {
  if (!o.valid()) return;
  for (auto field : o.raw()) {
    const std::string path = o.path_of(field.key);
    SourceValue v;
    std::string_view s;
    bool b = false;
    std::int64_t i = 0;
    if (field.value.get(s) == simdjson::SUCCESS) v = std::string(s);
    else if (field.value.get(b) == simdjson::SUCCESS) v = b;
    else if (field.value.get(i) == simdjson::SUCCESS) v = i;
    else {
      r.fail(path, std::string("expected a string, an integer or a boolean, got ") +
                       std::string(json_type_name(field.value)));
      return;
    }
    for (const auto& [key, value] : rec.source)  // (a handful of keys)
      if (key == field.key) {
        r.fail(path, "given twice in one object");
        return;
      }
    rec.source.emplace_back(std::string(field.key), std::move(v));
  }
}

// One parser per thread: simdjson parsers are reusable and keep their buffers. Its depth limit
// refuses deeply nested values instead of recursing into them.
simdjson::dom::parser& thread_parser() {
  thread_local simdjson::dom::parser parser = [] {
    simdjson::dom::parser p(limits::kMaxRecordBytes + simdjson::SIMDJSON_PADDING);
    // On failure parse() allocates again and reports the error there.
    [[maybe_unused]] auto err = p.allocate(1 << 16, limits::kMaxJsonDepth);
    return p;
  }();
  return parser;
}

// The size limits that the JSON types alone do not enforce.
Status check_record_limits(const Record& rec) {
  auto text = [](const std::string& s, const std::string& path) -> Status {
    if (s.size() > limits::kMaxTextBytes)
      return make_error("text of " + std::to_string(s.size()) + " bytes, more than the limit of " +
                            std::to_string(limits::kMaxTextBytes),
                        path);
    return {};
  };
  if (auto s = text(rec.id, "id"); !s) return s;
  if (auto s = text(rec.utterance, "utterance"); !s) return s;
  if (rec.regions.size() > limits::kMaxRegions)
    return make_error(std::to_string(rec.regions.size()) + " regions, more than the limit of " +
                          std::to_string(limits::kMaxRegions),
                      "regions");
  if (rec.rounds.size() > limits::kMaxRounds)
    return make_error(std::to_string(rec.rounds.size()) + " rounds, more than the limit of " +
                          std::to_string(limits::kMaxRounds),
                      "rounds");
  for (std::size_t i = 0; i < rec.regions.size(); ++i)
    if (auto s = text(rec.regions[i].category, index_path("regions", i) + ".category"); !s) return s;
  for (std::size_t i = 0; i < rec.rounds.size(); ++i) {
    if (auto s = text(rec.rounds[i].question, index_path("rounds", i) + ".question"); !s) return s;
    if (auto s = text(rec.rounds[i].answer, index_path("rounds", i) + ".answer"); !s) return s;
  }
  if (rec.image.width > limits::kMaxImageSide || rec.image.height > limits::kMaxImageSide)
    return make_error("image of " + std::to_string(rec.image.width) + "x" + std::to_string(rec.image.height) +
                          " pixels, more than the limit of " + std::to_string(limits::kMaxImageSide) + " per side",
                      "image");
  return {};
}

}  // namespace

Result<Split> parse_split(std::string_view text) {
  if (text == "train") return Split::kTrain;
  if (text == "val") return Split::kVal;
  if (text == "test-seen") return Split::kTestSeen;
  if (text == "test-unseen") return Split::kTestUnseen;
  if (text == "test-cluttered") return Split::kTestCluttered;
  if (text == "unassigned") return Split::kUnassigned;
  return make_error("unknown split '" + std::string(text) +
                    "' (expected train, val, test-seen, test-unseen, test-cluttered or unassigned)");
}

std::string_view to_string(Split split) {
  switch (split) {
    case Split::kTrain: return "train";
    case Split::kVal: return "val";
    case Split::kTestSeen: return "test-seen";
    case Split::kTestUnseen: return "test-unseen";
    case Split::kTestCluttered: return "test-cluttered";
    case Split::kUnassigned: return "unassigned";
  }
  return "unassigned";
}

bool is_test_split(Split split) {
  return split == Split::kTestSeen || split == Split::kTestUnseen || split == Split::kTestCluttered;
}

Result<CloudFormat> parse_cloud_format(std::string_view text) {
  if (text == "pcd") return CloudFormat::kPcd;
  if (text == "depth16-png") return CloudFormat::kDepth16Png;
  return make_error("unknown cloud format '" + std::string(text) + "' (expected pcd or depth16-png)");
}

std::string_view to_string(CloudFormat format) {
  return format == CloudFormat::kPcd ? "pcd" : "depth16-png";
}

Status check_record_references(const Record& rec) {
  const int n = static_cast<int>(rec.regions.size());
  auto check = [&](int i, const std::string& path) -> Status {
    if (i >= n)
      return make_error("region index " + std::to_string(i) + " out of range (" + std::to_string(n) +
                            " regions)",
                        path);
    return {};
  };
  for (std::size_t i = 0; i < rec.candidates.size(); ++i)
    if (auto s = check(rec.candidates[i], index_path("candidates", i)); !s) return s;
  for (std::size_t r = 0; r < rec.rounds.size(); ++r) {
    const std::string base = index_path("rounds", r);
    if (auto s = check(rec.rounds[r].ask, base + ".ask"); !s) return s;
    for (std::size_t i = 0; i < rec.rounds[r].candidates.size(); ++i)
      if (auto s = check(rec.rounds[r].candidates[i], index_path(base + ".candidates", i)); !s) return s;
  }
  return check(rec.target, "target");
}

Result<Record> parse_imdial_record(std::string_view line, const ReadOptions& options,
                                   std::string_view file, std::int64_t line_number) {
  simdjson::dom::element doc;
  if (auto err = thread_parser().parse(line.data(), line.size()).get(doc)) {
    std::string message = describe_json_error(err);
    if (auto off = json_error_offset(line)) message += " at column " + std::to_string(*off + 1);
    // An editor's byte-order mark is invisible in the message: name it.
    if (line.substr(0, 3) == "\xEF\xBB\xBF")
      message = "the line starts with a UTF-8 byte-order mark (JSON Lines has none: save the file as UTF-8 without BOM)";
    return at_line(make_error(std::move(message)), file, line_number);
  }
  FieldReader r;
  Record rec;
  JsonObject o = r.object(doc, "");
  {
    auto e = o.get("imdial");
    if (!e && o.valid()) r.fail("imdial", "missing (the IM-Dial version marker, \"imdial\":1)");
    else if (e) {
      auto v = r.integer(*e, "imdial");
      if (!r.failed() && v != kImdialVersion)
        r.fail("imdial", "unsupported IM-Dial version " + std::to_string(v) + " (this build reads " +
                             std::to_string(kImdialVersion) + ")");
    }
  }
  rec.id = o.string("id");
  if (o.valid() && rec.id.empty()) r.fail("id", "empty");
  {
    std::string split = o.string("split");
    if (o.valid()) {
      auto s = parse_split(split);
      if (!s) r.fail("split", s.error().message);
      else rec.split = *s;
    }
  }
  if (auto e = o.get("image"); !e && o.valid()) r.fail("image", "missing");
  else if (e) rec.image = read_image(r, r.object(*e, "image"));
  if (auto e = o.get("cloud")) rec.cloud = read_cloud(r, r.object(*e, "cloud"));
  read_regions(r, o.array("regions"), rec.regions);
  rec.utterance = o.string("utterance");
  rec.candidates = o.array("candidates").indices();
  read_rounds(r, o.array("rounds"), rec.rounds);
  rec.target = o.index("target");
  if (auto e = o.get("quant")) {
    JsonObject q = r.object(*e, "quant");
    QuantInfo info;
    info.bins = static_cast<int>(q.integer("bins"));
    info.mode = q.string("mode");
    q.no_other_keys();
    if (q.valid() && info.bins < 2) r.fail("quant.bins", "must be at least 2");
    else if (q.valid() && !parse_quant_mode(info.mode)) r.fail("quant.mode", parse_quant_mode(info.mode).error().message);
    rec.quant = info;
  }
  if (auto e = o.get("source")) read_source(r, r.object(*e, "source"), rec);
  o.no_other_keys();
  if (!r.failed()) {
    bool any_bins = false;
    for (std::size_t i = 0; i < rec.regions.size(); ++i) {
      const Region& g = rec.regions[i];
      if (g.bins) any_bins = true;
      if (g.bins && rec.quant) {
        for (int k : *g.bins)
          if (k >= rec.quant->bins) {
            r.fail(index_path("regions", i) + ".bins", "bin " + std::to_string(k) + " >= quant.bins");
            break;
          }
      }
    }
    if (!r.failed() && any_bins && !rec.quant) r.fail("quant", "missing (regions carry bins)");
  }
  if (r.failed()) return at_line(r.error(), file, line_number);
  if (auto s = check_record_limits(rec); !s) return at_line(s.error(), file, line_number);
  if (options.check_references) {
    if (auto s = check_record_references(rec); !s) return at_line(s.error(), file, line_number);
  }
  return rec;
}

std::string format_imdial_record(const Record& rec) {
  std::string out;
  append_imdial_record(out, rec);
  return out;
}

void append_imdial_record(std::string& out, const Record& rec) {
  JsonWriter w(std::move(out), JsonWriter::Style::kCompact);
  w.begin_object();
  w.key("imdial").value(kImdialVersion);
  w.key("id").value(rec.id);
  w.key("split").value(to_string(rec.split));
  w.key("image").begin_object();
  w.key("file").value(rec.image.file);
  w.key("width").value(rec.image.width);
  w.key("height").value(rec.image.height);
  if (!rec.image.sha256.empty()) w.key("sha256").value(rec.image.sha256);
  w.end_object();
  if (rec.cloud) {
    const CloudRef& c = *rec.cloud;
    w.key("cloud").begin_object();
    w.key("file").value(c.file);
    w.key("format").value(to_string(c.format));
    if (c.intrinsics) write_intrinsics(w.key("intrinsics"), *c.intrinsics);
    if (c.depth_scale) w.key("depth_scale").value(*c.depth_scale);
    w.end_object();
  }
  w.key("regions").begin_array();
  for (const Region& g : rec.regions) {
    w.begin_object();
    w.key("box").value(g.box);
    if (!g.category.empty()) w.key("category").value(g.category);
    if (g.bins) {
      w.key("bins").begin_array();
      for (int k : *g.bins) w.value(k);
      w.end_array();
    }
    w.end_object();
  }
  w.end_array();
  w.key("utterance").value(rec.utterance);
  w.key("candidates").begin_array();
  for (int i : rec.candidates) w.value(i);
  w.end_array();
  w.key("rounds").begin_array();
  for (const Round& rd : rec.rounds) {
    w.begin_object();
    w.key("ask").value(rd.ask);
    w.key("question").value(rd.question);
    w.key("answer").value(rd.answer);
    w.key("candidates").begin_array();
    for (int i : rd.candidates) w.value(i);
    w.end_array();
    w.end_object();
  }
  w.end_array();
  w.key("target").value(rec.target);
  if (rec.quant) w.key("quant").begin_object().key("bins").value(rec.quant->bins).key("mode").value(rec.quant->mode).end_object();
  if (!rec.source.empty()) {
    w.key("source").begin_object();
    for (const auto& [k, v] : rec.source) {
      w.key(k);
      std::visit([&](const auto& x) { w.value(x); }, v);
    }
    w.end_object();
  }
  w.end_object();
  out = w.take();
}

std::optional<Result<Record>> parse_imdial_line(std::string_view line, bool overlong, const ReadOptions& options,
                                                std::string_view file, std::int64_t line_number) {
  if (overlong)
    return Result<Record>(at_line(
        make_error("record longer than the limit of " + std::to_string(limits::kMaxRecordBytes) + " bytes"), file,
        line_number));
  if (is_blank_line(line)) return std::nullopt;
  return parse_imdial_record(line, options, file, line_number);
}

namespace {

// read_imdial and read_imdial_file: every record kept, the stopping error after the bad lines.
template <class Read>
LoadedDataset read_all(const ReadOptions& options, Read read) {
  LoadedDataset out;
  ImdialReader reader(options);
  const Status s = read(reader, [&](Record&& r, std::int64_t line) {
    out.records.push_back(std::move(r));
    out.lines.push_back(line);
  });
  out.errors = reader.take_errors();
  if (!s) out.errors.push_back(s.error());
  return out;
}

}  // namespace

LoadedDataset read_imdial(std::istream& in, std::string_view name, const ReadOptions& options) {
  return read_all(options, [&](ImdialReader& r, auto consume) { return r.read(in, name, consume); });
}

LoadedDataset read_imdial_file(const std::filesystem::path& path, const ReadOptions& options) {
  return read_all(options, [&](ImdialReader& r, auto consume) { return r.read(path, consume); });
}

void write_imdial(std::ostream& out, const std::vector<Record>& records) {
  for (const Record& r : records) {
    out << format_imdial_record(r) << '\n';
  }
}

Status write_imdial_file(const std::filesystem::path& path, const std::vector<Record>& records) {
  AtomicFile f;
  if (auto s = f.open(path); !s) return s;
  write_imdial(f.stream(), records);
  return f.commit();
}

std::vector<Error> map_imdial_file(const std::filesystem::path& input, const std::filesystem::path& output,
                                   const std::function<Status(Record&)>& fn, std::size_t* count,
                                   const std::function<void(std::size_t done)>& progress) {
  std::vector<Error> errors;
  std::ifstream in;
  if (auto s = ImdialReader::open(input, in); !s) return {s.error()};
  AtomicFile out;
  if (auto s = out.open(output); !s) return {s.error()};
  ImdialReader reader;
  std::size_t n = 0;
  std::string line;
  const Status read = reader.read(in, input.string(), [&](Record&& rec, std::int64_t line_number) {
    if (auto s = fn(rec); !s) {
      errors.push_back(at_line(s.error(), input.string(), line_number));
      return;
    }
    if (errors.empty() && reader.errors().empty()) {
      line.clear();
      append_imdial_record(line, rec);
      line += '\n';
      out.stream() << line;
    }
    ++n;
    if (progress) progress(n);
  });
  std::vector<Error> all = reader.take_errors();
  if (!read) all.push_back(read.error());
  all.insert(all.end(), errors.begin(), errors.end());
  if (count) *count = n;
  if (!all.empty()) return all;
  if (auto s = out.commit(); !s) return {s.error()};
  return {};
}

Status check_intrinsics(const Intrinsics& k) {
  if (!(std::isfinite(k.fx) && std::isfinite(k.fy) && std::isfinite(k.cx) && std::isfinite(k.cy)))
    return make_error("fx, fy, cx and cy must be finite numbers");
  if (!(k.fx > 0 && k.fy > 0)) return make_error("fx and fy must be positive");
  return {};
}

Intrinsics read_intrinsics(JsonObject& o) {
  Intrinsics k;
  k.fx = o.number("fx");
  k.fy = o.number("fy");
  k.cx = o.number("cx");
  k.cy = o.number("cy");
  o.no_other_keys();
  if (o.valid())
    if (auto s = check_intrinsics(k); !s) o.fail(s.error().message);
  return k;
}

void write_intrinsics(JsonWriter& w, const Intrinsics& k) {
  w.begin_object().key("fx").value(k.fx).key("fy").value(k.fy).key("cx").value(k.cx).key("cy").value(k.cy).end_object();
}

std::filesystem::path resolve_relative(const std::filesystem::path& dataset_file, const std::string& referenced) {
  std::filesystem::path p(referenced);
  if (p.is_absolute()) return p;
  return dataset_file.parent_path() / p;
}

}  // namespace imdial
