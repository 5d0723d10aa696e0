// PCD v0.7 reader and writer. The reader is our own: every size is checked against the file
// before anything is allocated, so a malformed file ends in one Error, never a crash.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <sstream>

#include <lzf.h>  // liblzf (Debian liblzf-dev): the LZF that PCL vendors, without pcl_io

#include "imdial/formats/atomic_file.h"
#include "imdial/formats/input_file.h"
#include "imdial/grasp/cloud.h"

namespace imdial::grasp {
namespace {

struct Field {
  std::string name;
  int size = 0;
  char type = 0;
  int count = 1;
  std::size_t offset = 0;  // within a binary point record
};

struct Header {
  std::vector<Field> fields;
  std::uint64_t width = 0, height = 0, points = 0;
  bool has_points = false;
  PcdEncoding encoding = PcdEncoding::kAscii;
  std::size_t data_offset = 0;
  std::int64_t data_line = 0;  // 1-based line of the first ascii row
  std::size_t step = 0;        // bytes per point
};

Error pcd_error(std::string_view file, std::int64_t line, std::int64_t offset, std::string field, std::string msg) {
  Error e;
  e.file = std::string(file);
  e.line = line;
  e.offset = line > 0 ? -1 : offset;
  e.field = std::move(field);
  e.message = std::move(msg);
  return e;
}

std::vector<std::string_view> split_ws(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t' && s[j] != '\r') ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

std::optional<std::uint64_t> to_u64(std::string_view s) {
  std::uint64_t v = 0;
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

std::string printable(std::string_view s) {
  std::string out;
  for (char c : s.substr(0, 40)) out += (c >= 32 && c < 127) ? c : '?';  // ASCII only: messages stay valid UTF-8
  if (s.size() > 40) out += "...";
  return out;
}

Result<Header> parse_header(std::string_view bytes, std::string_view name) {
  Header h;
  if (bytes.empty()) return pcd_error(name, 0, -1, "header", "empty file");
  std::size_t pos = 0;
  std::int64_t line_no = 0;
  bool have[6] = {};  // FIELDS SIZE TYPE WIDTH HEIGHT DATA
  std::vector<std::string_view> sizes, types, counts;
  std::vector<std::string_view> seen;  // header keywords so far
  std::int64_t fields_line = 0;
  while (pos < bytes.size()) {
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos) end = bytes.size();
    std::string_view line = bytes.substr(pos, end - pos);
    ++line_no;
    const std::size_t next = std::min(end + 1, bytes.size());
    if (line.size() > 4096) return pcd_error(name, line_no, -1, "header", "header line longer than 4096 bytes (not a PCD file?)");
    if (std::find(line.begin(), line.end(), '\0') != line.end())
      return pcd_error(name, line_no, -1, "header", "binary bytes in the header (not a PCD file?)");
    auto tok = split_ws(line);
    pos = next;
    if (tok.empty() || tok[0].front() == '#') continue;
    const std::string_view key = tok[0];
    auto need_ints = [&](std::string_view k, std::size_t n) -> Status {
      if (tok.size() != n + 1)
        return pcd_error(name, line_no, -1, std::string(k), "expected " + std::to_string(n) + " value(s), found " + std::to_string(tok.size() - 1));
      return Status{};
    };
    // Each keyword once, and the per-field lines after FIELDS: every field then has exactly one
    // size, type and count.
    static constexpr std::string_view kKeywords[] = {"FIELDS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT", "POINTS"};
    if (std::find(std::begin(kKeywords), std::end(kKeywords), key) != std::end(kKeywords)) {
      if (std::find(seen.begin(), seen.end(), key) != seen.end())
        return pcd_error(name, line_no, -1, std::string(key), "given twice in the header");
      seen.push_back(key);
      if ((key == "SIZE" || key == "TYPE" || key == "COUNT") && !have[0])
        return pcd_error(name, line_no, -1, std::string(key), "before the FIELDS line");
    }
    if (key == "VERSION") {
      continue;
    } else if (key == "FIELDS") {
      if (tok.size() < 2) return pcd_error(name, line_no, -1, "FIELDS", "no field names");
      for (std::size_t i = 1; i < tok.size(); ++i) h.fields.push_back(Field{std::string(tok[i])});
      fields_line = line_no;
      have[0] = true;
    } else if (key == "SIZE") {
      sizes.assign(tok.begin() + 1, tok.end());
      have[1] = true;
      if (sizes.size() != h.fields.size())
        return pcd_error(name, line_no, -1, "SIZE", std::to_string(sizes.size()) + " sizes for " + std::to_string(h.fields.size()) + " FIELDS");
      for (std::size_t i = 0; i < sizes.size(); ++i) {
        auto v = to_u64(sizes[i]);
        if (!v || (*v != 1 && *v != 2 && *v != 4 && *v != 8))
          return pcd_error(name, line_no, -1, "SIZE", "field '" + h.fields[i].name + "': size '" + printable(sizes[i]) + "' is not 1, 2, 4 or 8");
        h.fields[i].size = static_cast<int>(*v);
      }
    } else if (key == "TYPE") {
      types.assign(tok.begin() + 1, tok.end());
      have[2] = true;
      if (types.size() != h.fields.size())
        return pcd_error(name, line_no, -1, "TYPE", std::to_string(types.size()) + " types for " + std::to_string(h.fields.size()) + " FIELDS");
      for (std::size_t i = 0; i < types.size(); ++i) {
        if (types[i] != "I" && types[i] != "U" && types[i] != "F")
          return pcd_error(name, line_no, -1, "TYPE", "field '" + h.fields[i].name + "': type '" + printable(types[i]) + "' is not I, U or F");
        h.fields[i].type = types[i][0];
      }
    } else if (key == "COUNT") {
      counts.assign(tok.begin() + 1, tok.end());
      if (counts.size() != h.fields.size())
        return pcd_error(name, line_no, -1, "COUNT", std::to_string(counts.size()) + " counts for " + std::to_string(h.fields.size()) + " FIELDS");
      for (std::size_t i = 0; i < counts.size(); ++i) {
        auto v = to_u64(counts[i]);
        if (!v || *v == 0 || *v > 1'000'000)
          return pcd_error(name, line_no, -1, "COUNT", "field '" + h.fields[i].name + "': count '" + printable(counts[i]) + "' is not a positive integer");
        h.fields[i].count = static_cast<int>(*v);
      }
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      if (auto s = need_ints(key, 1); !s) return s.error();
      auto v = to_u64(tok[1]);
      if (!v) return pcd_error(name, line_no, -1, std::string(key), "'" + printable(tok[1]) + "' is not a non-negative integer");
      if (key == "WIDTH") h.width = *v, have[3] = true;
      if (key == "HEIGHT") h.height = *v, have[4] = true;
      if (key == "POINTS") h.points = *v, h.has_points = true;
    } else if (key == "VIEWPOINT") {
      if (auto s = need_ints(key, 7); !s) return s.error();
    } else if (key == "DATA") {
      if (tok.size() != 2) return pcd_error(name, line_no, -1, "DATA", "expected ascii, binary or binary_compressed");
      auto enc = parse_pcd_encoding(tok[1]);
      if (!enc) return pcd_error(name, line_no, -1, "DATA", "'" + printable(tok[1]) + "' is not ascii, binary or binary_compressed");
      h.encoding = *enc;
      h.data_offset = next;
      h.data_line = line_no + 1;
      have[5] = true;
      break;
    } else {
      return pcd_error(name, line_no, -1, "header",
                       "'" + printable(key) + "' is not a PCD header keyword" + (line_no == 1 ? " (not a PCD file?)" : ""));
    }
  }
  static constexpr const char* kNames[] = {"FIELDS", "SIZE", "TYPE", "WIDTH", "HEIGHT", "DATA"};
  for (int i = 0; i < 6; ++i)
    if (!have[i]) return pcd_error(name, 0, -1, kNames[i], std::string("missing ") + kNames[i] + " line in the header");
  if (!h.has_points) h.points = h.width * h.height;
  if (h.width != 0 && h.height != 0 && h.width * h.height / h.height != h.width)
    return pcd_error(name, 0, -1, "WIDTH", "WIDTH * HEIGHT overflows");
  if (h.width * h.height != h.points)
    return pcd_error(name, 0, -1, "POINTS", std::to_string(h.points) + " != WIDTH * HEIGHT = " +
                                               std::to_string(h.width) + " * " + std::to_string(h.height));
  for (const char* need : {"x", "y", "z"}) {
    auto it = std::find_if(h.fields.begin(), h.fields.end(), [&](const Field& f) { return f.name == need; });
    if (it == h.fields.end())
      return pcd_error(name, fields_line, -1, "FIELDS", std::string("no '") + need + "' field (x, y and z are required)");
    if (it->type != 'F' || it->size != 4 || it->count != 1)
      return pcd_error(name, fields_line, -1, "FIELDS",
                       std::string("field '") + need + "' must be F 4 COUNT 1, is " + it->type + " " +
                           std::to_string(it->size) + " COUNT " + std::to_string(it->count));
  }
  for (auto& f : h.fields) {
    f.offset = h.step;
    h.step += static_cast<std::size_t>(f.size) * f.count;
  }
  return h;
}

// Bounded LZF decompression (the format PCL writes). False on any inconsistency.
bool bounded_lzf_decompress(const unsigned char* in, std::size_t in_len, unsigned char* out, std::size_t out_len) {
  const unsigned char* ip = in;
  const unsigned char* const in_end = in + in_len;
  unsigned char* op = out;
  unsigned char* const out_end = out + out_len;
  while (ip < in_end) {
    unsigned ctrl = *ip++;
    if (ctrl < 32) {
      const std::size_t len = ctrl + 1;
      if (static_cast<std::size_t>(in_end - ip) < len || static_cast<std::size_t>(out_end - op) < len) return false;
      std::memcpy(op, ip, len);
      op += len;
      ip += len;
    } else {
      std::size_t len = ctrl >> 5;
      if (len == 7) {
        if (ip >= in_end) return false;
        len += *ip++;
      }
      if (ip >= in_end) return false;
      const std::size_t back = ((ctrl & 0x1f) << 8) + *ip++ + 1;
      len += 2;
      if (back > static_cast<std::size_t>(op - out) || static_cast<std::size_t>(out_end - op) < len) return false;
      const unsigned char* ref = op - back;
      for (std::size_t i = 0; i < len; ++i) *op++ = *ref++;
    }
  }
  return op == out_end;
}

template <class T>
T load(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// A label (an I or U field of 1, 2, 4 or 8 bytes) as 32 bits: negative values wrap as in a
// two's-complement cast; an 8-byte value outside [-2^31, 2^32) does not fit (unset).
std::optional<std::uint32_t> load_label(const char* p, int size, char type) {
  switch (size) {
    case 1: return type == 'I' ? static_cast<std::uint32_t>(load<std::int8_t>(p)) : load<std::uint8_t>(p);
    case 2: return type == 'I' ? static_cast<std::uint32_t>(load<std::int16_t>(p)) : load<std::uint16_t>(p);
    case 4: return type == 'I' ? static_cast<std::uint32_t>(load<std::int32_t>(p)) : load<std::uint32_t>(p);
    default:
      if (type == 'I') {
        const auto v = load<std::int64_t>(p);
        if (v < std::numeric_limits<std::int32_t>::min() || v > std::numeric_limits<std::uint32_t>::max()) return std::nullopt;
        return static_cast<std::uint32_t>(v);
      } else {
        const auto v = load<std::uint64_t>(p);
        if (v > std::numeric_limits<std::uint32_t>::max()) return std::nullopt;
        return static_cast<std::uint32_t>(v);
      }
  }
}

// An ascii value of an integer field (label, packed rgb) as 32 bits, with the same range and
// wrapping as load_label; unset for a fraction, an infinity or a value out of range.
std::optional<std::uint32_t> ascii_u32(double v) {
  if (!(v >= std::numeric_limits<std::int32_t>::min() && v <= std::numeric_limits<std::uint32_t>::max()) || std::floor(v) != v)
    return std::nullopt;
  return static_cast<std::uint32_t>(static_cast<std::int64_t>(v));
}

struct Layout {
  int x = -1, y = -1, z = -1, rgb = -1, label = -1;
};

Layout layout_of(const Header& h) {
  Layout l;
  for (int i = 0; i < static_cast<int>(h.fields.size()); ++i) {
    const Field& f = h.fields[i];
    // The first field of a name, as parse_header checked x, y and z (names may repeat, e.g. PCL's "_" padding).
    if (f.name == "x") l.x = l.x < 0 ? i : l.x;
    else if (f.name == "y") l.y = l.y < 0 ? i : l.y;
    else if (f.name == "z") l.z = l.z < 0 ? i : l.z;
    else if ((f.name == "rgb" || f.name == "rgba") && f.size == 4 && f.count == 1) l.rgb = l.rgb < 0 ? i : l.rgb;
    else if (f.name == "label" && f.count == 1 && f.type != 'F') l.label = l.label < 0 ? i : l.label;
  }
  return l;
}

void init_cloud(OrganizedCloud& c, const Header& h, const Layout& l) {
  c.width = static_cast<int>(h.width);
  c.height = static_cast<int>(h.height);
  c.points.assign(h.points, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  if (l.rgb >= 0) c.colors.assign(h.points, {0, 0, 0});
  if (l.label >= 0) c.labels.assign(h.points, 0);
}

// Decodes point i whose field k starts at field_ptr(k). False when its label does not fit 32 bits.
template <class FieldPtr>
bool decode_point(OrganizedCloud& c, const Header& h, const Layout& l, std::size_t i, FieldPtr field_ptr) {
  c.points[i] = {load<float>(field_ptr(l.x)), load<float>(field_ptr(l.y)), load<float>(field_ptr(l.z))};
  if (l.rgb >= 0) {
    const std::uint32_t v = load<std::uint32_t>(field_ptr(l.rgb));
    c.colors[i] = {static_cast<std::uint8_t>(v >> 16), static_cast<std::uint8_t>(v >> 8), static_cast<std::uint8_t>(v)};
  }
  if (l.label >= 0) {
    auto v = load_label(field_ptr(l.label), h.fields[l.label].size, h.fields[l.label].type);
    if (!v) return false;
    c.labels[i] = *v;
  }
  return true;
}

Error label_error(std::string_view name, std::int64_t offset, std::size_t i) {
  return pcd_error(name, 0, offset, "label", "point " + std::to_string(i) + ": the label does not fit 32 bits");
}

Status parse_ascii(OrganizedCloud& c, const Header& h, const Layout& l, std::string_view bytes, std::string_view name) {
  std::size_t columns = 0;
  std::vector<std::size_t> first_column(h.fields.size());
  for (std::size_t k = 0; k < h.fields.size(); ++k) {
    first_column[k] = columns;
    columns += h.fields[k].count;
  }
  std::vector<double> row;  // sized at the first row: COUNT may claim more columns than the file holds
  std::size_t pos = h.data_offset;
  std::int64_t line_no = h.data_line - 1;
  std::size_t i = 0;
  while (i < h.points) {
    if (pos >= bytes.size())
      return pcd_error(name, line_no, -1, "data", "POINTS says " + std::to_string(h.points) + " but the file ends after " + std::to_string(i) + " rows");
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos) end = bytes.size();
    std::string_view line = bytes.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    auto tok = split_ws(line);
    if (tok.empty()) continue;
    auto not_u32 = [&](std::size_t k, int field) {
      return pcd_error(name, line_no, -1, "data", "column " + std::to_string(k + 1) + " (" + h.fields[field].name + "): '" +
                                                      printable(tok[k]) + "' is not a 32-bit integer");
    };
    if (tok.size() != columns)
      return pcd_error(name, line_no, -1, "data", "expected " + std::to_string(columns) + " values, found " + std::to_string(tok.size()));
    row.resize(columns);
    for (std::size_t k = 0; k < columns; ++k) {
      std::string_view t = tok[k];
      double v = 0;
      auto r = std::from_chars(t.data(), t.data() + t.size(), v);
      if (r.ec == std::errc::result_out_of_range) {
        v = t.front() == '-' ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
      } else if (r.ec != std::errc() || r.ptr != t.data() + t.size()) {
        std::size_t f = 0;
        while (f + 1 < first_column.size() && first_column[f + 1] <= k) ++f;
        return pcd_error(name, line_no, -1, "data", "column " + std::to_string(k + 1) + " (" + h.fields[f].name + "): '" + printable(t) + "' is not a number");
      }
      row[k] = v;
    }
    c.points[i] = {static_cast<float>(row[first_column[l.x]]), static_cast<float>(row[first_column[l.y]]),
                   static_cast<float>(row[first_column[l.z]])};
    if (l.rgb >= 0) {
      const double d = row[first_column[l.rgb]];
      std::uint32_t v = 0;
      if (h.fields[l.rgb].type == 'F') {
        const float f = static_cast<float>(d);
        std::memcpy(&v, &f, 4);  // PCL writes the packed float's value
      } else if (auto u = ascii_u32(d)) {
        v = *u;
      } else {
        return not_u32(first_column[l.rgb], l.rgb);
      }
      c.colors[i] = {static_cast<std::uint8_t>(v >> 16), static_cast<std::uint8_t>(v >> 8), static_cast<std::uint8_t>(v)};
    }
    if (l.label >= 0) {
      auto v = ascii_u32(row[first_column[l.label]]);
      if (!v) return not_u32(first_column[l.label], l.label);
      c.labels[i] = *v;
    }
    ++i;
  }
  return Status{};
}

}  // namespace

std::size_t OrganizedCloud::valid_count() const {
  std::size_t n = 0;
  for (const auto& p : points) n += std::isfinite(p.z()) ? 1 : 0;
  return n;
}

Result<PcdEncoding> parse_pcd_encoding(std::string_view text) {
  if (text == "ascii") return PcdEncoding::kAscii;
  if (text == "binary") return PcdEncoding::kBinary;
  if (text == "binary_compressed") return PcdEncoding::kBinaryCompressed;
  return make_error("'" + std::string(text) + "' is not ascii, binary or binary_compressed");
}

std::string_view to_string(PcdEncoding encoding) {
  switch (encoding) {
    case PcdEncoding::kAscii: return "ascii";
    case PcdEncoding::kBinary: return "binary";
    case PcdEncoding::kBinaryCompressed: return "binary_compressed";
  }
  return "?";
}

Result<OrganizedCloud> parse_pcd(std::string_view bytes, std::string_view name, const PcdReadLimits& limits) {
  auto hr = parse_header(bytes, name);
  if (!hr) return hr.error();
  const Header& h = *hr;
  if (h.points > limits.max_points)
    return pcd_error(name, 0, -1, "POINTS", std::to_string(h.points) + " points is above the limit of " + std::to_string(limits.max_points));
  if (h.width > static_cast<std::uint64_t>(std::numeric_limits<int>::max()) ||
      h.height > static_cast<std::uint64_t>(std::numeric_limits<int>::max()))
    return pcd_error(name, 0, -1, "WIDTH", "too large");
  const std::size_t available = bytes.size() - h.data_offset;
  const auto data_at = static_cast<std::int64_t>(h.data_offset);
  const Layout l = layout_of(h);
  OrganizedCloud c;
  switch (h.encoding) {
    case PcdEncoding::kAscii: {
      // Every value needs at least one character and one separator: check before allocating
      // (small clouds are left to the row parser, whose messages name the line).
      std::size_t columns = 0;
      for (const auto& f : h.fields) columns += f.count;
      if (h.points > 1024 && h.points > (available + 1) / (2 * columns))
        return pcd_error(name, 0, data_at, "POINTS", std::to_string(h.points) + " points cannot fit in the " +
                                                         std::to_string(available) + " bytes of ascii data");
      init_cloud(c, h, l);
      if (auto s = parse_ascii(c, h, l, bytes, name); !s) return s.error();
      break;
    }
    case PcdEncoding::kBinary: {
      const std::uint64_t need = h.points * h.step;
      if (available < need)
        return pcd_error(name, 0, data_at, "data", "truncated: binary data is " + std::to_string(available) + " bytes, POINTS " +
                                                       std::to_string(h.points) + " x " + std::to_string(h.step) + " B needs " + std::to_string(need));
      init_cloud(c, h, l);
      const char* base = bytes.data() + h.data_offset;
      for (std::size_t i = 0; i < h.points; ++i) {
        const char* p = base + i * h.step;
        if (!decode_point(c, h, l, i, [&](int k) { return p + h.fields[k].offset; }))
          return label_error(name, data_at + static_cast<std::int64_t>(i * h.step + h.fields[l.label].offset), i);
      }
      break;
    }
    case PcdEncoding::kBinaryCompressed: {
      if (available < 8)
        return pcd_error(name, 0, data_at, "data", "truncated: binary_compressed data needs an 8-byte size header, found " + std::to_string(available) + " bytes");
      const std::uint32_t compressed = load<std::uint32_t>(bytes.data() + h.data_offset);
      const std::uint32_t uncompressed = load<std::uint32_t>(bytes.data() + h.data_offset + 4);
      const std::uint64_t need = h.points * h.step;
      if (uncompressed != need)
        return pcd_error(name, 0, data_at + 4, "data", "uncompressed size " + std::to_string(uncompressed) + " != POINTS " +
                                                           std::to_string(h.points) + " x " + std::to_string(h.step) + " B = " + std::to_string(need));
      if (compressed > available - 8)
        return pcd_error(name, 0, data_at, "data", "truncated: compressed size " + std::to_string(compressed) + " but only " +
                                                       std::to_string(available - 8) + " bytes follow");
      // LZF expands at most 88 times (a 3-byte back reference copies 264 bytes): check before
      // allocating what the header claims.
      if (need > 88 * std::uint64_t{compressed})
        return pcd_error(name, 0, data_at + 8, "data", "corrupt LZF payload (" + std::to_string(compressed) + " bytes do not decode to " +
                                                           std::to_string(need) + ")");
      std::string planes(need, '\0');
      if (need > 0 && !bounded_lzf_decompress(reinterpret_cast<const unsigned char*>(bytes.data() + h.data_offset + 8), compressed,
                                      reinterpret_cast<unsigned char*>(planes.data()), need))
        return pcd_error(name, 0, data_at + 8, "data", "corrupt LZF payload (" + std::to_string(compressed) + " bytes do not decode to " +
                                                           std::to_string(need) + ")");
      init_cloud(c, h, l);
      // PCL stores each field as one plane: all points' x, then all y, ...
      std::vector<std::size_t> plane(h.fields.size());
      std::size_t off = 0;
      for (std::size_t k = 0; k < h.fields.size(); ++k) {
        plane[k] = off;
        off += h.points * h.fields[k].size * h.fields[k].count;
      }
      for (std::size_t i = 0; i < h.points; ++i)
        if (!decode_point(c, h, l, i, [&](int k) {
              return planes.data() + plane[k] + i * static_cast<std::size_t>(h.fields[k].size) * h.fields[k].count;
            }))
          return label_error(name, data_at + 8, i);
      break;
    }
  }
  return c;
}

Result<OrganizedCloud> read_pcd(const std::filesystem::path& path, const PcdReadLimits& limits) {
  auto bytes = read_input(path, "a PCD file");
  if (!bytes) return bytes.error();
  return parse_pcd(*bytes, path.string(), limits);
}

std::string format_pcd(const OrganizedCloud& cloud, PcdEncoding encoding) {
  const bool rgb = cloud.has_colors(), label = cloud.has_labels();
  const std::size_t n = cloud.size();
  std::ostringstream head;
  head << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z" << (rgb ? " rgb" : "") << (label ? " label" : "")
       << "\nSIZE 4 4 4" << (rgb ? " 4" : "") << (label ? " 4" : "") << "\nTYPE F F F" << (rgb ? " F" : "") << (label ? " U" : "")
       << "\nCOUNT 1 1 1" << (rgb ? " 1" : "") << (label ? " 1" : "") << "\nWIDTH " << cloud.width << "\nHEIGHT " << cloud.height
       << "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n << "\nDATA " << to_string(encoding) << "\n";
  std::string out = head.str();
  auto packed = [&](std::size_t i) {
    const auto& c = cloud.colors[i];
    return (std::uint32_t{c[0]} << 16) | (std::uint32_t{c[1]} << 8) | std::uint32_t{c[2]};
  };
  if (encoding == PcdEncoding::kAscii) {
    char buf[64];
    for (std::size_t i = 0; i < n; ++i) {
      for (int k = 0; k < 3; ++k) {
        const float v = cloud.points[i][k];
        if (k) out += ' ';
        if (!std::isfinite(v)) {
          out += "nan";
        } else {
          auto r = std::to_chars(buf, buf + sizeof buf, v);
          out.append(buf, r.ptr);
        }
      }
      if (rgb) {
        std::uint32_t v = packed(i);
        float f;
        std::memcpy(&f, &v, 4);
        auto r = std::to_chars(buf, buf + sizeof buf, f);
        out += ' ';
        out.append(buf, r.ptr);
      }
      if (label) out += ' ' + std::to_string(cloud.labels[i]);
      out += '\n';
    }
    return out;
  }
  const std::size_t step = 12 + (rgb ? 4 : 0) + (label ? 4 : 0);
  std::string data(n * step, '\0');
  auto put = [&](std::size_t at, const void* p) { std::memcpy(data.data() + at, p, 4); };
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t c = rgb ? packed(i) : 0;
    const std::uint32_t lab = label ? cloud.labels[i] : 0;
    if (encoding == PcdEncoding::kBinary) {
      std::size_t at = i * step;
      for (int k = 0; k < 3; ++k, at += 4) put(at, &cloud.points[i][k]);
      if (rgb) put(at, &c), at += 4;
      if (label) put(at, &lab);
    } else {  // planes, as PCL's writeBinaryCompressed
      for (int k = 0; k < 3; ++k) put(k * n * 4 + i * 4, &cloud.points[i][k]);
      if (rgb) put(3 * n * 4 + i * 4, &c);
      if (label) put((rgb ? 4 : 3) * n * 4 + i * 4, &lab);
    }
  }
  if (encoding == PcdEncoding::kBinary) return out + data;
  std::string packed_data(data.size() + data.size() / 2 + 64, '\0');
  unsigned int size = data.empty() ? 0
                                   : lzf_compress(data.data(), static_cast<unsigned>(data.size()), packed_data.data(),
                                                  static_cast<unsigned>(packed_data.size()));
  if (size == 0 && !data.empty()) {  // incompressible: literal runs are valid LZF
    packed_data.clear();
    for (std::size_t i = 0; i < data.size(); i += 32) {
      const std::size_t len = std::min<std::size_t>(32, data.size() - i);
      packed_data += static_cast<char>(len - 1);
      packed_data.append(data, i, len);
    }
    size = static_cast<unsigned>(packed_data.size());
  }
  const std::uint32_t sizes[2] = {size, static_cast<std::uint32_t>(data.size())};
  out.append(reinterpret_cast<const char*>(sizes), 8);
  out.append(packed_data.data(), size);
  return out;
}

Status write_pcd(const std::filesystem::path& path, const OrganizedCloud& cloud, PcdEncoding encoding) {
  return write_file_atomically(path, format_pcd(cloud, encoding));
}

}  // namespace imdial::grasp
