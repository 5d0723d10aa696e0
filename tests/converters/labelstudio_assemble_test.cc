// Assembly of one dialogue (converters/src/labelstudio_assemble.h), called directly on items
// written by hand: one test per rule of converters/LABELSTUDIO.md that assembly decides (the
// conformance rows about labels, coordinates, sizes, texts, regions, rounds, categories, links and
// the split, and the "Assembling one dialogue" steps). The end-to-end cases are in
// labelstudio_test.cc and labelstudio_reading_test.cc.
#include "../../converters/src/labelstudio_assemble.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace imdial::converters::ls {
namespace {

const Size kVga{640, 480};

// One annotation's items, built result by result, and the rest of assembly's input.
struct Dialogue {
  std::vector<Item> items;
  std::string where = "task 7: annotation 3";
  AnnotationMeta annotation{"3", false, SourceValue(std::int64_t{5})};
  LabelStudioMapping mapping = default_labelstudio_mapping();
  IngestOptions options;
  ImageFacts image{"kitchen.png", "", false, std::nullopt};
  DialogueContext context;

  Dialogue() {
    context.task_id = "7";
    context.task_number = 7;
  }

  Item& add(Item::Kind kind) {
    Item it;
    it.kind = kind;
    it.index = items.size();
    items.push_back(std::move(it));
    return items.back();
  }
  Dialogue& box(std::string id, std::vector<std::string> labels, double x, double y, double w, double h,
                std::optional<Size> size = kVga, double rotation = 0) {
    Item& it = add(Item::Kind::kBox);
    it.region = std::move(id);
    it.labels = std::move(labels);
    it.has_geometry = true;
    it.x = x, it.y = y, it.w = w, it.h = h, it.rotation = rotation;
    it.size = size;
    return *this;
  }
  // A `labels` result on a region: labels, no geometry.
  Dialogue& labels_of(std::string id, std::vector<std::string> labels) {
    Item& it = add(Item::Kind::kBox);
    it.region = std::move(id);
    it.labels = std::move(labels);
    return *this;
  }
  Dialogue& text(TextRole role, std::vector<std::string> entries) {
    Item& it = add(Item::Kind::kText);
    it.role = role;
    it.text = std::move(entries);
    return *this;
  }
  Dialogue& utterance(std::string s) { return text({TextRole::Kind::kUtterance, 0}, {std::move(s)}); }
  Dialogue& question(int n, std::string s) { return text({TextRole::Kind::kQuestion, n}, {std::move(s)}); }
  Dialogue& answer(int n, std::string s) { return text({TextRole::Kind::kAnswer, n}, {std::move(s)}); }
  Dialogue& category(std::string region, std::string name) {
    Item& it = add(Item::Kind::kCategory);
    it.region = std::move(region);
    it.text = {std::move(name)};
    return *this;
  }
  // JSON_MIN: a category with the geometry of its box instead of a region id.
  Dialogue& category_at(std::array<double, 4> geometry, std::string name) {
    Item& it = add(Item::Kind::kCategory);
    it.text = {std::move(name)};
    it.category_geometry = geometry;
    return *this;
  }
  Dialogue& link(std::string from, std::string to) {
    Item& it = add(Item::Kind::kLink);
    it.from = std::move(from);
    it.to = std::move(to);
    return *this;
  }

  AssembledDialogue assemble() {
    for (Item& it : items) it.where = &where;
    context.annotation = &annotation;
    context.where = where;
    return assemble_dialogue(items, mapping, image, context, options);
  }
};

// R_0 = {t (the target), b}; round 1 asks about b, R_1 = {t}. Q1 and R1 are redrawn a little off
// the R_0 boxes and matched to them by IoU.
Dialogue complete() {
  Dialogue d;
  d.box("t", {"R0_target"}, 10, 10, 20, 20)
      .box("b", {"R0"}, 50, 50, 20, 20)
      .box("q", {"Q1"}, 50.5, 50, 20, 20)
      .box("r", {"R1"}, 10.2, 10.1, 20, 20)
      .utterance("I am thirsty")
      .question(1, "Do you want the cup?")
      .answer(1, "No, the other one.");
  return d;
}

// The kinds of the warnings, in order.
std::vector<std::string> kinds(const AssembledDialogue& a) {
  std::vector<std::string> k;
  for (const Warning& w : a.warnings) k.push_back(w.kind);
  return k;
}

// The regions' categories, in order.
std::vector<std::string> categories(const Record& r) {
  std::vector<std::string> c;
  for (const Region& g : r.regions) c.push_back(g.category);
  return c;
}

// A record came out; otherwise what did.
::testing::AssertionResult made(const AssembledDialogue& a) {
  if (a.record) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "no record: " << (a.error ? a.error->str() : "skipped: " + a.skip);
}

// An error with exactly this field path and message.
::testing::AssertionResult rejected(const AssembledDialogue& a, std::string_view field, std::string_view message) {
  if (!a.error) return ::testing::AssertionFailure() << "not rejected" << (a.record ? "" : ": skipped: " + a.skip);
  if (a.error->field != field || a.error->message != message) return ::testing::AssertionFailure() << a.error->str();
  return ::testing::AssertionSuccess();
}

// Each corner within 1e-9 px.
::testing::AssertionResult corners(const Box& b, std::array<double, 4> want) {
  const std::array<double, 4> got{b.x1, b.y1, b.x2, b.y2};
  for (std::size_t i = 0; i < 4; ++i)
    if (std::abs(got[i] - want[i]) > 1e-9) return ::testing::AssertionFailure() << to_string(b);
  return ::testing::AssertionSuccess();
}

// "Assembling one dialogue", steps 1-5: regions in order of their first box, redrawn stage boxes
// matched by IoU, texts by role, id and source.
TEST(LabelStudioAssemble, CompleteDialogue) {
  AssembledDialogue a = complete().assemble();
  ASSERT_TRUE(made(a));
  const Record& r = *a.record;
  EXPECT_EQ(r.id, "ls-7");
  EXPECT_EQ(r.split, Split::kUnassigned);
  ASSERT_EQ(r.regions.size(), 2u);
  EXPECT_TRUE(corners(r.regions[0].box, {64, 48, 192, 144}));
  EXPECT_TRUE(corners(r.regions[1].box, {320, 240, 448, 336}));
  EXPECT_EQ(r.candidates, (std::vector<int>{0, 1}));
  EXPECT_EQ(r.target, 0);
  EXPECT_EQ(r.utterance, "I am thirsty");
  ASSERT_EQ(r.rounds.size(), 1u);
  EXPECT_EQ(r.rounds[0].ask, 1);
  EXPECT_EQ(r.rounds[0].candidates, (std::vector<int>{0}));
  EXPECT_EQ(r.rounds[0].question, "Do you want the cup?");
  EXPECT_EQ(r.rounds[0].answer, "No, the other one.");
  EXPECT_EQ(r.image.file, "kitchen.png");
  EXPECT_EQ(r.image.width, 640);
  EXPECT_EQ(r.image.height, 480);
  ASSERT_EQ(r.source.size(), 4u);
  EXPECT_EQ(r.source[0], (std::pair<std::string, SourceValue>{"tool", std::string("labelstudio")}));
  EXPECT_EQ(r.source[1], (std::pair<std::string, SourceValue>{"task", std::int64_t{7}}));
  EXPECT_EQ(r.source[2], (std::pair<std::string, SourceValue>{"annotation", std::string("3")}));
  EXPECT_EQ(r.source[3], (std::pair<std::string, SourceValue>{"annotator", std::int64_t{5}}));
  EXPECT_TRUE(a.warnings.empty());
  EXPECT_TRUE(a.skipped.empty());
  EXPECT_FALSE(a.check_size);  // no image opened: nothing to check at commit
}

// Step 1: every result sharing a region id is one box; its roles are the union of its labels'
// (a `labels` item before the rectangle, a second label on the same region).
TEST(LabelStudioAssemble, ResultsSharingARegionIdAreOneBoxWithTheUnionOfTheirRoles) {
  Dialogue d;
  d.labels_of("t", {"R1"}).box("t", {"R0_target"}, 10, 10, 20, 20).box("b", {"R0", "Q1"}, 50, 50, 20, 20);
  d.utterance("u").question(1, "q?").answer(1, "a");
  AssembledDialogue a = d.assemble();
  ASSERT_TRUE(made(a));
  ASSERT_EQ(a.record->regions.size(), 2u);
  EXPECT_TRUE(corners(a.record->regions[0].box, {64, 48, 192, 144}));  // the geometry of the later rectangle item
  EXPECT_EQ(a.record->target, 0);
  EXPECT_EQ(a.record->rounds.at(0).candidates, (std::vector<int>{0}));  // R1 from the labels item
  EXPECT_EQ(a.record->rounds.at(0).ask, 1);
}

// Step 2: with any link in the annotation, links are authoritative and unlinked boxes are
// regions of their own, however much they overlap.
TEST(LabelStudioAssemble, LinksAreAuthoritativeWhenThereAreAny) {
  Dialogue d = complete();
  d.link("q", "b");  // r (R1 over t) is not linked: its own region
  AssembledDialogue a = d.assemble();
  ASSERT_TRUE(made(a));
  ASSERT_EQ(a.record->regions.size(), 3u);
  EXPECT_TRUE(corners(a.record->regions[2].box, {10.2 * 6.4, 10.1 * 4.8, 30.2 * 6.4, 30.1 * 4.8}));
  EXPECT_EQ(a.record->rounds.at(0).ask, 1);
  EXPECT_EQ(a.record->rounds.at(0).candidates, (std::vector<int>{2}));
}

// Step 3: regions come in the order of their first box; a region's box is its R_0/target box's
// geometry even when a redrawn stage box of it comes first.
TEST(LabelStudioAssemble, RegionOrderAndGeometryFollowTheFirstBoxAndTheR0Box) {
  Dialogue d = complete();
  std::rotate(d.items.begin(), d.items.begin() + 2, d.items.begin() + 3);  // q (Q1 over b) first
  AssembledDialogue a = d.assemble();
  ASSERT_TRUE(made(a));
  ASSERT_EQ(a.record->regions.size(), 2u);
  EXPECT_TRUE(corners(a.record->regions[0].box, {320, 240, 448, 336}));  // b's region (q came first), b's geometry
  EXPECT_EQ(a.record->target, 1);
  EXPECT_EQ(a.record->candidates, (std::vector<int>{0, 1}));
  EXPECT_EQ(a.record->rounds.at(0).ask, 0);
}

// Conformance: a label not in the mapping is rejected; with --ignore-unknown it is skipped
// (listed), and a box left without any role is skipped (listed).
TEST(LabelStudioAssemble, UnknownLabelsAreRejectedOrSkippedAndListed) {
  Dialogue d = complete();
  d.box("x", {"R2"}, 80, 10, 10, 10).box("y", {}, 80, 30, 10, 10);
  AssembledDialogue strict = d.assemble();
  EXPECT_TRUE(rejected(strict, "task 7: annotation 3: result[7].value.rectanglelabels",
                       "unknown label 'R2' (not in the mapping); see --mapping or --ignore-unknown"));
  d.options.ignore_unknown = true;
  AssembledDialogue loose = d.assemble();
  ASSERT_TRUE(made(loose));
  EXPECT_EQ(loose.record->regions.size(), 2u);
  ASSERT_EQ(loose.skipped.size(), 3u);
  EXPECT_EQ(loose.skipped[0].task, "7");
  EXPECT_EQ(loose.skipped[0].annotation, "3");
  EXPECT_EQ(loose.skipped[0].region, "x");
  EXPECT_EQ(loose.skipped[0].reason, "unknown label 'R2' ignored");
  EXPECT_EQ(loose.skipped[1].reason, "box with no known label skipped");
  EXPECT_EQ(loose.skipped[2].region, "y");
  EXPECT_EQ(loose.skipped[2].reason, "box without a label");
}

// Conformance: x, y (and x + width, y + height when unrotated) outside [0, 100] by more than
// 0.01 % are rejected (LS #2702); a rotated box is not checked on x + width.
TEST(LabelStudioAssemble, PercentOutsideTheImageIsRejected) {
  for (const auto& [x, w, field] : {std::tuple{1000.0, 20.0, "x"}, std::tuple{90.0, 20.0, "width"}}) {
    Dialogue d;
    d.box("t", {"R0_target"}, x, 10, w, 20).utterance("u");
    AssembledDialogue a = d.assemble();
    ASSERT_TRUE(a.error) << field;
    EXPECT_EQ(a.error->field, std::string("task 7: annotation 3: result[0].value.") + field);
    EXPECT_EQ(a.error->message.rfind("outside [0, 100] percent (x=", 0), 0u) << a.error->message;
  }
  Dialogue near;
  near.box("t", {"R0_target"}, 90, 10, 10.009, 20).utterance("u");  // within the tolerance
  EXPECT_TRUE(near.assemble().record);
}

// Conformance: a rotated rectangle whose enclosing box leaves the image is rejected.
TEST(LabelStudioAssemble, RotatedRectangleLeavingTheImageIsRejected) {
  Dialogue d;
  d.box("t", {"R0_target"}, 90, 10, 20, 20, kVga, 10).utterance("u");  // x + width is not checked in percent
  AssembledDialogue a = d.assemble();
  ASSERT_TRUE(a.error);
  EXPECT_EQ(a.error->field, "task 7: annotation 3: result[0].value");
  EXPECT_EQ(a.error->message.rfind("the rotated rectangle leaves the image (", 0), 0u) << a.error->message;
}

// Conformance, the repaired boxes: each is written, and its repair counted with where it was.
struct Repair {
  std::string name;
  std::array<double, 5> box;  // x, y, width, height (percent), rotation
  std::array<double, 4> pixels;
  std::string warning;
};

class LabelStudioAssembleRepair : public ::testing::TestWithParam<Repair> {};

TEST_P(LabelStudioAssembleRepair, BoxIsRepairedAndCounted) {
  const Repair& c = GetParam();
  Dialogue d;
  const auto [x, y, w, h, rotation] = c.box;
  const AssembledDialogue a = d.box("t", {"R0_target"}, x, y, w, h, kVga, rotation).utterance("u").assemble();
  ASSERT_TRUE(made(a));
  EXPECT_TRUE(corners(a.record->regions[0].box, c.pixels));
  EXPECT_EQ(a.warnings, (std::vector<Warning>{{c.warning, "task 7: annotation 3: region t"}}));
}

INSTANTIATE_TEST_SUITE_P(
    Rows, LabelStudioAssembleRepair,
    ::testing::Values(
        // A box within the 0.01 % tolerance outside the image is clipped.
        Repair{"ClippedWithinTheTolerance", {-0.005, 10, 20, 20, 0}, {0, 48, 127.968, 144},
               "box clipped to the image (within the 0.01 % tolerance)"},
        // A negative width/height (LS #3140) is normalised.
        Repair{"NegativeSizeNormalised", {30, 30, -20, -10, 0}, {64, 96, 192, 144}, "negative width/height normalised"},
        // rotation != 0 becomes the enclosing axis-aligned box, in pixel space: 128 x 96 px turned
        // 90 degrees clockwise about (320, 48) spans x 320 - 96 .. 320, y 48 .. 48 + 128.
        Repair{"RotationToTheEnclosingBox", {50, 10, 20, 20, 90}, {224, 48, 320, 176},
               "rotated rectangle replaced by its enclosing axis-aligned box"}),
    [](const auto& info) { return info.param.name; });

// Conformance: without original_width/height the decoded image's size is used (counted); the
// caller is asked for it first. Without an opened image that is an error.
TEST(LabelStudioAssemble, MissingOriginalSizeTakesTheDecodedSize) {
  Dialogue d;
  d.box("t", {"R0_target"}, 10, 10, 20, 20, std::nullopt).utterance("u");
  AssembledDialogue none = d.assemble();
  EXPECT_TRUE(rejected(none, "task 7: annotation 3: result[0].original_width",
                       "missing, and no --images folder to read the image's size from"));
  d.image.opened = true;
  AssembledDialogue wait = d.assemble();
  EXPECT_TRUE(wait.needs_decoded_size);
  EXPECT_FALSE(wait.record || wait.error || !wait.skip.empty() || !wait.warnings.empty());
  d.image.decoded = Size{320, 240};
  AssembledDialogue a = d.assemble();
  ASSERT_TRUE(made(a));
  EXPECT_EQ(a.record->image.width, 320);
  EXPECT_TRUE(corners(a.record->regions[0].box, {32, 24, 96, 72}));
  EXPECT_EQ(a.warnings,
            (std::vector<Warning>{{"original_width/height missing; decoded image size used", "task 7: annotation 3"}}));
  EXPECT_FALSE(a.check_size);  // built from the decoded size: nothing left to check
}

// Conformance: original_width/height differing between regions of one image is rejected.
TEST(LabelStudioAssemble, OriginalSizesOfOneImageMustAgree) {
  Dialogue d;
  d.box("t", {"R0_target"}, 10, 10, 20, 20).box("b", {"R0"}, 50, 50, 20, 20, Size{800, 600}).utterance("u");
  AssembledDialogue a = d.assemble();
  EXPECT_TRUE(rejected(a, "task 7: annotation 3: result[1].original_width",
                       "800x600 differs from 640x480 given by another region of the same image"));
}

// Conformance: the decoded size must equal original_*: assembly builds from the export's size
// and hands it back, to be checked against the decode when the record is committed.
TEST(LabelStudioAssemble, ExportSizeIsHandedBackForTheCheckAtCommit) {
  Dialogue d = complete();
  d.image.opened = true;
  d.image.sha256 = "abc";
  d.image.decoded = Size{100, 100};  // not looked at: the export gives the size
  AssembledDialogue a = d.assemble();
  ASSERT_TRUE(made(a));
  EXPECT_EQ(a.check_size, kVga);
  EXPECT_EQ(a.record->image.width, 640);
  EXPECT_EQ(a.record->image.sha256, "abc");
}

// Conformance: a text area with several entries is joined with one space (counted), and so is a
// text area submitted twice (counted); entries are trimmed.
TEST(LabelStudioAssemble, TextEntriesAndRepeatedTextAreasAreJoined) {
  Dialogue d;
  d.box("t", {"R0_target"}, 10, 10, 20, 20).text({TextRole::Kind::kUtterance, 0}, {" I am ", "", "thirsty "});
  AssembledDialogue several = d.assemble();
  ASSERT_TRUE(several.record);
  EXPECT_EQ(several.record->utterance, "I am thirsty");
  EXPECT_EQ(kinds(several), (std::vector<std::string>{"text area with several entries joined with spaces"}));
  d.utterance("please");
  AssembledDialogue twice = d.assemble();
  ASSERT_TRUE(twice.record);
  EXPECT_EQ(twice.record->utterance, "I am thirsty please");
  EXPECT_EQ(kinds(twice), (std::vector<std::string>{"text area with several entries joined with spaces",
                                                    "text area submitted twice; entries joined with spaces"}));
}

// Conformance: no utterance, no target or no R_0 box: skipped as incomplete, naming the control.
TEST(LabelStudioAssemble, DialogueWithoutUtteranceTargetOrR0IsSkipped) {
  Dialogue no_utterance;
  no_utterance.box("t", {"R0_target"}, 10, 10, 20, 20);
  EXPECT_EQ(no_utterance.assemble().skip, "incomplete: no utterance (utterance)");
  Dialogue no_target;
  no_target.box("b", {"R0"}, 10, 10, 20, 20).utterance("u");
  EXPECT_EQ(no_target.assemble().skip, "incomplete: no target box (label 'R0_target')");
  Dialogue no_r0;
  no_r0.mapping.labels.push_back({"T", {BoxRole{BoxRole::Kind::kTarget, 0}}});
  no_r0.box("t", {"T"}, 10, 10, 20, 20).utterance("u");
  AssembledDialogue a = no_r0.assemble();
  EXPECT_FALSE(a.record);
  EXPECT_EQ(a.skip, "incomplete: no R_0 boxes (label 'R0')");
}

// Conformance: a round with some but not all of its parts is skipped, naming what is missing;
// the number of rounds is the highest any role mentions.
TEST(LabelStudioAssemble, IncompleteRoundIsSkippedNamingWhatIsMissing) {
  Dialogue d;
  d.box("t", {"R0_target"}, 10, 10, 20, 20).box("q", {"Q1"}, 10.1, 10, 20, 20).utterance("u").question(1, "q?");
  EXPECT_EQ(d.assemble().skip, "incomplete: round 1 has no answer (answer1), R_1 boxes 'R1'");
  Dialogue later;
  later.box("t", {"R0_target"}, 10, 10, 20, 20).utterance("u").answer(2, "yes");
  AssembledDialogue a = later.assemble();
  EXPECT_EQ(a.skip.rfind("incomplete: round 1 has no questioner box 'Q1', question (question1), answer (answer1)", 0), 0u)
      << a.skip;
}

// Conformance: two target boxes, or two questioner boxes in one round, are rejected.
TEST(LabelStudioAssemble, TwoTargetsOrTwoQuestionersAreRejected) {
  Dialogue targets;
  targets.box("t", {"R0_target"}, 10, 10, 20, 20).box("t2", {"R0_target"}, 50, 50, 20, 20).utterance("u");
  AssembledDialogue a = targets.assemble();
  EXPECT_TRUE(rejected(a, "task 7: annotation 3", "2 target boxes (label 'R0_target'); a dialogue has one target"));
  Dialogue asks = complete();
  asks.box("q2", {"Q1"}, 10, 10.2, 20, 20);
  EXPECT_TRUE(rejected(asks.assemble(), "task 7: annotation 3", "round 1: 2 questioner boxes (label 'Q1')"));
}

// Conformance: a redrawn stage box matching two R_0 boxes equally is rejected (link it instead).
TEST(LabelStudioAssemble, StageBoxMatchingTwoR0BoxesEquallyIsRejected) {
  Dialogue d;
  d.box("t", {"R0_target"}, 10, 10, 20, 20).box("t2", {"R0"}, 10, 10, 20, 20).box("q", {"Q1"}, 10, 10, 20, 20);
  d.utterance("u");
  AssembledDialogue a = d.assemble();
  EXPECT_TRUE(rejected(a, "task 7: annotation 3: result[2]",
                       "box 'q' matches the R_0 boxes 't' and 't2' equally (IoU 1.000000); link it with a relation"));
  d.link("q", "t");  // linked: no matching
  EXPECT_FALSE(d.assemble().error);
}

// Conformance: a redrawn stage box matching no R_0 box (best IoU below the mapping's threshold)
// is kept as a region of its own, counted.
TEST(LabelStudioAssemble, StageBoxMatchingNoR0BoxIsItsOwnRegionAndCounted) {
  Dialogue d = complete();
  d.mapping.iou_threshold = 0.99;  // the redrawn boxes are a little off
  AssembledDialogue a = d.assemble();
  ASSERT_TRUE(made(a));
  EXPECT_EQ(a.record->regions.size(), 4u);
  const std::string kNoMatch = "stage box matches no R_0 box (IoU below the threshold); kept as its own region";
  EXPECT_EQ(a.warnings,
            (std::vector<Warning>{
                {kNoMatch, "task 7: annotation 3: region q"}, {kNoMatch, "task 7: annotation 3: region r"}}));
}

// Conformance: two different categories for one object keep the first, counted; the same one
// twice is not a conflict.
TEST(LabelStudioAssemble, TwoCategoriesForOneObjectKeepTheFirst) {
  Dialogue d = complete();
  d.category("t", " cup ").category("r", "cup").category("b", "mug").category("q", "bottle");
  AssembledDialogue a = d.assemble();
  ASSERT_TRUE(made(a));
  EXPECT_EQ(categories(*a.record), (std::vector<std::string>{"cup", "mug"}));
  EXPECT_EQ(kinds(a), (std::vector<std::string>{"two categories for one object; the first is kept"}));
}

// Conformance: a category whose region id has no box, and a relation/parentID to an unknown
// region, are rejected.
TEST(LabelStudioAssemble, CategoryOrLinkToAnUnknownRegionIsRejected) {
  Dialogue cat = complete();
  EXPECT_TRUE(rejected(cat.category("zz", "cup").assemble(), "task 7: annotation 3: result[7].id",
                       "category for region 'zz', which has no box"));
  Dialogue link = complete();
  EXPECT_TRUE(rejected(link.link("q", "ghost").assemble(), "task 7: annotation 3: result[7]",
                       "links region 'ghost', which has no box"));
}

// JSON_MIN (no region ids): a category is placed on the box with exactly its x/y/width/height;
// one that matches no box is dropped, counted.
TEST(LabelStudioAssemble, JsonMinCategoryIsPlacedByItsGeometry) {
  Dialogue d = complete();
  const AssembledDialogue a = d.category_at({50, 50, 20, 20}, "cup").category_at({1, 2, 3, 4}, "mug").assemble();
  EXPECT_EQ(kinds(a), (std::vector<std::string>{"JSON_MIN category whose geometry matches no box dropped"}));
  ASSERT_TRUE(made(a));
  EXPECT_EQ(categories(*a.record), (std::vector<std::string>{"", "cup"}));
}

// Conformance: data.imdial_split must name a split; without it the record gets --split.
TEST(LabelStudioAssemble, SplitFromTheTaskDataOrTheOption) {
  Dialogue d = complete();
  d.options.split = Split::kTrain;
  EXPECT_EQ(d.assemble().record->split, Split::kTrain);
  d.context.split = "val";
  EXPECT_EQ(d.assemble().record->split, Split::kVal);
  d.context.split = "holdout";
  AssembledDialogue a = d.assemble();
  ASSERT_TRUE(a.error);
  EXPECT_EQ(a.error->field, "task 7: annotation 3: data.imdial_split");
  EXPECT_NE(a.error->message.find("unknown split 'holdout'"), std::string::npos) << a.error->message;
}

// Step 5 and the "several usable annotations" row: ls-T, or data.imdial_id; with several
// dialogues per task, -aA (-pA for a prediction), or imdial_id-A.
TEST(LabelStudioAssemble, RecordIdsFromTaskAnnotationAndImdialId) {
  Dialogue d = complete();
  d.context.several = true;
  EXPECT_EQ(d.assemble().record->id, "ls-7-a3");
  d.annotation.prediction = true;
  AssembledDialogue p = d.assemble();
  EXPECT_EQ(p.record->id, "ls-7-p3");
  EXPECT_EQ(p.record->source[2].first, "prediction");
  d.context.record_id = "kitchen-1";
  EXPECT_EQ(d.assemble().record->id, "kitchen-1-3");
  d.context.several = false;
  EXPECT_EQ(d.assemble().record->id, "kitchen-1");
  d.context.record_id = "";  // empty: as if absent
  d.context.task_id = "scene-24";
  d.context.task_number.reset();
  AssembledDialogue s = d.assemble();
  EXPECT_EQ(s.record->id, "ls-scene-24");
  EXPECT_EQ(s.record->source[1].second, SourceValue(std::string("scene-24")));
}

// Coordinates: no rounding unless --round, which rounds the corners after clipping.
TEST(LabelStudioAssemble, RoundingIsOptIn) {
  Dialogue d;
  d.box("t", {"R0_target"}, 27.08333333333334, 10.1, 10, 10).utterance("u");
  EXPECT_NEAR(d.assemble().record->regions[0].box.x1, 173.3333333333, 1e-6);
  d.options.round_pixels = true;
  const Box b = d.assemble().record->regions[0].box;
  EXPECT_EQ(b.x1, 173.0);
  EXPECT_EQ(b.y1, 48.0);
}

// Step 6: warnings raised while building a record still count when the record is then rejected.
TEST(LabelStudioAssemble, WarningsCountEvenWhenTheRecordIsRejected) {
  Dialogue d;
  d.box("t", {"R0_target"}, 30, 30, -20, -10).box("t2", {"R0_target"}, 60, 60, 10, 10).utterance("u");
  AssembledDialogue a = d.assemble();
  ASSERT_TRUE(a.error);
  EXPECT_EQ(kinds(a), (std::vector<std::string>{"negative width/height normalised"}));
}

}  // namespace
}  // namespace imdial::converters::ls
