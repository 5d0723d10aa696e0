// A synthetic IM-Dial-shaped dataset from a seed (runtime/BASELINE.md "Data").
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <random>

#include "imdial/formats/atomic_file.h"
#include "imdial/formats/image_codecs.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/runtime/baseline.h"
#include "imdial/runtime/dialogue.h"
#include "imdial/runtime/users.h"

namespace imdial::runtime {
namespace {

struct Intention {
  std::vector<std::string_view> utterances;
  std::vector<std::string_view> categories;
};

const std::vector<Intention>& intentions() {
  static const std::vector<Intention> k = {
      {{"I am thirsty", "I want something to drink", "Can I get a cold drink?"}, {"coke can", "water bottle", "juice box", "milk carton"}},
      {{"I want something sweet for breakfast", "I would like a sweet breakfast"}, {"cereal box", "honey jar", "jam jar"}},
      {{"I have to write down a phone number", "I need to take a note"}, {"pen", "pencil", "notebook", "marker"}},
      {{"I want to tighten the screws of my chair", "I need to fix my chair"}, {"screwdriver", "wrench", "pliers"}},
      {{"I need to cut some paper", "I want to make a collage"}, {"scissors", "knife", "tape"}},
      {{"I spilled some water on the table", "The table is dirty"}, {"tissue box", "sponge", "towel"}},
      {{"I want a healthy snack", "I am hungry for some fruit"}, {"banana", "apple", "orange"}},
      {{"I have a headache", "My head hurts a lot"}, {"pill bottle", "water bottle", "ice pack"}},
      {{"I want to brush my teeth", "My mouth feels dirty"}, {"toothbrush", "toothpaste", "cup"}},
      {{"I want to listen to music", "It is too quiet in here"}, {"headphones", "speaker", "phone"}},
      {{"I need to wake up", "I want a hot drink"}, {"mug", "coffee jar", "kettle"}},
  };
  return k;
}

constexpr std::string_view kQuestions[] = {"Do you want the {c}?", "Should I get the {c}?", "Are you looking for the {c}?",
                                           "Do you need the {c}?", "Is it the {c}?"};
constexpr std::string_view kYes[] = {"Yes.", "Yes, that one.", "Yes please.", "That's right.", "Exactly, thanks."};
constexpr std::string_view kNoNamed[] = {"No, I want the {c}.", "No, the {c} please.", "No, I need the {c}.",
                                         "Not that one, the {c}.", "No. Give me the {c}."};
constexpr std::string_view kNoPlain[] = {"No.", "No, not that one.", "Nope."};

std::string fill(std::string_view tmpl, const std::string& c) {
  std::string s(tmpl);
  if (auto p = s.find("{c}"); p != std::string::npos) s.replace(p, 3, c);
  return s;
}

template <class T>
const T& pick(std::mt19937_64& rng, const std::vector<T>& v) {
  return v[rng() % v.size()];
}

}  // namespace

std::vector<Record> make_synthetic_dataset(const SyntheticOptions& o) {
  std::mt19937_64 rng(o.seed * 0x9E3779B97F4A7C15ULL + 12345);
  auto uniform = [&](double a, double b) { return a + (b - a) * static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  const auto& ints = intentions();
  std::vector<Record> out;
  for (std::size_t n = 0; n < o.count; ++n) {
    Record rec;
    rec.id = o.id_prefix + "-" + std::string(to_string(o.split)) + "-" + std::to_string(n);
    rec.split = o.split;
    rec.image = {"images/" + rec.id + ".png", 640, 480, ""};
    const std::size_t which = rng() % ints.size();
    const Intention& in = ints[which];
    rec.utterance = std::string(in.utterances[rng() % in.utterances.size()]);
    std::vector<std::string_view> fit = in.categories;
    std::shuffle(fit.begin(), fit.end(), rng);
    fit.resize(std::min<std::size_t>(fit.size(), 2 + rng() % 2));
    std::vector<std::string_view> others;
    for (std::size_t i = 0; i < ints.size(); ++i)
      if (i != which)
        for (auto c : ints[i].categories)
          if (std::find(in.categories.begin(), in.categories.end(), c) == in.categories.end() &&
              std::find(others.begin(), others.end(), c) == others.end())
            others.push_back(c);
    std::shuffle(others.begin(), others.end(), rng);
    others.resize(2 + rng() % 3);
    std::vector<std::pair<std::string_view, bool>> objects;
    for (auto c : fit) objects.emplace_back(c, true);
    for (auto c : others) objects.emplace_back(c, false);
    std::shuffle(objects.begin(), objects.end(), rng);
    // One object per slot of a 4 x 2 grid, so boxes do not overlap.
    std::vector<int> slots = {0, 1, 2, 3, 4, 5, 6, 7};
    std::shuffle(slots.begin(), slots.end(), rng);
    for (std::size_t i = 0; i < objects.size(); ++i) {
      const double sx = (slots[i] % 4) * 160.0, sy = (slots[i] / 4) * 240.0;
      const double w = uniform(50, 140), h = uniform(60, 200);
      const double x = sx + uniform(5, 155 - w), y = sy + uniform(20, 235 - h);
      Region r;
      r.box = {std::round(x), std::round(y), std::round(x + w), std::round(y + h)};
      r.category = std::string(objects[i].first);
      rec.regions.push_back(r);
      if (objects[i].second) rec.candidates.push_back(static_cast<int>(i));
    }
    rec.target = rec.candidates[rng() % rec.candidates.size()];
    Round round;
    round.ask = rec.candidates[rng() % rec.candidates.size()];
    const std::string& asked = rec.regions[round.ask].category;
    const std::string& target = rec.regions[rec.target].category;
    round.question = fill(kQuestions[rng() % std::size(kQuestions)], asked);
    if (round.ask == rec.target) round.answer = std::string(kYes[rng() % std::size(kYes)]);
    else if (uniform(0, 1) < o.answer_noise) round.answer = std::string(kNoPlain[rng() % std::size(kNoPlain)]);
    else round.answer = fill(kNoNamed[rng() % std::size(kNoNamed)], target);
    round.candidates = {rec.target};
    rec.rounds.push_back(round);
    rec.source.emplace_back("tool", std::string("imdial-synthetic"));
    rec.source.emplace_back("seed", static_cast<std::int64_t>(o.seed));
    out.push_back(std::move(rec));
  }
  return out;
}

Status draw_synthetic_scene(const Scene& scene, const std::filesystem::path& file) {
  cv::Mat img(scene.size.height, scene.size.width, CV_8UC3, cv::Scalar(205, 215, 225));
  const std::uint64_t h = stable_hash(scene.id);
  cv::rectangle(img, {0, scene.size.height * 5 / 8}, {scene.size.width, scene.size.height}, cv::Scalar(150 + h % 40, 170, 190), cv::FILLED);
  for (const SceneRegion& r : scene.regions) {
    const std::uint64_t c = stable_hash(r.category);
    cv::rectangle(img, cv::Point(int(r.box.x1), int(r.box.y1)), cv::Point(int(r.box.x2), int(r.box.y2)),
                  cv::Scalar(40 + c % 180, 40 + (c >> 8) % 180, 40 + (c >> 16) % 180), cv::FILLED);
    cv::putText(img, r.category, cv::Point(int(r.box.x1) + 2, int(r.box.y1) + 14), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  std::vector<unsigned char> png;
  if (!image_codecs::imencode(".png", img, png)) return make_error("cannot encode " + file.string());
  return write_file_atomically(file, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

Status write_synthetic_splits(const std::filesystem::path& dir, std::uint64_t seed, std::size_t train, std::size_t val,
                              bool images) {
  std::error_code ec;
  std::filesystem::create_directories(dir / "images", ec);
  if (ec) return make_error("cannot create " + (dir / "images").string() + ": " + ec.message());
  for (auto [split, count, name] : {std::tuple{Split::kTrain, train, "train"}, std::tuple{Split::kVal, val, "val"}}) {
    SyntheticOptions o;
    o.seed = seed + (split == Split::kVal ? 1000003 : 0);
    o.count = count;
    o.split = split;
    auto records = make_synthetic_dataset(o);
    if (images)
      for (const auto& r : records)
        if (auto s = draw_synthetic_scene(make_scene(r, dir), dir / r.image.file); !s) return s;
    if (auto s = write_imdial_file(dir / (std::string(name) + ".imdial.jsonl"), records); !s) return s;
  }
  return {};
}

}  // namespace imdial::runtime
