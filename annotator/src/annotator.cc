// The annotator's store: revisions, the record <-> Label Studio result round trip (through the
// converters), validation of every save, and the atomic rewrite of the IM-Dial file.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <system_error>

#include "imdial/converters/labelstudio.h"
#include "imdial/formats/hash.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/formats/json.h"
#include "imdial/formats/json_read.h"
#include "imdial/formats/labelstudio_reference.h"
#include "imdial/formats/media_paths.h"
#include "imdial/formats/quantize.h"
#include "imdial/validators/validate.h"
#include "store.h"

namespace imdial::annotator {

namespace fs = std::filesystem;

std::string revision_of(const Record& record) { return sha256_hex(format_imdial_record(record)).substr(0, 16); }

namespace {

// Percent-encodes one path segment for a URL (unreserved characters kept).
std::string url_segment(const std::string& s) {
  std::string out;
  for (unsigned char c : s) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~') {
      out += static_cast<char>(c);
    } else {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", c);
      out += buf;
    }
  }
  return out;
}

// The LSF annotation result of a record (the converters' task prediction) and what the schema
// could not hold.
struct TaskResult {
  std::string result;  // a JSON array
  std::vector<std::string> warnings;
};

Result<TaskResult> result_of(const Record& record) {
  converters::TasksOptions to;
  to.image_url = "/img/";
  TaskResult out;
  auto text = converters::labelstudio_tasks_json({record}, to, converters::default_labelstudio_mapping(), out.warnings);
  if (!text) return text.error();
  simdjson::dom::parser parser;
  simdjson::dom::element root;
  if (parser.parse(*text).get(root) != simdjson::SUCCESS) return make_error("the converter's task is not JSON", record.id);
  simdjson::dom::element result;
  if (root.at_pointer("/0/predictions/0/result").get(result) != simdjson::SUCCESS)
    return make_error("the converter's task has no prediction result", record.id);
  out.result = simdjson::minify(result);
  return out;
}

// Boxes: a coordinate within 1e-6 px of the original region's (the percent round trip adds
// noise such as 130.00000000000003) keeps the original value exactly; a moved one is rounded to
// whole pixels, like the rest of IM-Dial.
void settle_boxes(Record& edited, const Record& original) {
  for (std::size_t i = 0; i < edited.regions.size(); ++i) {
    Box& b = edited.regions[i].box;
    const Box* o = i < original.regions.size() ? &original.regions[i].box : nullptr;
    auto settle = [](double& v, const double* ov) {
      if (ov && std::abs(v - *ov) < 1e-6) v = *ov;
      else v = std::round(v);
    };
    settle(b.x1, o ? &o->x1 : nullptr);
    settle(b.y1, o ? &o->y1 : nullptr);
    settle(b.x2, o ? &o->x2 : nullptr);
    settle(b.y2, o ? &o->y2 : nullptr);
  }
}

// FIELD: MESSAGE without the location, folded to one line as Error::str() folds it (messages
// quote the result's own text, which may hold line breaks).
std::string one_line(const Error& e) {
  Error bare = e;
  bare.file.clear();
  bare.line = 0;
  bare.offset = -1;
  return bare.str();
}

// An LSF result (JSON array text) back to a record, keeping what the schema does not carry
// (id, split, image, cloud, provenance, quantisation settings) from `original`.
Result<Record> record_from_result(const Record& original, std::size_t index, std::string_view result) {
  JsonWriter w;
  w.begin_array().begin_object();
  w.key("id").value(static_cast<std::int64_t>(index + 1));
  const auto& m = converters::default_labelstudio_mapping();
  w.key("data").begin_object();
  w.key(m.image_key).value("/img/" + original.image.file);
  w.key(m.record_id_key).value(original.id);
  w.key(m.split_key).value(to_string(original.split));
  w.end_object();
  w.key("annotations").begin_array().begin_object().key("id").value(1).key("result").raw(result).end_object().end_array();
  w.end_object().end_array();
  converters::IngestOptions opt;
  opt.input = "save";
  opt.split = original.split;
  opt.keep_boxes_as_drawn = true;
  converters::IngestReport rep = converters::ingest_labelstudio_text(w.str(), "save", opt);
  if (!rep.errors.empty()) return make_error(one_line(rep.errors.front()), "result");
  if (rep.dataset.size() != 1) {
    std::string why = rep.skipped.empty() ? "no dialogue in the result" : rep.skipped.front().reason;
    return make_error(why, "result");
  }
  Record rec = std::move(rep.dataset.front());
  if (original.image.width > 0 && (rec.image.width != original.image.width || rec.image.height != original.image.height))
    return make_error("the boxes are drawn on a " + std::to_string(rec.image.width) + "x" +
                          std::to_string(rec.image.height) + " image, the record's is " +
                          std::to_string(original.image.width) + "x" + std::to_string(original.image.height),
                      "result.original_width");
  rec.id = original.id;
  rec.split = original.split;
  rec.image = original.image;
  rec.cloud = original.cloud;
  rec.source = original.source;
  settle_boxes(rec, original);
  rec.quant = original.quant;
  if (original.quant) {
    auto mode = parse_quant_mode(original.quant->mode);
    if (!mode) return mode.error();
    add_quantized_view(rec, Quantizer{original.quant->bins, *mode});
  }
  if (auto s = check_record_references(rec); !s) return s.error();
  return rec;
}

struct FileStamp {
  fs::file_time_type mtime;
  std::uintmax_t size = 0;
  friend bool operator==(const FileStamp&, const FileStamp&) = default;
};

FileStamp stamp_of(const fs::path& p) {
  std::error_code ec;
  FileStamp s;
  s.mtime = fs::last_write_time(p, ec);
  s.size = fs::file_size(p, ec);
  return s;
}

void write_finding(JsonWriter& w, const validators::Finding& f) {
  w.begin_object();
  w.key("rule").value(f.rule->id);
  w.key("severity").value(validators::to_string(f.severity()));
  w.key("field").value(f.field);
  w.key("message").value(f.message);
  w.key("hint").value(f.rule->hint);
  w.end_object();
}

Reply error_reply(int status, const std::string& message) {
  JsonWriter w;
  w.begin_object().key("error").value(message).end_object();
  return {status, w.take()};
}

}  // namespace

struct Store::State {
  fs::path dataset;
  fs::path images_root;
  MediaRoots roots;  // --image-root: where the records' image paths resolve
  validators::Lexicon lexicon;
  validators::ValidateOptions vopt;
  validators::RuleSelection selection;
  mutable std::mutex mu;
  std::vector<Record> records;
  std::vector<std::string> revisions;
  std::vector<std::vector<validators::Finding>> findings;  // per record
  std::vector<std::string> not_editable;                   // "" = editable
  std::vector<std::string> urls;                           // image URL, "" when outside --images
  FileStamp stamp;
  std::size_t saves = 0;

  // The editability of record i: its image is served and it survives record -> result -> record.
  void check_editable(std::size_t i) {
    const Record& r = records[i];
    std::string why;
    if (auto found = check_image_file(dataset, r, roots); !found) {
      urls[i].clear();
      not_editable[i] = found.error().message;
      return;
    }
    fs::path image = image_path(dataset, r.image.file, roots);
    std::error_code ec;
    fs::path c = fs::weakly_canonical(image, ec);
    fs::path rel = ec ? fs::path() : c.lexically_relative(images_root);
    if (rel.empty() || *rel.begin() == "..") {
      urls[i].clear();
      not_editable[i] = "the image '" + r.image.file + "' is not inside --images";
      return;
    }
    std::string url = "/img";
    for (const auto& part : rel) url += "/" + url_segment(part.string());
    urls[i] = url;
    auto res = result_of(r);
    if (!res) {
      not_editable[i] = "the labeling config cannot hold this dialogue: " + one_line(res.error());
      return;
    }
    if (!res->warnings.empty()) {
      not_editable[i] = "the labeling config cannot hold this dialogue without loss: " + res->warnings.front();
      return;
    }
    auto back = record_from_result(r, i, res->result);
    if (!back) {
      not_editable[i] = "the dialogue does not come back from Label Studio: " + one_line(back.error());
      return;
    }
    if (!(*back == r)) {
      not_editable[i] = "the dialogue does not come back from Label Studio unchanged (" + format_imdial_record(*back) + ")";
      return;
    }
    not_editable[i].clear();
  }

  // Every finding of the whole file (cross-record rules included), by record.
  void revalidate() {
    validators::Dataset d;
    d.files = {dataset};
    d.records = records;
    for (std::size_t i = 0; i < records.size(); ++i) d.where.push_back({0, static_cast<std::int64_t>(i + 1)});
    auto rep = validators::validate_dataset(d, lexicon, vopt, selection);
    findings.assign(records.size(), {});
    for (auto& f : rep.findings) {
      const std::int64_t i = f.line - 1;
      if (i >= 0 && i < static_cast<std::int64_t>(records.size())) findings[static_cast<std::size_t>(i)].push_back(std::move(f));
    }
  }

  // Record-level findings of one record alone (the rules a save can fix).
  std::vector<validators::Finding> validate_one(const Record& r, std::size_t index) const {
    validators::Dataset d;
    d.files = {dataset};
    d.records = {r};
    d.where = {{0, static_cast<std::int64_t>(index + 1)}};
    return validators::validate_dataset(d, lexicon, vopt, selection).findings;
  }
};

Store::Store() : s_(std::make_unique<State>()) {}
Store::~Store() = default;

Result<std::unique_ptr<Store>> Store::open(const fs::path& dataset, const fs::path& images_dir, const fs::path& data_dir,
                                           const MediaRoots& roots) {
  std::unique_ptr<Store> store(new Store());
  State& s = *store->s_;
  s.dataset = dataset;
  s.roots = roots;
  std::error_code ec;
  s.images_root = fs::canonical(images_dir, ec);
  if (ec || !fs::is_directory(s.images_root)) {
    Error e = make_error("not a folder", "--images");
    e.file = images_dir.string();
    return e;
  }
  LoadedDataset loaded = read_imdial_file(dataset);
  // Saving rewrites the whole file, so a line that does not parse would be lost: refuse.
  if (!loaded.ok()) return loaded.errors.front();
  // A dataset ingested with --no-images holds Label Studio references: without --image-root none of
  // its images can be shown, so say so at the start, as export does, not record by record.
  for (std::size_t i = 0; i < loaded.records.size(); ++i)
    if (is_labelstudio_reference(loaded.records[i].image.file))
      if (auto found = check_image_file(dataset, loaded.records[i], roots); !found)
        return at_line(found.error(), dataset.string(), loaded.lines[i]);
  auto lex = validators::load_lexicon(data_dir);
  if (!lex) return lex.error();
  s.lexicon = std::move(*lex);
  auto sel = validators::select_rules({});
  if (!sel) return sel.error();
  s.selection = std::move(*sel);
  s.records = std::move(loaded.records);
  const std::size_t n = s.records.size();
  s.revisions.resize(n);
  s.not_editable.resize(n);
  s.urls.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.revisions[i] = revision_of(s.records[i]);
    s.check_editable(i);
  }
  s.revalidate();
  s.stamp = stamp_of(dataset);
  return store;
}

std::size_t Store::size() const {
  std::lock_guard lock(s_->mu);
  return s_->records.size();
}

std::size_t Store::saves() const {
  std::lock_guard lock(s_->mu);
  return s_->saves;
}

const fs::path& Store::images_root() const { return s_->images_root; }

Reply Store::list() const {
  std::lock_guard lock(s_->mu);
  const State& s = *s_;
  JsonWriter w;
  w.begin_object();
  w.key("file").value(s.dataset.filename().string());
  w.key("records").begin_array();
  for (std::size_t i = 0; i < s.records.size(); ++i) {
    std::int64_t errors = 0, warnings = 0;
    for (const auto& f : s.findings[i]) (f.severity() == validators::Severity::kError ? errors : warnings)++;
    w.begin_object();
    w.key("index").value(static_cast<std::int64_t>(i));
    w.key("id").value(s.records[i].id);
    w.key("revision").value(s.revisions[i]);
    w.key("errors").value(errors).key("warnings").value(warnings);
    w.key("editable").value(s.not_editable[i].empty());
    w.end_object();
  }
  w.end_array();
  w.end_object();
  return {200, w.take()};
}

Reply Store::get(std::size_t index) const {
  std::lock_guard lock(s_->mu);
  const State& s = *s_;
  if (index >= s.records.size()) return error_reply(404, "no record " + std::to_string(index));
  const Record& r = s.records[index];
  auto res = result_of(r);
  JsonWriter w;
  w.begin_object();
  w.key("index").value(static_cast<std::int64_t>(index));
  w.key("id").value(r.id);
  w.key("revision").value(s.revisions[index]);
  w.key("editable").value(s.not_editable[index].empty());
  w.key("reason").value(s.not_editable[index]);
  w.key("image").value(s.urls[index]);
  // The task LSF opens: the dialogue as the one annotation, so "Update" saves it.
  w.key("task").begin_object();
  w.key("id").value(static_cast<std::int64_t>(index + 1));
  w.key("data").begin_object().key("image").value(s.urls[index]).end_object();
  w.key("annotations").begin_array().begin_object();
  w.key("id").value("imdial-" + std::to_string(index));
  w.key("result").raw(res ? res->result : "[]");
  w.end_object().end_array();
  w.end_object();
  w.key("findings").begin_array();
  for (const auto& f : s.findings[index]) write_finding(w, f);
  w.end_array();
  w.key("record").raw(format_imdial_record(r));
  w.end_object();
  return {200, w.take()};
}

Reply Store::save(std::size_t index, std::string_view body) {
  // Parse outside the lock.
  simdjson::dom::parser parser;
  simdjson::dom::element root;
  if (auto err = parser.parse(body.data(), body.size()).get(root); err)
    return error_reply(400, "the body is not JSON: " + describe_json_error(err));
  std::string_view base;
  simdjson::dom::array result;
  if (root.at_key("revision").get(base) != simdjson::SUCCESS)
    return error_reply(400, "revision: missing or not a string");
  if (root.at_key("result").get(result) != simdjson::SUCCESS) return error_reply(400, "result: missing or not an array");
  const std::string result_text = simdjson::minify(result);

  std::lock_guard lock(s_->mu);
  State& s = *s_;
  if (index >= s.records.size()) return error_reply(404, "no record " + std::to_string(index));
  auto conflict = [&](const std::string& message) {
    JsonWriter w;
    w.begin_object().key("error").value(message).key("revision").value(s.revisions[index]).end_object();
    return Reply{409, w.take()};
  };
  if (base != s.revisions[index])
    return conflict("record '" + s.records[index].id + "' was saved by someone else since you opened it (your revision " +
                    std::string(base) + ", now " + s.revisions[index] + "); reload it");
  if (!s.not_editable[index].empty()) return error_reply(422, "read-only: " + s.not_editable[index]);
  auto edited = record_from_result(s.records[index], index, result_text);
  if (!edited) return error_reply(422, one_line(edited.error()));
  auto reply_ok = [&](bool unchanged) {
    JsonWriter w;
    w.begin_object();
    w.key("revision").value(s.revisions[index]);
    w.key("unchanged").value(unchanged);
    w.key("findings").begin_array();
    for (const auto& f : s.findings[index]) write_finding(w, f);
    w.end_array();
    w.end_object();
    return Reply{200, w.take()};
  };
  if (*edited == s.records[index]) return reply_ok(true);
  auto found = s.validate_one(*edited, index);
  const bool invalid = std::any_of(found.begin(), found.end(),
                                   [](const validators::Finding& f) { return f.severity() == validators::Severity::kError; });
  if (invalid) {
    JsonWriter w;
    w.begin_object();
    std::string first;
    for (const auto& f : found)
      if (f.severity() == validators::Severity::kError) {
        first = std::string(f.rule->id) + ": " + (f.field.empty() ? "" : f.field + ": ") + f.message;
        break;
      }
    w.key("error").value("not saved, the validators refuse it: " + first);
    w.key("findings").begin_array();
    for (const auto& f : found) write_finding(w, f);
    w.end_array();
    w.end_object();
    return {422, w.take()};
  }
  if (stamp_of(s.dataset) != s.stamp)
    return conflict("'" + s.dataset.string() + "' changed on disk since the annotator loaded it; restart the annotator");
  std::vector<Record> next = s.records;
  next[index] = *edited;
  if (auto st = write_imdial_file(s.dataset, next); !st) return error_reply(500, st.error().str());
  s.records = std::move(next);
  s.stamp = stamp_of(s.dataset);
  s.revisions[index] = revision_of(s.records[index]);
  s.check_editable(index);
  s.revalidate();
  ++s.saves;
  return reply_ok(false);
}

}  // namespace imdial::annotator
