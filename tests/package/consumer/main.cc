// Reads an IM-Dial file, scores each record's target box against itself and a shifted copy
// (IoU, the hit rule), and evaluates the targets as predictions: what a user's C++ program does
// with the installed library.   consumer DATASET.imdial.jsonl
#include <cstdio>
#include <filesystem>

#include "imdial/eval/evaluate.h"
#include "imdial/eval/score.h"
#include "imdial/formats/imdial_io.h"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const imdial::LoadedDataset data = imdial::read_imdial_file(argv[1]);
  if (!data.ok()) {
    std::fprintf(stderr, "%s\n", data.errors.front().str().c_str());
    return 2;
  }
  std::vector<imdial::eval::Prediction> predictions;
  std::size_t shifted_hits = 0;
  for (const imdial::Record& r : data.records) {
    const imdial::Box& t = r.regions[static_cast<std::size_t>(r.target)].box;
    const imdial::Box shifted{t.x1 + 0.2 * (t.x2 - t.x1), t.y1, t.x2 + 0.2 * (t.x2 - t.x1), t.y2};
    shifted_hits += imdial::eval::is_hit(shifted, t, 0.5);
    imdial::eval::Prediction p;
    p.id = r.id;
    p.method = "targets";
    p.box = t;
    predictions.push_back(p);
  }
  imdial::eval::EvalOptions options;
  options.thresholds = {0.5, 0.9};
  const imdial::eval::EvalResult result = imdial::eval::evaluate(data.records, predictions, options);
  if (!result.report) {
    std::fprintf(stderr, "%s\n", result.errors.front().str().c_str());
    return 1;
  }
  const imdial::eval::GroupRow* all = result.report->find("targets");
  const imdial::Box& first = data.records.front().regions.front().box;
  std::printf("records %zu; iou(first, itself) %.3f; shifted by a fifth hits at 0.5: %zu; Acc@0.5 %lld/%lld; "
              "data folder %s\n",
              data.records.size(), imdial::iou(first, first), shifted_hits, static_cast<long long>(all->acc[0].k),
              static_cast<long long>(all->n),
              std::filesystem::exists(std::filesystem::path(IMDIAL_PACKAGE_DATA_DIR) / "words") ? "found" : "missing");
  return 0;
}
