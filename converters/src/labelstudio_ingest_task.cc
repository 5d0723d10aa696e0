// One task of an ingest (labelstudio_ingest_task.h): the policy on annotations, then assembly.
#include "labelstudio_ingest_task.h"

#include <algorithm>

#include "imdial/formats/imdial_io.h"

namespace imdial::converters::ls {
namespace {

using simdjson::dom::element;

// Which of a task's usable annotations become dialogues (--annotations).
Status choose(AnnotationChoice choice, const std::vector<const ExportAnnotation*>& all,
              std::vector<const ExportAnnotation*>& chosen) {
  auto ids = [&](const std::vector<const ExportAnnotation*>& v) {
    std::string s;
    for (const auto* a : v) s += (s.empty() ? "" : ", ") + a->meta.id;
    return s;
  };
  if (all.size() == 1 || choice == AnnotationChoice::kEach) {
    chosen = all;
    return {};
  }
  switch (choice) {
    case AnnotationChoice::kSingle:
      return make_error(std::to_string(all.size()) + " usable annotations (" + ids(all) +
                            "); choose with --annotations latest, ground-truth or each",
                        "annotations");
    case AnnotationChoice::kLatest: {
      auto key = [](const ExportAnnotation* a) { return a->updated_at.empty() ? a->created_at : a->updated_at; };
      for (const auto* a : all)
        if (key(a).empty())
          return make_error("annotation " + a->meta.id + " has no updated_at or created_at; --annotations latest cannot order it",
                            "annotations");
      auto best = *std::max_element(all.begin(), all.end(), [&](auto* a, auto* b) { return key(a) < key(b); });
      std::vector<const ExportAnnotation*> tied;
      for (const auto* a : all)
        if (key(a) == key(best)) tied.push_back(a);
      if (tied.size() > 1)
        return make_error("annotations " + ids(tied) + " are equally latest (" + std::string(key(best)) +
                              "); choose with --annotations ground-truth or each",
                          "annotations");
      chosen = {best};
      return {};
    }
    case AnnotationChoice::kGroundTruth: {
      std::vector<const ExportAnnotation*> gt;
      for (const auto* a : all)
        if (a->ground_truth) gt.push_back(a);
      if (gt.size() != 1)
        return make_error(std::to_string(gt.size()) + " of " + std::to_string(all.size()) + " usable annotations (" +
                              ids(all) + ") are marked ground_truth; --annotations ground-truth needs exactly one",
                          "annotations");
      chosen = gt;
      return {};
    }
    case AnnotationChoice::kEach: break;
  }
  chosen = all;
  return {};
}

Error located(const ExportTask& task, const std::string& file, std::string field, std::string message) {
  return at_offset(make_error(std::move(message), std::move(field)), file, static_cast<std::int64_t>(task.offset));
}

void add_warning(IngestReport& rep, Warning&& w) {
  ++rep.warnings[w.kind];
  if (rep.warning_details.size() < 100) rep.warning_details.push_back(std::move(w.detail) + ": " + w.kind);
}

}  // namespace

TaskIngester::TaskIngester(const IngestOptions& options, const LabelStudioMapping& mapping, std::string file,
                           ImageFactsCache& images)
    : opt_(options),
      map_(mapping),
      file_(file),
      reader_(std::move(file), &mapping, options.ignore_unknown),
      files_(options, mapping, images) {}

bool TaskIngester::ingest(element root, const TaskText& text, BatchResult& out) {
  IngestReport& rep = out.part;
  ++rep.tasks;
  ExportTask task;
  if (auto s = reader_.task(root, text, task); !s) {
    rep.errors.push_back(s.error());
    return more(out);
  }
  if (!task.id) {
    rep.errors.push_back(located(task, file_, "task " + std::to_string(text.index) + ".id",
                                 "missing, or neither an integer nor a string"));
    return more(out);
  }
  const std::string where = "task " + *task.id;
  if (task.json_min) {
    // One flat record per annotation, which is its own task data.
    rep.json_min = true;
    const ExportAnnotation ann = reader_.json_min_annotation(task);
    const std::string awhere = where + (ann.meta.id.empty() ? "" : ": annotation " + ann.meta.id);
    dialogue(task, ann, false, awhere, out);
    return more(out);
  }
  if (!task.data_is_object) {
    rep.errors.push_back(located(task, file_, where + ".data", "missing or not an object"));
    return more(out);
  }
  return json_task(task, where, out);
}

bool TaskIngester::json_task(const ExportTask& task, const std::string& where, BatchResult& out) {
  IngestReport& rep = out.part;
  ExportAnnotations& anns = annotations_;
  anns.list.clear();
  anns.ignored_predictions = anns.listed_predictions = anns.drafts = 0;
  anns.error.reset();
  reader_.annotations(task, where, opt_.use_predictions, anns);
  rep.ignored_predictions += anns.ignored_predictions;
  std::vector<const ExportAnnotation*> usable;
  std::size_t cancelled = 0, empty = 0;
  for (const ExportAnnotation& a : anns.list) {
    if (a.was_cancelled) {
      ++cancelled;
      rep.skipped.push_back({*task.id, a.meta.id, "", "cancelled annotation (was_cancelled)"});
      continue;
    }
    if (a.empty()) {
      if (!a.meta.prediction) ++empty;
      rep.skipped.push_back(
          {*task.id, a.meta.id, "", a.meta.prediction ? "empty prediction (no results)" : "empty annotation (no results)"});
      continue;
    }
    usable.push_back(&a);
  }
  if (anns.error) {
    rep.errors.push_back(std::move(*anns.error));
    return more(out);
  }
  rep.ignored_drafts += anns.drafts;
  if (usable.empty()) {
    std::string why = "no usable annotation";
    if (cancelled || empty)
      why += " (" + std::to_string(cancelled) + " cancelled, " + std::to_string(empty) + " empty)";
    else if (!opt_.use_predictions && anns.listed_predictions > 0)
      why += " (only predictions; see --use-predictions)";
    rep.skipped.push_back({*task.id, "", "", why});
    return true;
  }
  std::vector<const ExportAnnotation*> chosen;
  if (auto s = choose(opt_.annotations, usable, chosen); !s) {
    rep.errors.push_back(located(task, file_, where + ": " + s.error().field, s.error().message));
    return more(out);
  }
  for (const ExportAnnotation* a : chosen) {
    const std::string awhere = where + ": " + (a->meta.prediction ? "prediction " : "annotation ") + a->meta.id;
    if (!dialogue(task, *a, chosen.size() > 1, awhere, out) || !more(out)) return more(out);
  }
  return more(out);
}

bool TaskIngester::dialogue(const ExportTask& task, const ExportAnnotation& annotation, bool several,
                            const std::string& where, BatchResult& out) {
  IngestReport& rep = out.part;
  items_.clear();
  ReadFindings found;
  const bool ok = reader_.items(task, annotation, where, opt_.max_errors - rep.errors.size(), items_, found);
  std::move(found.errors.begin(), found.errors.end(), std::back_inserter(rep.errors));
  std::move(found.skipped.begin(), found.skipped.end(), std::back_inserter(rep.skipped));
  for (Warning& w : found.warnings) add_warning(rep, std::move(w));
  if (!ok) return false;
  std::shared_ptr<const ImageFactsCache::Image> image;
  AssembledDialogue d = assemble(task, annotation, several, where, image);
  emit(std::move(d), task, annotation.meta.id, where, std::move(image), out);
  return true;
}

// The task data and files assembly needs, then assembly; waits for the image's decode only
// when the export gives no size.
AssembledDialogue TaskIngester::assemble(const ExportTask& task, const ExportAnnotation& annotation, bool several,
                                         const std::string& where, std::shared_ptr<const ImageFactsCache::Image>& image) {
  auto failed = [](Error e) {
    AssembledDialogue d;
    d.error = std::move(e);
    return d;
  };
  // Image first: its size turns percent into pixels.
  std::string_view ref;
  if (task.data.at_key(map_.image_key).get(ref) != simdjson::SUCCESS || ref.empty())
    return failed(make_error("missing or not a string (the image reference)", where + ": data." + map_.image_key));
  const std::string reference(ref);
  ImageFacts facts;
  std::string local_name;
  const TaskFiles::ResolvedImage* resolved = nullptr;
  if (!opt_.images_dir.empty()) {
    auto img = files_.image(reference, where);
    if (!img) return failed(img.error());
    resolved = *img;
    image = (*img)->image;
    facts.file = (*img)->file;
    facts.sha256 = image->sha256;
    facts.opened = true;
  } else {
    local_name = opt_.no_images ? reference : image_local_name(reference);
    facts.file = local_name;
  }
  DialogueContext context;
  std::string cloud_missing;
  if (!map_.cloud_key.empty()) {
    auto cloud = files_.cloud(task.data, reference, resolved, where);
    if (!cloud) return failed(cloud.error());
    if (!cloud->missing.empty()) {
      if (opt_.require_clouds) return failed(make_error(cloud->missing + "; give its folder with --clouds", where + ": data." + map_.cloud_key));
      cloud_missing = std::move(cloud->missing);
    }
    context.cloud = std::move(cloud->cloud);
  }
  context.task_id = *task.id;
  std::int64_t number = 0;
  if (task.id_element.get(number) == simdjson::SUCCESS) context.task_number = number;
  context.annotation = &annotation.meta;
  context.several = several;
  context.where = where;
  std::string_view s;
  if (!map_.record_id_key.empty() && task.data.at_key(map_.record_id_key).get(s) == simdjson::SUCCESS) context.record_id = s;
  if (!map_.split_key.empty() && task.data.at_key(map_.split_key).get(s) == simdjson::SUCCESS) context.split = s;
  AssembledDialogue d = assemble_dialogue(items_, map_, facts, context, opt_);
  if (d.needs_decoded_size) {
    const Result<Size>& size = image->size.get();
    if (!size) return failed(size.error());
    facts.decoded = *size;
    d = assemble_dialogue(items_, map_, facts, context, opt_);
  }
  if (!cloud_missing.empty() && d.record)
    d.warnings.push_back({std::string(kCloudNotFound), where + ": " + cloud_missing});
  return d;
}

void TaskIngester::emit(AssembledDialogue&& d, const ExportTask& task, const std::string& annotation,
                        const std::string& where, std::shared_ptr<const ImageFactsCache::Image> image, BatchResult& out) {
  IngestReport& rep = out.part;
  for (Warning& w : d.warnings) add_warning(rep, std::move(w));
  std::move(d.skipped.begin(), d.skipped.end(), std::back_inserter(rep.skipped));
  if (d.error) {
    Error& e = *d.error;
    if (e.file.empty()) e.file = file_;
    if (e.offset < 0) e.offset = static_cast<std::int64_t>(task.offset);
    rep.errors.push_back(std::move(e));
    return;
  }
  if (!d.skip.empty()) {
    rep.skipped.push_back({*task.id, annotation, "", std::move(d.skip)});
    return;
  }
  if (opt_.categories)
    for (Region& g : d.record->regions) {
      if (g.category.empty()) continue;
      if (auto c = opt_.categories->canonical(g.category)) g.category = std::move(*c);
      else add_warning(rep, {"category '" + g.category + "' is not in " + opt_.categories->file() + ": kept as written", where});
    }
  Emitted e;
  e.id = d.record->id;
  e.line_begin = out.lines.size();
  append_imdial_record(out.lines, *d.record);
  out.lines += '\n';
  e.line_size = out.lines.size() - e.line_begin;
  e.errors_before = rep.errors.size();
  e.offset = task.offset;
  e.where = where;
  if (d.check_size) e.check = ImageCheck{std::move(image), *d.check_size, d.record->image.file};
  if (opt_.keep_records) e.record = std::move(d.record);
  out.emitted.push_back(std::move(e));
}

}  // namespace imdial::converters::ls
