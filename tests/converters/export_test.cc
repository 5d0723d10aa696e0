// imdial export: golden files (hand-derived, tests/data/export/derive_golden.py), token round
// trips, the reference reader's view of our TSV, streaming (images read once), sharding and atomic
// all-or-nothing output. The prompt normaliser, Python number printing and csv quoting are in
// export_prompts_test.cc.
#include "imdial/converters/export.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "imdial/converters/dataset_formats.h"
#include "imdial/converters/export_prompts.h"
#include "imdial/converters/export_tsv.h"
#include "imdial/formats/atomic_file.h"
#include "imdial/formats/hash.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/formats/json_read.h"
#include "export_fixtures.h"
#include "support/test_support.h"

namespace imdial::converters {
namespace {

namespace fs = std::filesystem;
using testing::slurp;
using testing::spit;
using testing::TempDir;

const fs::path kData = fs::path(IMDIAL_TEST_DATA) / "export";
using export_fixtures::kPrompts;
using export_fixtures::reference_prompts;

// temp/data/dataset.imdial.jsonl from the two prograsp files, with temp/data/images/.
fs::path make_dataset(const TempDir& tmp) {
  const fs::path data = tmp / "data";
  fs::create_directories(data / "images");
  for (const char* img : {"kitchen.png", "desk.jpg"}) fs::copy_file(kData / "images" / img, data / "images" / img);
  std::string all;
  for (auto [file, split] : {std::pair{"prograsp_val.json", Split::kVal}, {"prograsp_test_seen.json", Split::kTestSeen}}) {
    ConvertOptions c;
    c.input = kData / file;
    c.output = data / (std::string(file) + ".imdial.jsonl");
    c.from = "prograsp";
    c.context.split = split;
    c.context.images_dir = data / "images";
    c.context.output_path = c.output;
    ConvertReport r = convert(c);
    EXPECT_TRUE(r.errors.empty()) << r.errors[0].str();
    all += slurp(c.output);
  }
  spit(data / "dataset.imdial.jsonl", all);
  return data / "dataset.imdial.jsonl";
}

ExportOptions options_for(const fs::path& dataset, const fs::path& out) {
  ExportOptions o;
  o.dataset = dataset;
  o.output_dir = out;
  o.prompts = kPrompts;
  return o;
}

std::set<std::string> files_in(const fs::path& dir) {
  std::set<std::string> names;
  if (!fs::exists(dir)) return names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

// ------------------------------------------------------------------------------------------------
// Golden files: one export per configuration, compared byte for byte with golden/<name>/.

struct GoldenCase {
  const char* name;  // folder under golden/
  ExportFormat format;
  ExportCompat compat;
  std::optional<QuantMode> quant;
};

class ExportGolden : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(ExportGolden, MatchesHandDerivedFiles) {
  const GoldenCase& g = GetParam();
  TempDir tmp;
  const fs::path dataset = make_dataset(tmp);
  ExportOptions o = options_for(dataset, tmp / "out");
  o.format = g.format;
  o.compat = g.compat;
  o.quant = g.quant;
  ExportReport r = export_dataset(o);
  ASSERT_TRUE(r.errors.empty()) << r.errors[0].str();
  const fs::path golden = kData / "golden" / g.name;
  std::set<std::string> expected = files_in(golden);
  expected.insert("export.json");
  EXPECT_EQ(files_in(tmp / "out"), expected);
  for (const auto& name : files_in(golden)) {
    const std::string want = slurp(golden / name), got = slurp(tmp / "out" / name);
    EXPECT_EQ(got.size(), want.size()) << name;
    EXPECT_TRUE(got == want) << name << " differs from " << (golden / name).string();
  }
  EXPECT_EQ(r.records, 4u);
  EXPECT_EQ(r.skipped_by_split, 3u);  // the test-seen record: not a training example
  EXPECT_FALSE(r.has_omissions());
  if (g.compat == ExportCompat::kNone) {
    EXPECT_EQ(r.counts.row_breaks_replaced, 1u);  // the tab in val-1's answer
    EXPECT_EQ(r.counts.slashes_replaced, 1u);     // the '/' in val-1's instruction
  } else {
    EXPECT_EQ(r.counts.row_breaks_replaced, 0u);
  }
  if (g.format == ExportFormat::kOfaTsv) {
    EXPECT_EQ(r.image_reads, 2u);  // two images, four dialogues, five modules' files
    EXPECT_EQ(r.image_rereads, 0u);
  } else {
    EXPECT_EQ(r.image_reads, 0u);  // jsonl names the image, it does not embed it
  }
}

INSTANTIATE_TEST_SUITE_P(
    Configurations, ExportGolden,
    ::testing::Values(GoldenCase{"compat", ExportFormat::kOfaTsv, ExportCompat::kReference, std::nullopt},
                      GoldenCase{"default", ExportFormat::kOfaTsv, ExportCompat::kNone, std::nullopt},
                      // The TSV holds pixels (the reference loader quantises): --quant changes nothing.
                      GoldenCase{"default", ExportFormat::kOfaTsv, ExportCompat::kNone, QuantMode::kFloor},
                      GoldenCase{"jsonl-round", ExportFormat::kJsonl, ExportCompat::kNone, QuantMode::kRound},
                      GoldenCase{"jsonl-floor", ExportFormat::kJsonl, ExportCompat::kNone, QuantMode::kFloor}),
    [](const auto& info) {
      std::string n = info.param.name;
      std::replace(n.begin(), n.end(), '-', '_');
      return n + (info.param.quant ? "_" + std::string(to_string(*info.param.quant)) : "");
    });

TEST(ExportGoldenCompat, IsTheReferencePreprocessingOutputForTheSamePrograspJson) {
  // The golden compat files are what preprocess.py writes for prograsp_val.json and
  // prograsp_test_seen.json (derive_golden.py; cross-checked with bench/export/reference_preprocess.py).
  // Its image column is PIL's re-save; these images re-save to their own bytes, which we keep.
  TempDir tmp;
  const fs::path dataset = make_dataset(tmp);
  ExportOptions o = options_for(dataset, tmp / "out");
  o.compat = ExportCompat::kReference;
  ASSERT_TRUE(export_dataset(o).errors.empty());
  const std::string vg = slurp(tmp / "out" / "val_vg.tsv");
  EXPECT_NE(vg.find("\t330.0,150.0,470.0,330.0,500.5,240.25,600.0,330.0\t"), std::string::npos);  // numpy upcast
  EXPECT_NE(vg.find("\"I have to write down a phone number/Are you looking for the \"\"notebook\"\"?/Yes.\"\t"),
            std::string::npos);
  EXPECT_EQ(vg.substr(vg.size() - 2), "\r\n");
}

// ------------------------------------------------------------------------------------------------
// Token round trips

// Every box of every example comes back from its tokens within half a bin (round) or less than a
// bin below (floor); the bins field agrees with the tokens.
void expect_tokens_decode(const ExportExample& e, Size size) {
  std::string tokens;
  if (e.module == ExportModule::kVg || e.module == ExportModule::kEval) {
    tokens = e.target;
  } else {
    tokens = e.source.substr(e.source.find("<bin_"));
  }
  std::istringstream in(tokens);
  std::vector<std::string> toks;
  for (std::string t; in >> t;) toks.push_back(t);
  ASSERT_EQ(toks.size(), 4 * e.boxes.size()) << e.source;
  for (std::size_t i = 0; i < e.boxes.size(); ++i) {
    auto k = parse_bin_tokens(toks[4 * i] + " " + toks[4 * i + 1] + " " + toks[4 * i + 2] + " " + toks[4 * i + 3],
                              e.quant.bins);
    ASSERT_TRUE(k.ok()) << k.error().str();
    EXPECT_EQ(*k, e.bins[i]);
    const Box back = e.quant.from_bins(*k, size);
    const Box& b = e.boxes[i];
    const double bx = size.width / double(e.quant.bins - 1), by = size.height / double(e.quant.bins - 1);
    const double got[4] = {back.x1, back.y1, back.x2, back.y2}, want[4] = {b.x1, b.y1, b.x2, b.y2};
    for (int c = 0; c < 4; ++c) {
      const double bin = c % 2 == 0 ? bx : by;
      if (e.quant.mode == QuantMode::kRound) {
        EXPECT_LE(std::fabs(got[c] - want[c]), bin / 2 + 1e-9) << "coordinate " << c << " of " << to_string(b);
      } else {
        EXPECT_LE(got[c], want[c] + 1e-9);
        EXPECT_LT(want[c] - got[c], bin + 1e-9);
      }
    }
  }
}

TEST(ExportTokens, EveryTargetDecodesToItsBoxes) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  ExampleSettings s;
  s.prompts = reference_prompts();
  for (QuantMode mode : {QuantMode::kRound, QuantMode::kFloor}) {
    for (int bins : {1000, 100}) {
      s.vg_quant = s.qa_quant = Quantizer{bins, mode};
      for (int trial = 0; trial < 200; ++trial) {
        Record r;
        r.id = "r" + std::to_string(trial);
        r.split = trial % 3 == 0 ? Split::kTestSeen : Split::kVal;
        r.image.width = 320 + trial;
        r.image.height = 240 + 2 * trial;
        const int n = 1 + trial % 6;
        for (int i = 0; i < n; ++i) {
          double x1 = u(rng) * r.image.width, x2 = u(rng) * r.image.width;
          double y1 = u(rng) * r.image.height, y2 = u(rng) * r.image.height;
          r.regions.push_back({{std::min(x1, x2), std::min(y1, y2), std::max(x1, x2), std::max(y1, y2)}, {}, {}});
          r.candidates.push_back(i);
        }
        r.utterance = "u";
        r.target = n - 1;
        if (r.split == Split::kVal) r.rounds.push_back({0, "q?", "a", {0, n - 1}});
        ExampleCounts c;
        std::vector<ExportExample> ex;
        for (ExportModule m : kAllExportModules) build_examples(r, trial, m, s, c, ex);
        ASSERT_FALSE(ex.empty());
        for (const ExportExample& e : ex) expect_tokens_decode(e, r.image.size());
      }
    }
  }
}

TEST(ExportTokens, JsonlGoldenRowsDecode) {
  for (const char* dir : {"jsonl-round", "jsonl-floor"}) {
    for (const auto& name : files_in(kData / "golden" / dir)) {
      for (const std::string& line : testing::lines_of(slurp(kData / "golden" / dir / name))) {
        JsonDocument doc;
        ASSERT_TRUE(doc.parse(line, name).ok());
        FieldReader fr;
        JsonObject o = fr.object(doc.root(), "");
        ExportExample e;
        const std::string module = o.string("module");
        e.module = module == "vg" ? ExportModule::kVg : module == "qgen" ? ExportModule::kQgen
                                  : module == "aint" ? ExportModule::kAint : ExportModule::kEval;
        e.source = o.string("source");
        e.target = o.string("target");
        JsonObject q = o.object("quant");
        e.quant.bins = static_cast<int>(q.integer("bins"));
        e.quant.mode = *parse_quant_mode(q.string("mode"));
        for (auto b : o.array("boxes").raw()) {
          auto v = fr.array(b, "boxes").numbers();
          e.boxes.push_back({v[0], v[1], v[2], v[3]});
        }
        for (auto b : o.array("bins").raw()) {
          auto v = fr.array(b, "bins").indices();
          e.bins.push_back({v[0], v[1], v[2], v[3]});
        }
        ASSERT_FALSE(fr.failed()) << fr.error().str();
        expect_tokens_decode(e, {640, 480});
      }
    }
  }
}

// ------------------------------------------------------------------------------------------------
// The reference reader's view: text mode (\r\n and \r -> \n), rstrip("\n"), split on tab, no unquoting.

std::vector<std::vector<std::string>> read_like_ofa(const std::string& bytes) {
  std::string text;
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    if (bytes[i] == '\r') {
      text += '\n';
      if (i + 1 < bytes.size() && bytes[i + 1] == '\n') ++i;
    } else {
      text += bytes[i];
    }
  }
  std::vector<std::vector<std::string>> rows;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    std::string line = text.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
    pos = end == std::string::npos ? text.size() : end + 1;
    std::vector<std::string> cols;
    std::size_t c = 0;
    while (true) {
      std::size_t t = line.find('\t', c);
      cols.push_back(line.substr(c, t == std::string::npos ? std::string::npos : t - c));
      if (t == std::string::npos) break;
      c = t + 1;
    }
    rows.push_back(std::move(cols));
  }
  return rows;
}

TEST(ExportReader, DefaultTsvParsesBackToTheTextsAndTheOriginalImageBytes) {
  TempDir tmp;
  const fs::path dataset = make_dataset(tmp);
  ExportOptions o = options_for(dataset, tmp / "out");
  ASSERT_TRUE(export_dataset(o).errors.empty());
  LoadedDataset d = read_imdial_file(dataset);
  ASSERT_TRUE(d.ok());
  const std::string kitchen = slurp(kData / "images" / "kitchen.png"), desk = slurp(kData / "images" / "desk.jpg");
  // What each record's texts should read as: tabs -> spaces; '/' -> ' ' inside history texts.
  auto clean = [](std::string s, bool history) {
    for (char& c : s)
      if (c == '\t' || c == '\n' || c == '\r' || (history && c == '/')) c = ' ';
    return s;
  };
  auto rows = read_like_ofa(slurp(tmp / "out" / "val_answerer.tsv"));
  ASSERT_EQ(rows.size(), 3u);
  auto vg = read_like_ofa(slurp(tmp / "out" / "val_vg.tsv"));
  ASSERT_EQ(vg.size(), 6u);
  auto qg = read_like_ofa(slurp(tmp / "out" / "val_questioner.tsv"));
  for (std::size_t i = 0; i < 3; ++i) {
    const Record& r = d.records[i];
    ASSERT_EQ(rows[i].size(), 5u);
    // training script columns 0,4,3,2,1 = id, image, answer, box, question
    EXPECT_EQ(rows[i][0], std::to_string(i));
    EXPECT_EQ(rows[i][1], clean(r.rounds[0].question, false));
    EXPECT_EQ(rows[i][3], clean(r.rounds[0].answer, false));
    auto img = base64_decode(rows[i][4]);
    ASSERT_TRUE(img.ok());
    EXPECT_TRUE(*img == (i < 2 ? kitchen : desk));
    // VG: columns 0,4,2,3 = id, image, boxes, dialogue; the dialogue splits on '/' into its texts
    ASSERT_EQ(vg[2 * i + 1].size(), 5u);
    std::vector<std::string> parts;
    std::stringstream ss(vg[2 * i + 1][3]);
    for (std::string p; std::getline(ss, p, '/');) parts.push_back(p);
    EXPECT_EQ(parts, (std::vector<std::string>{clean(r.utterance, true), clean(r.rounds[0].question, true),
                                               clean(r.rounds[0].answer, true)}));
    // Q-gen reads dialogue.split('/')[0] as the instruction: the whole instruction, not a prefix
    EXPECT_EQ(qg[i][1], clean(r.utterance, true));
    EXPECT_EQ(qg[i][3], clean(r.rounds[0].question, false));
  }
}

TEST(ExportReader, CompatTsvShowsTheReferenceArtefacts) {
  // Why the default mode exists: the reference reader keeps csv quotes and breaks rows at line breaks.
  TempDir tmp;
  const fs::path dataset = make_dataset(tmp);
  ExportOptions o = options_for(dataset, tmp / "out");
  o.compat = ExportCompat::kReference;
  ASSERT_TRUE(export_dataset(o).errors.empty());
  auto rows = read_like_ofa(slurp(tmp / "out" / "val_answerer.tsv"));
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[2][1], "\"Are you looking for the \"\"notebook\"\"?\"");  // fed to the model literally
  EXPECT_EQ(rows[1].size(), 6u);  // the tab inside the quoted answer splits the row
  auto img = base64_decode(rows[2].back());
  ASSERT_TRUE(img.ok());
  EXPECT_TRUE(*img == slurp(kData / "images" / "desk.jpg"));
}

TEST(ExportReader, LineBreaksInTextsAreRepairedAndCounted) {
  TempDir tmp;
  const fs::path dataset = make_dataset(tmp);
  std::string text = slurp(dataset);
  const std::string from = "Yes, that one.", to = "Yes,\\nthat\\r\\none.";
  text.replace(text.find(from), from.size(), to);
  spit(dataset, text);
  ExportOptions o = options_for(dataset, tmp / "out");
  ExportReport r = export_dataset(o);
  ASSERT_TRUE(r.errors.empty()) << r.errors[0].str();
  EXPECT_EQ(r.counts.row_breaks_replaced, 4u);  // 3 here + the tab of val-1
  for (const char* f : {"val_vg.tsv", "val_answerer.tsv", "val_common.tsv"}) {
    for (const auto& row : read_like_ofa(slurp(tmp / "out" / f))) EXPECT_EQ(row.size(), 5u) << f;
  }
  EXPECT_EQ(read_like_ofa(slurp(tmp / "out" / "val_answerer.tsv"))[0][3], "Yes, that  one.");
  bool warned = false;
  for (const auto& w : r.warnings()) warned |= w.rfind("4 tabs or line breaks", 0) == 0;
  EXPECT_TRUE(warned);
}

// A box reaching outside its image is an error naming the record and field (its bins would be
// clamped: the reference would write <bin_1093> for x = 700 on a 640-wide image); --clip clips it
// and counts it; an inverted box is an error even with --clip.
TEST(ExportReader, BoxesOutsideTheImageAreErrorsOrClippedWhenAsked) {
  TempDir tmp;
  const fs::path dataset = make_dataset(tmp);
  LoadedDataset d = read_imdial_file(dataset);
  ASSERT_TRUE(d.errors.empty());
  Record& rec = d.records.at(0);
  const std::size_t t = static_cast<std::size_t>(rec.target);
  Region& target = rec.regions.at(t);
  target.box.x2 = rec.image.width + 60.0;
  ASSERT_TRUE(write_imdial_file(dataset, d.records).ok());
  ExportOptions o = options_for(dataset, tmp / "out");
  ExportReport r = export_dataset(o);
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].str(), dataset.string() + ":1: regions[" + std::to_string(t) + "].box: record '" + rec.id +
                                   "': box " + to_string(target.box) + ": reaches outside the " +
                                   std::to_string(rec.image.width) + "x" + std::to_string(rec.image.height) +
                                   " image (x2 " + std::to_string(rec.image.width + 60) + " > " +
                                   std::to_string(rec.image.width) + ") (--clip clips it to the image)");
  EXPECT_FALSE(fs::exists(tmp / "out"));
  o.clip = true;
  r = export_dataset(o);
  ASSERT_TRUE(r.errors.empty()) << r.errors[0].str();
  EXPECT_EQ(r.counts.boxes_clipped, 1u);
  bool warned = false;
  for (const auto& w : r.warnings()) warned |= w == "1 region boxes reaching outside their image clipped to it (--clip)";
  EXPECT_TRUE(warned);
  const std::string manifest = slurp(tmp / "out" / "export.json");
  EXPECT_NE(manifest.find("\"boxes_clipped\": 1"), std::string::npos) << manifest;
  std::swap(target.box.x1, target.box.x2);
  target.box.x2 = 1;
  ASSERT_TRUE(write_imdial_file(dataset, d.records).ok());
  r = export_dataset(o);
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_NE(r.errors[0].str().find("': box " + to_string(target.box) + ": inverted (x1 "), std::string::npos)
      << r.errors[0].str();
}

// ------------------------------------------------------------------------------------------------
// Rounds, omissions, compat choices

Record two_round_record() {
  Record r;
  r.id = "d";
  r.split = Split::kTrain;
  r.image = {"img.png", 640, 480, ""};
  r.regions = {{{300, 10, 400, 100}, {}, {}}, {{10, 10, 100, 100}, {}, {}}, {{500, 10, 600, 100}, {}, {}}};
  r.utterance = "Something to drink";
  r.candidates = {0, 1, 2};
  r.rounds = {{2, "The can?", "No", {0, 1}}, {1, "The bottle?", "Yes", {1}}};
  r.target = 1;
  return r;
}

TEST(ExportExamples, EveryRoundOfALongerDialogue) {
  ExampleSettings s;
  s.prompts = reference_prompts();
  ExampleCounts c;
  std::vector<ExportExample> vg, qg, ai;
  const Record r = two_round_record();
  build_examples(r, 5, ExportModule::kVg, s, c, vg);
  build_examples(r, 5, ExportModule::kQgen, s, c, qg);
  build_examples(r, 5, ExportModule::kAint, s, c, ai);
  ASSERT_EQ(vg.size(), 3u);  // rounds 0, 1, 2
  EXPECT_EQ(vg[0].columns[2], "10,10,100,100,300,10,400,100,500,10,600,100");  // R_0 sorted by x1
  EXPECT_EQ(vg[1].columns[2], "10,10,100,100,300,10,400,100");                // R_1
  EXPECT_EQ(vg[2].columns[3], "Something to drink/The can?/No/The bottle?/Yes");
  EXPECT_NE(vg[2].source.find("questioner asks \"the bottle?\" answerer says \"yes\""), std::string::npos);
  ASSERT_EQ(qg.size(), 2u);
  EXPECT_EQ(qg[0].columns[2], "500,10,600,100");  // r^q_1 = regions[2], the annotated asked region
  EXPECT_EQ(qg[1].columns[1], "Something to drink/The can?/No");  // D_<=1
  EXPECT_EQ(qg[1].target, "The bottle?");
  ASSERT_EQ(ai.size(), 2u);
  EXPECT_EQ(ai[1].columns, (std::array<std::string, 4>{"5", "The bottle?", "10,10,100,100", "Yes"}));
  for (const auto& e : vg) EXPECT_EQ(e.index, 5);

  // --compat reference: one round, the first candidate as the question region, r* for VG round 1.
  s.compat_reference = true;
  s.vg_quant.mode = QuantMode::kFloor;
  ExampleCounts cc;
  std::vector<ExportExample> cvg, cqg;
  build_examples(r, 5, ExportModule::kVg, s, cc, cvg);
  build_examples(r, 5, ExportModule::kQgen, s, cc, cqg);
  ASSERT_EQ(cvg.size(), 2u);
  EXPECT_EQ(cvg[1].columns[2], "10,10,100,100");
  ASSERT_EQ(cqg.size(), 1u);
  EXPECT_EQ(cqg[0].columns[2], "300,10,400,100");  // bbox_cands[0]
}

TEST(ExportExamples, OmissionsAreCountedAndReported) {
  TempDir tmp;
  Record r = two_round_record();
  r.rounds[1].candidates.clear();  // nothing for VG to predict after round 2
  spit(tmp / "d.imdial.jsonl", format_imdial_record(r) + "\n");
  spit(tmp / r.image.file, "the JSON Lines rows name the image: it must exist");
  ExportOptions o = options_for(tmp / "d.imdial.jsonl", tmp / "out");
  o.format = ExportFormat::kJsonl;
  ExportReport rep = export_dataset(o);
  ASSERT_TRUE(rep.errors.empty()) << rep.errors[0].str();
  EXPECT_EQ(rep.counts.empty_candidate_sets, 1u);
  EXPECT_TRUE(rep.has_omissions());
  EXPECT_EQ(testing::lines_of(slurp(tmp / "out" / "train_vg.jsonl")).size(), 2u);
  o.compat = ExportCompat::kReference;
  rep = export_dataset(o);
  EXPECT_EQ(rep.counts.rounds_beyond_first, 1u);
}

// ------------------------------------------------------------------------------------------------
// Streaming, images, sharding, atomicity

// n records over `images` image files in the order given by `order`.
fs::path write_dataset(const TempDir& tmp, const std::vector<int>& order, int images) {
  fs::create_directories(tmp / "d");
  for (int i = 0; i < images; ++i)
    spit(tmp / "d" / ("img" + std::to_string(i) + ".png"), std::string(1000 + i, static_cast<char>('a' + i)));
  std::string text;
  for (std::size_t k = 0; k < order.size(); ++k) {
    Record r = two_round_record();
    r.id = "d" + std::to_string(k);
    r.image.file = "img" + std::to_string(order[k]) + ".png";
    text += format_imdial_record(r) + "\n";
  }
  spit(tmp / "d" / "set.imdial.jsonl", text);
  return tmp / "d" / "set.imdial.jsonl";
}

TEST(ExportStreaming, EachImageIsReadOncePerRunForAllModules) {
  TempDir tmp;
  const fs::path ds = write_dataset(tmp, {0, 0, 1, 2, 1, 0}, 3);
  ExportOptions o = options_for(ds, tmp / "out");
  ExportReport r = export_dataset(o);
  ASSERT_TRUE(r.errors.empty()) << r.errors[0].str();
  EXPECT_EQ(r.image_reads, 3u);
  EXPECT_EQ(r.image_cache_hits, 3u);
  EXPECT_EQ(r.image_rereads, 0u);
  // Each row carries its own image's bytes.
  auto rows = read_like_ofa(slurp(tmp / "out" / "train_vg.tsv"));
  ASSERT_EQ(rows.size(), 18u);
  EXPECT_EQ(*base64_decode(rows[6].back()), slurp(tmp / "d" / "img1.png"));
  EXPECT_EQ(*base64_decode(rows[17].back()), slurp(tmp / "d" / "img0.png"));
}

TEST(ExportStreaming, ASmallCacheRereadsAndSaysSo) {
  TempDir tmp;
  const fs::path ds = write_dataset(tmp, {0, 1, 0, 1}, 2);
  ExportOptions o = options_for(ds, tmp / "out");
  o.image_cache_bytes = 1;  // holds one image at a time
  ExportReport r = export_dataset(o);
  ASSERT_TRUE(r.errors.empty());
  EXPECT_EQ(r.image_reads, 4u);
  EXPECT_EQ(r.image_rereads, 2u);
  EXPECT_LE(r.peak_cache_bytes, 2 * base64_encode(std::string(1001, 'b')).size());
  bool warned = false;
  for (const auto& w : r.warnings()) warned |= w.find("read again") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(ExportStreaming, ShardsConcatenateToTheUnshardedFile) {
  TempDir tmp;
  const fs::path ds = write_dataset(tmp, {0, 1, 2, 0, 1}, 3);
  ExportOptions o = options_for(ds, tmp / "whole");
  ASSERT_TRUE(export_dataset(o).errors.empty());
  o.output_dir = tmp / "shards";
  o.shard_size = 4;
  ExportReport r = export_dataset(o);
  ASSERT_TRUE(r.errors.empty());
  // 15 VG rows -> 4 + 4 + 4 + 3
  std::string joined;
  for (const char* s : {"train_vg-00000.tsv", "train_vg-00001.tsv", "train_vg-00002.tsv", "train_vg-00003.tsv"}) {
    ASSERT_TRUE(fs::exists(tmp / "shards" / s)) << s;
    joined += slurp(tmp / "shards" / s);
  }
  EXPECT_FALSE(fs::exists(tmp / "shards" / "train_vg-00004.tsv"));
  EXPECT_EQ(joined, slurp(tmp / "whole" / "train_vg.tsv"));
  EXPECT_EQ(testing::lines_of(slurp(tmp / "shards" / "train_vg-00003.tsv")).size(), 3u);
  const std::string manifest = slurp(tmp / "shards" / "export.json");
  EXPECT_NE(manifest.find("\"train_vg-00003.tsv\""), std::string::npos);
  EXPECT_NE(manifest.find("\"shard_size\": 4"), std::string::npos);
}

TEST(ExportAtomic, AMissingImageWritesNothingAndNamesTheLine) {
  TempDir tmp;
  const fs::path ds = write_dataset(tmp, {0, 1, 2}, 3);
  fs::remove(tmp / "d" / "img2.png");
  fs::create_directories(tmp / "out");
  spit(tmp / "out" / "train_vg.tsv", "old");
  ExportOptions o = options_for(ds, tmp / "out");
  ExportReport r = export_dataset(o);
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].line, 3);
  EXPECT_EQ(r.errors[0].field, "image.file");
  EXPECT_NE(r.errors[0].str().find("img2.png"), std::string::npos);
  EXPECT_EQ(files_in(tmp / "out"), (std::set<std::string>{"train_vg.tsv"}));  // no staging left behind
  EXPECT_EQ(slurp(tmp / "out" / "train_vg.tsv"), "old");
}

TEST(ExportAtomic, BadRecordsAreAllReportedAndNothingIsWritten) {
  TempDir tmp;
  const fs::path ds = write_dataset(tmp, {0, 1}, 2);
  spit(ds, slurp(ds) + "{\"not\": \"a record\"}\n" + "garbage\n");
  ExportOptions o = options_for(ds, tmp / "out");
  ExportReport r = export_dataset(o);
  ASSERT_EQ(r.errors.size(), 2u);
  EXPECT_EQ(r.errors[0].line, 3);
  EXPECT_EQ(r.errors[1].line, 4);
  EXPECT_TRUE(files_in(tmp / "out").empty());
}

TEST(ExportAtomic, AChangedImageIsCaughtByItsHash) {
  TempDir tmp;
  const fs::path ds = make_dataset(tmp);
  spit(tmp / "data" / "images" / "desk.jpg", "not the same bytes");
  ExportOptions o = options_for(ds, tmp / "out");
  ExportReport r = export_dataset(o);
  ASSERT_FALSE(r.errors.empty());
  EXPECT_NE(r.errors[0].str().find("sha256"), std::string::npos);
}

TEST(ExportOptionsCheck, RejectsBadOptions) {
  ExportOptions o;
  EXPECT_FALSE(o.check().ok());
  o.dataset = "x";
  o.output_dir = "y";
  o.prompts = kPrompts;
  EXPECT_TRUE(o.check().ok());
  o.bins = 1;
  EXPECT_EQ(o.check().error().field, "--bins");
  EXPECT_FALSE(parse_export_modules("vgg").ok());
  EXPECT_EQ(parse_export_modules("all")->size(), 4u);
  EXPECT_FALSE(parse_export_format("tsv").ok());
  EXPECT_EQ(split_file_stem(Split::kTestCluttered), "test_cluttered");
}

}  // namespace
}  // namespace imdial::converters
