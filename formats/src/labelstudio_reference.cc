// Label Studio's image references (labelstudio_reference.h; converters/LABELSTUDIO.md, "Image
// references").
#include "imdial/formats/labelstudio_reference.h"

#include <algorithm>

namespace imdial {

std::string url_decode(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '%' && i + 2 < text.size() && hex(text[i + 1]) >= 0 && hex(text[i + 2]) >= 0) {
      out += static_cast<char>(hex(text[i + 1]) * 16 + hex(text[i + 2]));
      i += 2;
    } else {
      out += text[i];
    }
  }
  return out;
}

namespace {

bool starts_with(std::string_view s, std::string_view p) { return s.substr(0, p.size()) == p; }

std::string basename_of(std::string_view path) {
  auto slash = path.find_last_of('/');
  return std::string(slash == std::string_view::npos ? path : path.substr(slash + 1));
}

// "1f2e3d4c-scene.png" -> "scene.png" (Label Studio's upload prefix, LS PR #1426).
std::string strip_upload_prefix(const std::string& name) {
  if (name.size() > 9 && name[8] == '-' &&
      std::all_of(name.begin(), name.begin() + 8, [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); }))
    return name.substr(9);
  return name;
}

struct Parsed {
  enum class Kind { kUpload, kLocalFiles, kBucket, kHttp, kPlain } kind = Kind::kPlain;
  std::string project;  // upload project id, or bucket
  std::string path;     // upload name, local path, bucket key, URL path, or the plain reference
};

Parsed parse_reference(std::string_view ref) {
  Parsed p;
  if (starts_with(ref, "/data/upload/")) {
    std::string_view rest = ref.substr(13);
    auto slash = rest.find('/');
    p.kind = Parsed::Kind::kUpload;
    if (slash != std::string_view::npos) {
      p.project = std::string(rest.substr(0, slash));
      rest = rest.substr(slash + 1);
    }
    p.path = url_decode(rest);
    return p;
  }
  if (auto d = ref.find("/data/local-files/"); d != std::string_view::npos) {
    auto q = ref.find("d=", d);
    if (q != std::string_view::npos) {
      std::string_view v = ref.substr(q + 2);
      if (auto amp = v.find('&'); amp != std::string_view::npos) v = v.substr(0, amp);
      p.kind = Parsed::Kind::kLocalFiles;
      p.path = url_decode(v);
      while (!p.path.empty() && p.path[0] == '/') p.path.erase(0, 1);
      return p;
    }
  }
  for (std::string_view scheme : {"s3://", "gs://", "azure-blob://", "gcs://"}) {
    if (starts_with(ref, scheme)) {
      std::string_view rest = ref.substr(scheme.size());
      auto slash = rest.find('/');
      p.kind = Parsed::Kind::kBucket;
      p.project = std::string(rest.substr(0, slash));
      p.path = slash == std::string_view::npos ? std::string() : url_decode(rest.substr(slash + 1));
      return p;
    }
  }
  for (std::string_view scheme : {"http://", "https://"}) {
    if (starts_with(ref, scheme)) {
      std::string_view rest = ref.substr(scheme.size());
      auto slash = rest.find('/');
      rest = slash == std::string_view::npos ? std::string_view() : rest.substr(slash + 1);
      if (auto q = rest.find_first_of("?#"); q != std::string_view::npos) rest = rest.substr(0, q);
      p.kind = Parsed::Kind::kHttp;
      p.path = url_decode(rest);
      return p;
    }
  }
  p.path = std::string(ref);
  return p;
}

}  // namespace

bool is_labelstudio_reference(std::string_view reference) { return parse_reference(reference).kind != Parsed::Kind::kPlain; }

std::string labelstudio_local_name(std::string_view reference) {
  Parsed p = parse_reference(reference);
  if (p.kind == Parsed::Kind::kUpload) return strip_upload_prefix(basename_of(p.path));
  return p.path;
}

std::vector<std::filesystem::path> labelstudio_image_candidates(std::string_view reference, const std::filesystem::path& dir) {
  Parsed p = parse_reference(reference);
  std::vector<std::string> rel;
  const std::string base = basename_of(p.path);
  switch (p.kind) {
    case Parsed::Kind::kUpload:
      if (!p.project.empty()) rel.push_back(p.project + "/" + p.path);
      rel.push_back(p.path);
      rel.push_back(strip_upload_prefix(base));
      break;
    case Parsed::Kind::kLocalFiles:
    case Parsed::Kind::kHttp:
      rel.push_back(p.path);
      rel.push_back(base);
      break;
    case Parsed::Kind::kBucket:
      rel.push_back(p.project + "/" + p.path);
      rel.push_back(p.path);
      rel.push_back(base);
      break;
    case Parsed::Kind::kPlain: {
      // An absolute path is tried as it is (first, below), then under the images folder: Label
      // Studio's own tests refer to images as "/image1".
      std::string under = p.path;
      under.erase(0, under.find_first_not_of('/'));
      rel.push_back(under);
      rel.push_back(base);
      break;
    }
  }
  // A name without an extension ("/image1") may be the file with one.
  if (!base.empty() && base.find('.') == std::string::npos)
    for (const char* ext : {".png", ".jpg", ".jpeg"}) rel.push_back(base + ext);
  std::vector<std::filesystem::path> out;
  if (p.kind == Parsed::Kind::kPlain && std::filesystem::path(p.path).is_absolute()) out.emplace_back(p.path);
  for (const std::string& r : rel) {
    if (r.empty()) continue;
    std::filesystem::path rp(r);
    // A reference never leaves the images folder (no "..", and no root: "%2Fetc" decodes to one).
    if (rp.has_root_path() || std::any_of(rp.begin(), rp.end(), [](const std::filesystem::path& c) { return c == ".."; }))
      continue;
    std::filesystem::path full = dir / rp;
    if (std::find(out.begin(), out.end(), full) == out.end()) out.push_back(full);
  }
  return out;
}

}  // namespace imdial
