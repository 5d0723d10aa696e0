// The mapping file: control names and labels of a Label Studio project -> IM-Dial roles.
#include "imdial/converters/labelstudio.h"

#include <algorithm>
#include <charconv>

#include "imdial/formats/atomic_file.h"
#include "imdial/formats/input_file.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/formats/json_read.h"

namespace imdial::converters {
namespace {

Result<int> parse_round(std::string_view text, std::string_view whole) {
  int n = -1;
  auto r = std::from_chars(text.data(), text.data() + text.size(), n);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || n < 0)
    return make_error("bad round number in role '" + std::string(whole) + "'");
  return n;
}

}  // namespace

Result<BoxRole> parse_box_role(std::string_view text) {
  if (text == "target") return BoxRole{BoxRole::Kind::kTarget, 0};
  auto colon = text.find(':');
  if (colon != std::string_view::npos) {
    auto kind = text.substr(0, colon);
    auto n = parse_round(text.substr(colon + 1), text);
    if (!n) return n.error();
    if (kind == "candidate") return BoxRole{BoxRole::Kind::kCandidate, *n};
    if (kind == "ask") {
      if (*n < 1) return make_error("'" + std::string(text) + "': rounds of questions start at 1");
      return BoxRole{BoxRole::Kind::kAsk, *n};
    }
  }
  return make_error("unknown box role '" + std::string(text) + "' (expected candidate:N, ask:N or target)");
}

Result<TextRole> parse_text_role(std::string_view text) {
  if (text == "utterance") return TextRole{TextRole::Kind::kUtterance, 0};
  auto colon = text.find(':');
  if (colon != std::string_view::npos) {
    auto kind = text.substr(0, colon);
    auto n = parse_round(text.substr(colon + 1), text);
    if (!n) return n.error();
    if (*n >= 1 && kind == "question") return TextRole{TextRole::Kind::kQuestion, *n};
    if (*n >= 1 && kind == "answer") return TextRole{TextRole::Kind::kAnswer, *n};
  }
  return make_error("unknown text role '" + std::string(text) + "' (expected utterance, question:N or answer:N, N >= 1)");
}

std::string to_string(const BoxRole& role) {
  switch (role.kind) {
    case BoxRole::Kind::kTarget: return "target";
    case BoxRole::Kind::kAsk: return "ask:" + std::to_string(role.round);
    case BoxRole::Kind::kCandidate: return "candidate:" + std::to_string(role.round);
  }
  return {};
}

std::string to_string(const TextRole& role) {
  switch (role.kind) {
    case TextRole::Kind::kUtterance: return "utterance";
    case TextRole::Kind::kQuestion: return "question:" + std::to_string(role.round);
    case TextRole::Kind::kAnswer: return "answer:" + std::to_string(role.round);
  }
  return {};
}

const std::vector<BoxRole>* LabelStudioMapping::roles_of(std::string_view label) const {
  for (const auto& [l, roles] : labels)
    if (l == label) return &roles;
  return nullptr;
}

const TextRole* LabelStudioMapping::text_role_of(std::string_view control) const {
  for (const auto& [c, role] : texts)
    if (c == control) return &role;
  return nullptr;
}

const std::string* LabelStudioMapping::label_for(const std::vector<BoxRole>& want) const {
  for (const auto& entry : labels) {
    // (No structured binding here: clang 14 cannot capture one in a lambda.)
    const auto& roles = entry.second;
    if (roles.size() != want.size()) continue;
    if (std::all_of(want.begin(), want.end(),
                    [&](const BoxRole& r) { return std::find(roles.begin(), roles.end(), r) != roles.end(); }))
      return &entry.first;
  }
  return nullptr;
}

std::string LabelStudioMapping::text_control_for(const TextRole& role) const {
  for (const auto& [c, r] : texts)
    if (r == role) return c;
  return {};
}

Status LabelStudioMapping::check() const {
  if (image_key.empty()) return make_error("empty", "image.data_key");
  if (image_tag.empty()) return make_error("empty", "image.to_name");
  if (box_control.empty()) return make_error("empty", "boxes.from_name");
  if (labels.empty()) return make_error("no labels", "boxes.labels");
  bool has_target = false, has_utterance = false;
  for (const auto& [l, roles] : labels) {
    if (roles.empty()) return make_error("no roles", "boxes.labels." + l);
    for (const auto& r : roles) has_target |= r.kind == BoxRole::Kind::kTarget;
  }
  for (const auto& [c, r] : texts) has_utterance |= r.kind == TextRole::Kind::kUtterance;
  if (!has_target) return make_error("no label has the role 'target'", "boxes.labels");
  if (!has_utterance) return make_error("no text control has the role 'utterance'", "texts");
  if (!(iou_threshold > 0 && iou_threshold <= 1)) return make_error("must be in (0, 1]", "iou_threshold");
  if (cloud_format == CloudFormat::kDepth16Png && (!cloud_intrinsics || !cloud_depth_scale))
    return make_error("depth16-png needs intrinsics and depth_scale", "cloud");
  if (cloud_intrinsics)
    if (auto s = check_intrinsics(*cloud_intrinsics); !s) return make_error(s.error().message, "cloud.intrinsics");
  if (cloud_depth_scale && !(*cloud_depth_scale > 0)) return make_error("must be > 0", "cloud.depth_scale");
  return {};
}

const LabelStudioMapping& default_labelstudio_mapping() {
  static const LabelStudioMapping m = [] {
    LabelStudioMapping d;
    using K = BoxRole::Kind;
    d.labels = {{"R0", {{K::kCandidate, 0}}},
                {"R0_target", {{K::kCandidate, 0}, {K::kTarget, 0}}},
                {"Q1", {{K::kAsk, 1}}},
                {"R1", {{K::kCandidate, 1}}}};
    d.texts = {{"utterance", {TextRole::Kind::kUtterance, 0}},
               {"question1", {TextRole::Kind::kQuestion, 1}},
               {"answer1", {TextRole::Kind::kAnswer, 1}}};
    d.ignore = {"flag"};
    d.link_relations = {"same_object"};
    return d;
  }();
  return m;
}

namespace {

void read_mapping(FieldReader& r, JsonObject& o, LabelStudioMapping& m) {
  auto version = o.integer("imdial_labelstudio_mapping");
  if (o.valid() && version != 1)
    r.fail("imdial_labelstudio_mapping", "unsupported mapping version " + std::to_string(version) + " (expected 1)");
  if (auto e = o.get("image")) {
    JsonObject img = r.object(*e, "image");
    if (auto k = img.opt_string("data_key")) m.image_key = *k;
    if (auto k = img.opt_string("to_name")) m.image_tag = *k;
    img.no_other_keys();
  }
  {
    JsonObject boxes = o.object("boxes");
    if (auto k = boxes.opt_string("from_name")) m.box_control = *k;
    JsonObject labels = boxes.object("labels");
    if (labels.valid()) {
      for (auto field : labels.raw()) {
        const std::string path = labels.path_of(field.key);
        std::vector<std::string> names;
        std::string_view single;
        if (field.value.get(single) == simdjson::SUCCESS) names.emplace_back(single);
        else names = r.array(field.value, path).strings();
        std::vector<BoxRole> roles;
        for (const auto& n : names) {
          auto role = parse_box_role(n);
          if (!role) {
            r.fail(path, role.error().message);
            break;
          }
          roles.push_back(*role);
        }
        if (r.failed()) break;
        m.labels.emplace_back(std::string(field.key), std::move(roles));
      }
    }
    boxes.no_other_keys();
  }
  {
    JsonObject texts = o.object("texts");
    if (texts.valid()) {
      for (auto field : texts.raw()) {
        std::string role_text = r.string(field.value, texts.path_of(field.key));
        if (r.failed()) break;
        auto role = parse_text_role(role_text);
        if (!role) {
          r.fail(texts.path_of(field.key), role.error().message);
          break;
        }
        m.texts.emplace_back(std::string(field.key), *role);
      }
    }
  }
  if (auto e = o.get("category")) {
    if (e->is_null()) m.category_control.clear();
    else m.category_control = r.string(*e, "category");
  }
  if (auto e = o.get("ignore")) m.ignore = r.array(*e, "ignore").strings();
  if (auto e = o.get("link_relations")) m.link_relations = r.array(*e, "link_relations").strings();
  if (auto v = o.opt_number("iou_threshold")) m.iou_threshold = *v;
  if (auto v = o.opt_string("record_id_key")) m.record_id_key = *v;
  if (auto v = o.opt_string("split_key")) m.split_key = *v;
  if (auto e = o.get("cloud")) {
    if (e->is_null()) {
      m.cloud_key.clear();
    } else {
      JsonObject c = r.object(*e, "cloud");
      if (auto k = c.opt_string("data_key")) m.cloud_key = *k;
      if (auto f = c.opt_string("format")) {
        auto format = parse_cloud_format(*f);
        if (format) m.cloud_format = *format;
        else r.fail("cloud.format", format.error().message);
      }
      if (auto ie = c.get("intrinsics")) {
        JsonObject in = r.object(*ie, "cloud.intrinsics");
        m.cloud_intrinsics = read_intrinsics(in);
      }
      if (auto v = c.opt_number("depth_scale")) m.cloud_depth_scale = *v;
      c.no_other_keys();
    }
  }
  o.no_other_keys();
}

}  // namespace

Result<LabelStudioMapping> parse_labelstudio_mapping(std::string_view json, std::string_view file_name) {
  auto m = read_json_document<LabelStudioMapping>(json, file_name, read_mapping);
  if (!m) return m;
  if (auto s = m->check(); !s) {
    Error e = s.error();
    e.file = std::string(file_name);
    return e;
  }
  return m;
}

Result<LabelStudioMapping> read_labelstudio_mapping(const std::filesystem::path& path) {
  auto text = read_input(path, "a Label Studio mapping (JSON)", false);
  if (!text) return text.error();
  return parse_labelstudio_mapping(*text, path.string());
}

}  // namespace imdial::converters
