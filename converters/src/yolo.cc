// IM-Dial -> a YOLO folder in the Ultralytics layout (converters/COCO.md): the labels detector
// trainers and FiftyOne's YOLOv5 importer read. Written into a staging folder beside `dir` and
// renamed into place, so a failed conversion leaves nothing behind.
#include <unistd.h>

#include <cstdio>
#include <map>
#include <random>
#include <set>
#include <tuple>

#include "imdial/converters/coco.h"
#include "imdial/formats/atomic_file.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/formats/media_paths.h"

namespace imdial::converters {
namespace {

std::string yolo_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6f", v);
  return buf;
}

// A YAML double-quoted scalar (category names may hold ':' or '#').
std::string yaml_quoted(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

struct StagedFolder {
  std::filesystem::path dir, staging;
  ~StagedFolder() {
    std::error_code ec;
    if (!staging.empty()) std::filesystem::remove_all(staging, ec);
  }
};

}  // namespace

Status write_yolo(const std::filesystem::path& dir_given, const std::vector<Record>& records, const FormatContext& ctx,
                  ConvertStats& stats) {
  // "out/" is the folder "out".
  const std::filesystem::path dir = dir_given.has_filename() ? dir_given : dir_given.parent_path();
  std::error_code ec;
  if (std::filesystem::exists(dir, ec)) {
    if (!std::filesystem::is_directory(dir, ec)) return file_error(dir.string(), "exists and is not a folder: yolo writes a folder");
    if (!std::filesystem::is_empty(dir, ec))
      return file_error(dir.string(), "exists and is not empty: yolo writes a new folder (remove it or choose another -o)");
  }
  const std::filesystem::path parent = std::filesystem::absolute(dir).parent_path();
  if (!std::filesystem::is_directory(parent, ec)) return file_error(dir.string(), "cannot write: folder " + parent.string() + " does not exist");

  // Classes: the categories by name; regions without one get the class "unlabelled".
  std::set<std::string> names;
  bool uncategorised = false;
  for (const Record& r : records)
    for (const Region& g : r.regions) {
      if (g.category.empty()) uncategorised = true;
      else names.insert(g.category);
    }
  std::vector<std::string> classes(names.begin(), names.end());
  if (uncategorised) classes.emplace_back(kNoCategory);
  std::map<std::string, std::size_t> class_of;
  for (std::size_t i = 0; i < classes.size(); ++i) class_of[classes[i]] = i;

  // Images per split, with every distinct region of their dialogues.
  struct Image {
    std::filesystem::path file;  // as it resolves
    int width = 0, height = 0;
    std::string name;  // under images/SPLIT (unique there)
    std::set<std::tuple<double, double, double, double, std::size_t>> boxes;
    std::vector<std::tuple<double, double, double, double, std::size_t>> order;  // first-seen order
  };
  std::map<Split, std::vector<Image>> splits;
  std::map<std::pair<Split, std::string>, std::size_t> index;  // (split, resolved file) -> image
  std::set<std::pair<Split, std::string>> stems_used;  // labels are named by stem: a.png and a.jpg collide
  std::size_t clipped = 0;
  const auto input = std::filesystem::absolute(ctx.input_path.empty() ? std::filesystem::path("x") : ctx.input_path);
  for (std::size_t i = 0; i < records.size(); ++i) {
    const Record& r = records[i];
    // The links must reach the images: a missing one (or a Label Studio reference) is an error.
    if (auto found = check_image_file(input, r, {}); !found) return at_line(found.error(), ctx.input_path.string(), 0);
    const std::filesystem::path file = real_path(image_path(input, r.image.file));
    auto key = std::make_pair(r.split, file.string());
    auto [it, added] = index.emplace(key, splits[r.split].size());
    if (added) {
      // Two images with one stem in a split: the later get "-2", "-3", ... (the first free).
      std::string stem = file.stem().string();
      for (int n = 2; !stems_used.emplace(r.split, stem).second; ++n) stem = file.stem().string() + "-" + std::to_string(n);
      Image im{file, r.image.width, r.image.height, stem + file.extension().string(), {}, {}};
      splits[r.split].push_back(std::move(im));
    }
    Image& im = splits[r.split][it->second];
    for (const Region& g : r.regions) {
      Box b = g.box;
      if (!inside_image(b, r.image.size())) {
        b = clip(b, r.image.size());
        ++clipped;
      }
      auto t = std::make_tuple(b.x1, b.y1, b.x2, b.y2, class_of[g.category.empty() ? std::string(kNoCategory) : g.category]);
      if (im.boxes.insert(t).second) im.order.push_back(t);
    }
  }
  if (clipped) stats.warnings.push_back(std::to_string(clipped) + " region boxes reach outside their image: clipped to it in the labels");
  stats.warnings.push_back("yolo keeps the boxes and their classes only: dialogues, candidates and targets are not in it");

  StagedFolder staged;
  staged.dir = dir;
  std::random_device rd;
  staged.staging = parent / ("." + dir.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
  // Errors name the place in -o's folder, not the staging folder that will never be seen.
  auto in_output = [&](const std::filesystem::path& p) {
    const std::filesystem::path rel = p.lexically_relative(staged.staging);
    return (rel.empty() || *rel.begin() == "..") ? p : dir / rel;
  };
  auto make = [&](const std::filesystem::path& p) -> Status {
    std::filesystem::create_directories(p, ec);
    if (ec) return file_error(in_output(p).string(), "cannot create folder: " + ec.message());
    return {};
  };
  auto write_text = [&](const std::filesystem::path& p, const std::string& text) -> Status {
    AtomicFile f;
    Status s = f.open(p);
    if (s) {
      f.stream() << text;
      s = f.commit();
    }
    if (!s) return file_error(in_output(p).string(), s.error().message);
    return {};
  };
  if (auto s = make(staged.staging); !s) return s;
  std::string yaml = "# IM-Dial as YOLO (imdial convert --to yolo; converters/COCO.md)\npath: .\n";
  for (auto& [split, images] : splits) {
    const std::string name(to_string(split));
    const std::string key = split == Split::kTrain ? "train" : split == Split::kVal ? "val"
                          : split == Split::kTestSeen ? "test" : name;
    yaml += key + ": images/" + name + "\n";
    if (auto s = make(staged.staging / "images" / name); !s) return s;
    if (auto s = make(staged.staging / "labels" / name); !s) return s;
    for (const Image& im : images) {
      const std::filesystem::path link = staged.staging / "images" / name / im.name;
      // Relative to where the link will be once the folder is in place.
      std::filesystem::create_symlink(path_from(std::filesystem::absolute(dir) / "images" / name, std::filesystem::absolute(im.file)), link, ec);
      if (ec) return file_error(in_output(link).string(), "cannot create link: " + ec.message());
      std::string labels;
      for (const auto& [x1, y1, x2, y2, cls] : im.order) {
        labels += std::to_string(cls) + " " + yolo_number((x1 + x2) / 2 / im.width) + " " + yolo_number((y1 + y2) / 2 / im.height) +
                  " " + yolo_number((x2 - x1) / im.width) + " " + yolo_number((y2 - y1) / im.height) + "\n";
      }
      const std::string stem = std::filesystem::path(im.name).stem().string();
      if (auto s = write_text(staged.staging / "labels" / name / (stem + ".txt"), labels); !s) return s;
    }
  }
  yaml += "names:\n";
  std::string classes_txt;
  for (std::size_t i = 0; i < classes.size(); ++i) {
    yaml += "  " + std::to_string(i) + ": " + yaml_quoted(classes[i]) + "\n";
    classes_txt += classes[i] + "\n";
  }
  if (auto s = write_text(staged.staging / "data.yaml", yaml); !s) return s;
  if (auto s = write_text(staged.staging / "classes.txt", classes_txt); !s) return s;
  if (std::filesystem::exists(dir, ec)) std::filesystem::remove(dir, ec);  // empty (checked above)
  std::filesystem::rename(staged.staging, dir, ec);
  if (ec) return file_error(dir.string(), "cannot move the finished folder into place: " + ec.message());
  staged.staging.clear();
  return {};
}

}  // namespace imdial::converters
