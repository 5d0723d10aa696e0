#include "imdial/validators/rules.h"

#include <algorithm>

#include "imdial/formats/text.h"

namespace imdial::validators {
namespace {

using S = Severity;

// THE catalogue. Order = the order findings of one record are reported. validators/RULES.md
// documents each row with an example; tests/validators/rules_test.cc trips and passes each.
constexpr Rule kRules[] = {
    {"schema", S::kError, "the line is not a valid IM-Dial v1 record (JSON syntax, types, required or unknown fields)",
     "fix the named field; formats/IMDIAL.md has the schema"},
    {"duplicate-id", S::kError, "two records share an id (over all files validated together)",
     "give every dialogue its own id"},
    {"index-range", S::kError, "a region index (candidates, rounds[].ask, rounds[].candidates, target) is outside regions",
     "point the index at an existing region, or add the missing region"},
    {"box-order", S::kError, "a box without x1 < x2 and y1 < y2", "swap the corners or redraw the box"},
    {"box-outside-image", S::kError, "a box reaches outside the image [0, width] x [0, height]",
     "clip the box to the image, or correct image.width/height"},
    {"box-too-small", S::kError, "a box narrower or lower than the minimum size (default 4 px)",
     "redraw the box; one this small is usually a stray click"},
    {"utterance-empty", S::kError, "the intention-oriented utterance is empty", "write the utterance ℓ"},
    {"question-empty", S::kError, "a round has an empty question", "write q_n, or drop the round"},
    {"answer-empty", S::kError, "a round has an empty answer", "write a_n, or drop the round"},
    {"target-not-final", S::kError, "the target r* is not among the final candidates R_N",
     "add the target to the last candidate set, or correct target"},
    {"target-unreachable", S::kWarning,
     "no candidate of any round hits r* at IoU >= 0.5: the dialogue can never succeed (it lowers the upper bound)",
     "add a candidate on the target object"},
    {"ask-not-candidate", S::kError, "the asked region r^q_n is not among the candidates R_0 .. R_(n-1) accumulated before round n",
     "ask about a region that was a candidate, or add it to an earlier candidate set"},
    {"answer-polarity", S::kWarning,
     "a yes-like answer while r^q has IoU < 0.5 with r*, or a no-like answer while it has IoU >= 0.5",
     "check the answer against the asked region and the target"},
    {"names-category", S::kError,
     "the utterance names the target's category (case, plural and synonyms in data/words/ considered): it is not intention-oriented",
     "rephrase the utterance as an intention (\"I am thirsty\"), without the object's name"},
    {"target-category-missing", S::kWarning, "the target region has no category",
     "set regions[target].category (needed by names-category, stratified splits and unseen checks)"},
    {"category-not-in-list", S::kWarning, "every region's category is in the --categories list (by name or synonym)",
     "use the list's name, add it (or a synonym) to the list, or map it at ingest with --categories"},
    {"duplicate-region", S::kWarning, "two regions of one candidate set are the same or overlap with IoU > 0.95",
     "remove the duplicate from the candidate set"},
    {"image-missing", S::kError, "the image file does not exist or cannot be decoded",
     "fix image.file (relative to the dataset file), restore the image, or give --image-root DIR where the images are now", true},
    {"image-sha256", S::kError, "the image file's sha256 differs from image.sha256",
     "the file changed since it was recorded: restore it, or re-record the hash", true},
    {"image-size", S::kError, "the decoded image's size differs from image.width x image.height",
     "correct image.width/height (boxes are in the record's size)", true},
    {"split-image-leak", S::kError, "the same image (sha256, else file) is used in two splits",
     "move all dialogues of the image into one split (imdial split does)"},
    {"split-near-duplicate", S::kWarning,
     "two different image files in two splits look the same (perceptual hash, Hamming distance <= 4 of 64)",
     "keep near-identical photos in one split", true},
    {"unseen-category-in-train", S::kError, "a test-unseen target has a category that occurs in train",
     "move the record out of test-unseen, or the category's images out of train"},
};

}  // namespace

std::string_view to_string(Severity severity) { return severity == Severity::kError ? "error" : "warning"; }

std::span<const Rule> rules() { return kRules; }

const Rule* find_rule(std::string_view id) {
  for (const Rule& r : kRules)
    if (r.id == id) return &r;
  return nullptr;
}

std::string_view suggest_rule(std::string_view typo) {
  std::string_view best;
  std::size_t best_d = 4;
  for (const Rule& r : kRules) {
    std::size_t d = edit_distance(typo, r.id);
    if (d < best_d) {
      best_d = d;
      best = r.id;
    }
  }
  return best;
}

std::string Finding::str() const {
  std::string s = file;
  if (line > 0) s += ":" + std::to_string(line);
  s += ": ";
  s += to_string(rule->severity);
  s += " [";
  s += rule->id;
  s += "]";
  if (!record.empty()) s += " record '" + record + "'";
  if (!field.empty()) s += " " + field;
  s += ": " + message + " (fix: ";
  s += rule->hint;
  s += ")";
  return s;
}

bool RuleSelection::on(const Rule& rule) const {
  const auto i = static_cast<std::size_t>(&rule - kRules);
  return i < enabled.size() && enabled[i];
}

Result<RuleSelection> select_rules(const RuleSelectionRequest& request) {
  auto unknown = [](const std::string& id, std::string_view option) {
    std::string m = "unknown rule '" + id + "'";
    if (auto s = suggest_rule(id); !s.empty()) m += ", did you mean '" + std::string(s) + "'?";
    else m += " (imdial validate --list-rules shows them)";
    return make_error(m, std::string(option));
  };
  for (const auto& id : request.only)
    if (!find_rule(id)) return unknown(id, "--only");
  for (const auto& id : request.skip)
    if (!find_rule(id)) return unknown(id, "--skip");
  RuleSelection sel;
  sel.enabled.assign(std::size(kRules), false);
  for (std::size_t i = 0; i < std::size(kRules); ++i) {
    const Rule& r = kRules[i];
    bool on = request.only.empty() || std::find(request.only.begin(), request.only.end(), r.id) != request.only.end();
    if (std::find(request.skip.begin(), request.skip.end(), r.id) != request.skip.end()) on = false;
    if (on && r.needs_images && !request.images) {
      if (!request.only.empty())
        return make_error("rule '" + std::string(r.id) + "' opens the image files: add --images", "--only");
      on = false;
    }
    sel.enabled[i] = on;
  }
  return sel;
}

}  // namespace imdial::validators
