// Arbitrary bytes as a PCD file: parse_pcd returns a cloud or one error line, never a crash, and
// never allocates more than the file can hold. A cloud that reads has width * height points and
// colour/label planes of the same size, and writes back in each encoding (ascii, binary,
// binary_compressed) to a file that re-reads to the same cloud (NaN = NaN).
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>

#include "imdial/grasp/cloud.h"

namespace {

using namespace imdial::grasp;

bool same_float(float a, float b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::memcmp(&a, &b, sizeof a) == 0 || a == b;  // -0 == 0
}

bool same_cloud(const OrganizedCloud& a, const OrganizedCloud& b) {
  if (a.width != b.width || a.height != b.height || a.points.size() != b.points.size()) return false;
  if (a.colors != b.colors || a.labels != b.labels) return false;
  for (std::size_t i = 0; i < a.points.size(); ++i)
    for (int k = 0; k < 3; ++k)
      if (!same_float(a.points[i][k], b.points[i][k])) return false;
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  PcdReadLimits limits;
  limits.max_points = 1'000'000;
  auto cloud = parse_pcd(bytes, "fuzz.pcd", limits);
  if (!cloud) {
    if (cloud.error().str().find('\n') != std::string::npos) std::abort();
    return 0;
  }
  const OrganizedCloud& c = *cloud;
  if (c.width < 0 || c.height < 0) std::abort();
  if (c.points.size() != static_cast<std::size_t>(c.width) * static_cast<std::size_t>(c.height)) std::abort();
  if (c.has_colors() && c.colors.size() != c.points.size()) std::abort();
  if (c.has_labels() && c.labels.size() != c.points.size()) std::abort();
  // ascii writes shortest round-trip floats, so every encoding must give the same cloud back
  // (except NaN payloads and infinities, which ascii writes as "nan").
  for (PcdEncoding enc : {PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
    const std::string text = format_pcd(c, enc);
    auto back = parse_pcd(text, "again.pcd", limits);
    if (!back) std::abort();
    if (enc == PcdEncoding::kAscii) {
      OrganizedCloud finite = c;
      for (auto& p : finite.points)
        for (int k = 0; k < 3; ++k)
          if (!std::isfinite(p[k])) p[k] = std::numeric_limits<float>::quiet_NaN();
      if (!same_cloud(finite, *back)) std::abort();
    } else if (!same_cloud(c, *back)) {
      std::abort();
    }
  }
  return 0;
}
