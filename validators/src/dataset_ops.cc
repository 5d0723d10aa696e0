// imdial merge and imdial filter (dataset_ops.h).
#include "imdial/validators/dataset_ops.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <map>
#include <set>
#include <unordered_map>

#include "imdial/formats/imdial_io.h"
#include "imdial/formats/input_file.h"
#include "imdial/formats/media_paths.h"
#include "imdial/formats/quantize.h"
#include "imdial/formats/text.h"
#include "imdial/validators/dataset.h"
#include "imdial/validators/validate.h"

namespace imdial::validators {
namespace {

// The error findings of `records` as the output file would hold them: nothing is written when
// there is one (as split does).
Result<std::vector<Finding>> output_errors(const std::vector<Record>& records, const std::filesystem::path& output,
                                           const std::filesystem::path& data_dir) {
  ValidateOptions o;
  o.data_dir = data_dir;
  auto report = validate_records(records, output, o);
  if (!report) return report.error();
  std::vector<Finding> errors;
  for (Finding& f : report->findings)
    if (f.severity() == Severity::kError) errors.push_back(std::move(f));
  return errors;
}

std::string number_text(double v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string place(const std::filesystem::path& file, std::int64_t line) { return file.string() + ":" + std::to_string(line); }

}  // namespace

Result<OnDuplicate> parse_on_duplicate(std::string_view t) {
  if (t == "error") return OnDuplicate::kError;
  if (t == "keep-first") return OnDuplicate::kKeepFirst;
  if (t == "keep-last") return OnDuplicate::kKeepLast;
  if (t == "rename") return OnDuplicate::kRename;
  return make_error("unknown policy '" + std::string(t) + "' (error, keep-first, keep-last or rename)", "--on-duplicate");
}

std::string_view to_string(OnDuplicate p) {
  switch (p) {
    case OnDuplicate::kError: return "error";
    case OnDuplicate::kKeepFirst: return "keep-first";
    case OnDuplicate::kKeepLast: return "keep-last";
    case OnDuplicate::kRename: return "rename";
  }
  return "error";
}

Result<MergeOrder> parse_merge_order(std::string_view t) {
  if (t == "inputs") return MergeOrder::kInputs;
  if (t == "id") return MergeOrder::kId;
  return make_error("unknown order '" + std::string(t) + "' (inputs or id)", "--order");
}

std::string_view to_string(MergeOrder o) { return o == MergeOrder::kId ? "id" : "inputs"; }

Status MergeOptions::check() const {
  if (inputs.empty()) return make_error("no dataset files given", "DATASET");
  if (output.empty()) return make_error("no output file given", "-o");
  if (!(conflict_iou > 0 && conflict_iou <= 1)) return make_error("must be in (0, 1]", "--conflict-iou");
  for (const auto& in : inputs)
    if (same_file(in, output))
      return make_error("the output is also an input (" + in.string() + "): write the output elsewhere", "-o");
  return {};
}

Result<MergeReport> merge_datasets(const MergeOptions& o) {
  if (auto s = o.check(); !s) return s.error();
  struct Item {
    Record record;
    std::size_t file = 0;
    std::int64_t line = 0;
    bool dropped = false;
  };
  std::vector<Item> items;
  std::optional<std::pair<QuantInfo, std::string>> quant;  // the first file's settings, where
  for (std::size_t f = 0; f < o.inputs.size(); ++f) {
    LoadedDataset d = read_imdial_file(o.inputs[f]);
    if (!d.ok()) return d.errors.front();
    for (std::size_t i = 0; i < d.records.size(); ++i) {
      Record& r = d.records[i];
      if (r.quant) {
        if (!quant) {
          quant.emplace(*r.quant, place(o.inputs[f], d.lines[i]));
        } else if (!(*r.quant == quant->first) && !o.requantize) {
          return at_line(make_error("quantised with " + std::to_string(r.quant->bins) + " bins (" + r.quant->mode + "), " +
                                        quant->second + " with " + std::to_string(quant->first.bins) + " (" + quant->first.mode +
                                        "): give --requantize to use the first file's settings",
                                    "quant"),
                         o.inputs[f].string(), d.lines[i]);
        }
      }
      rebase_record_paths(r, o.inputs[f], o.output);
      items.push_back({std::move(r), f, d.lines[i], false});
    }
  }
  MergeReport report;
  // Duplicate ids, by the policy.
  std::unordered_map<std::string, std::size_t> first_of;
  std::set<std::string> ids;
  for (const Item& it : items) ids.insert(it.record.id);
  for (std::size_t i = 0; i < items.size(); ++i) {
    Item& it = items[i];
    auto [seen, added] = first_of.emplace(it.record.id, i);
    if (added) continue;
    Item& before = items[seen->second];
    switch (o.on_duplicate) {
      case OnDuplicate::kError:
        return at_line(make_error("record '" + it.record.id + "' is also " + place(o.inputs[before.file], before.line) +
                                      " (--on-duplicate keep-first, keep-last or rename)",
                                  "id"),
                       o.inputs[it.file].string(), it.line);
      case OnDuplicate::kKeepFirst:
        it.dropped = true;
        ++report.dropped;
        break;
      case OnDuplicate::kKeepLast:
        before.dropped = true;
        seen->second = i;
        ++report.dropped;
        break;
      case OnDuplicate::kRename: {
        std::string id;
        for (int n = 2;; ++n)
          if (!ids.count(id = it.record.id + "-" + std::to_string(n))) break;
        ids.insert(id);
        it.record.id = id;
        first_of.emplace(id, i);
        ++report.renamed;
        break;
      }
    }
  }
  std::vector<Item*> order;
  for (Item& it : items)
    if (!it.dropped) order.push_back(&it);
  if (o.order == MergeOrder::kId)  // ids are unique by now: a total order
    std::sort(order.begin(), order.end(), [](const Item* a, const Item* b) { return natural_less(a->record.id, b->record.id); });
  std::vector<Record> out;
  std::vector<const Item*> kept;
  for (Item* p : order) {
    Item& it = *p;
    if (o.requantize && it.record.quant && quant)
      add_quantized_view(it.record, Quantizer{quant->first.bins, parse_quant_mode(quant->first.mode).value()});
    kept.push_back(&it);
    out.push_back(it.record);
  }
  // Conflicts: regions of one category on one image (sha256) that overlap without being the same box.
  std::map<std::string, std::vector<std::size_t>> by_image;
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (!out[i].image.sha256.empty()) by_image[out[i].image.sha256].push_back(i);
    else ++report.unhashed;
  }
  std::set<std::tuple<std::string, std::string, std::array<double, 4>, std::array<double, 4>>> reported;
  for (const auto& [sha, members] : by_image) {
    for (std::size_t a = 0; a < members.size(); ++a)
      for (std::size_t b = a + 1; b < members.size(); ++b) {
        const Record& ra = out[members[a]];
        const Record& rb = out[members[b]];
        for (std::size_t i = 0; i < ra.regions.size(); ++i)
          for (std::size_t j = 0; j < rb.regions.size(); ++j) {
            const Region& ga = ra.regions[i];
            const Region& gb = rb.regions[j];
            if (ga.box == gb.box || category_key(ga.category) != category_key(gb.category) || iou(ga.box, gb.box) < o.conflict_iou)
              continue;
            auto ca = ga.box.corners(), cb = gb.box.corners();
            if (!reported.emplace(sha, category_key(ga.category), std::min(ca, cb), std::max(ca, cb)).second) continue;
            double far = 0;
            for (int k = 0; k < 4; ++k) far = std::max(far, std::abs(ca[k] - cb[k]));
            report.conflicts.push_back(
                "image sha256:" + sha.substr(0, 12) + "…: '" + ga.category + "' is box " + to_string(ga.box) + " at " +
                place(o.inputs[kept[members[a]]->file], kept[members[a]]->line) + " regions[" + std::to_string(i) + "] and " +
                to_string(gb.box) + " at " + place(o.inputs[kept[members[b]]->file], kept[members[b]]->line) + " regions[" +
                std::to_string(j) + "] (corners up to " + number_text(far) + " px apart)");
          }
      }
  }
  auto errors = output_errors(out, o.output, o.data_dir);
  if (!errors) return errors.error();
  report.findings = std::move(*errors);
  if (!report.written()) return report;
  if (auto s = write_imdial_file(o.output, out); !s) return s.error();
  report.records = out.size();
  return report;
}

Status FilterOptions::check() const {
  if (input.empty()) return make_error("no dataset file given", "DATASET");
  if (output.empty()) return make_error("no output file given", "-o");
  if (!selection.active()) return make_error("nothing to select by: give --where EXPR and/or --ids FILE", "--where");
  if (same_file(input, output))
    return make_error("the output is also an input (" + input.string() + "): write the output elsewhere", "-o");
  return {};
}

Result<FilterReport> filter_dataset(const FilterOptions& o) {
  if (auto s = o.check(); !s) return s.error();
  LoadedDataset d = read_imdial_file(o.input);
  if (!d.ok()) return d.errors.front();
  auto kept = select_records(o.selection, d.records, o.input, o.data_dir);
  if (!kept) return kept.error();
  FilterReport report;
  report.read = d.records.size();
  report.kept = kept->size();
  if (kept->empty())
    return file_error(o.input.string(), "the selection keeps none of its " + std::to_string(d.records.size()) +
                                            " records: nothing written");
  std::vector<Record> out;
  for (std::size_t i : *kept) {
    rebase_record_paths(d.records[i], o.input, o.output);
    out.push_back(std::move(d.records[i]));
  }
  if (auto s = write_imdial_file(o.output, out); !s) return s.error();
  return report;
}

}  // namespace imdial::validators
