#include "imdial/formats/text.h"

#include <charconv>
#include <cmath>

#include <algorithm>
#include <vector>

namespace imdial {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::optional<FourNumbers> split_four_numbers(std::string_view text) {
  FourNumbers out;
  std::size_t start = 0;
  for (int i = 0; i < 4; ++i) {
    const std::size_t comma = i < 3 ? text.find(',', start) : text.size();
    if (comma == std::string_view::npos) return std::nullopt;
    const std::string_view field = text.substr(start, comma - start);
    auto r = std::from_chars(field.data(), field.data() + field.size(), out.values[i]);
    if (r.ec != std::errc() || r.ptr != field.data() + field.size()) return std::nullopt;
    out.tokens[i] = field;
    start = comma + 1;
  }
  return out;
}

double round_decimals(double v, int decimals) {
  const double scale = std::pow(10.0, decimals);
  return std::round(v * scale) / scale;
}

double snap_micro(double v) {
  const double n = std::round(v * 1e6);
  const double snapped = n / 1e6;
  return std::abs(v - snapped) <= 1e-9 ? snapped : v;
}

bool natural_less(std::string_view a, std::string_view b) {
  auto digit = [](char c) { return c >= '0' && c <= '9'; };
  int zeros_tie = 0;  // fewer leading zeros first, when everything else is equal
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (digit(a[i]) && digit(b[j])) {
      std::size_t ie = i, je = j;
      while (ie < a.size() && digit(a[ie])) ++ie;
      while (je < b.size() && digit(b[je])) ++je;
      std::size_t ia = i, jb = j;  // past the leading zeros
      while (ia + 1 < ie && a[ia] == '0') ++ia;
      while (jb + 1 < je && b[jb] == '0') ++jb;
      const std::string_view na = a.substr(ia, ie - ia), nb = b.substr(jb, je - jb);
      if (na.size() != nb.size()) return na.size() < nb.size();
      if (na != nb) return na < nb;
      if (zeros_tie == 0 && ie - i != je - j) zeros_tie = ie - i < je - j ? -1 : 1;
      i = ie;
      j = je;
      continue;
    }
    if (a[i] != b[j]) return static_cast<unsigned char>(a[i]) < static_cast<unsigned char>(b[j]);
    ++i;
    ++j;
  }
  if (a.size() - i != b.size() - j) return a.size() - i < b.size() - j;
  return zeros_tie < 0;
}

std::string plural(std::size_t n, std::string_view one, std::string_view many) {
  std::string out = std::to_string(n) + ' ';
  if (n == 1) out += one;
  else if (!many.empty()) out += many;
  else (out += one) += 's';
  return out;
}

}  // namespace imdial
