#include "imdial/formats/record.h"

namespace imdial {

std::vector<Error> check_region_boxes(Record& rec, bool clip_outside, std::size_t& clipped) {
  std::vector<Error> errors;
  for (std::size_t i = 0; i < rec.regions.size(); ++i) {
    Box& box = rec.regions[i].box;
    const auto fault = box_fault(box, rec.image.size());
    if (!fault) continue;
    if (clip_outside && !fault->inverted) {
      box = clip(box, rec.image.size());
      ++clipped;
      continue;
    }
    errors.push_back(
        make_error("record '" + rec.id + "': " + describe_box_fault(box, *fault), "regions[" + std::to_string(i) + "].box"));
  }
  return errors;
}

}  // namespace imdial
