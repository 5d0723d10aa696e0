#include "imdial/formats/box.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "imdial/formats/json.h"
#include "imdial/formats/text.h"

namespace imdial {

Overlap overlap(const Box& a, const Box& b) {
  return {std::min(a.x2, b.x2) - std::max(a.x1, b.x1), std::min(a.y2, b.y2) - std::max(a.y1, b.y1)};
}

double iou(const Box& a, const Box& b) {
  const Overlap o = overlap(a, b);
  const double inter = std::max(o.width, 0.0) * std::max(o.height, 0.0);
  return inter / (a.area() + b.area() - inter + 1e-6);
}

Box clip(const Box& box, Size size) {
  auto cx = [&](double v) { return std::clamp(v, 0.0, static_cast<double>(size.width)); };
  auto cy = [&](double v) { return std::clamp(v, 0.0, static_cast<double>(size.height)); };
  return {cx(box.x1), cy(box.y1), cx(box.x2), cy(box.y2)};
}

bool inside_image(const Box& box, Size size) {
  auto in = [](double v, int extent) { return v >= 0 && v <= extent; };
  return in(box.x1, size.width) && in(box.x2, size.width) && in(box.y1, size.height) && in(box.y2, size.height);
}

std::optional<BoxFault> box_fault(const Box& box, Size size) {
  auto num = [](double v) {
    std::string s;
    append_json_number(s, v);
    return s;
  };
  if (box.x1 > box.x2) return BoxFault{true, "inverted (x1 " + num(box.x1) + " > x2 " + num(box.x2) + ")"};
  if (box.y1 > box.y2) return BoxFault{true, "inverted (y1 " + num(box.y1) + " > y2 " + num(box.y2) + ")"};
  const std::string image = "the " + std::to_string(size.width) + "x" + std::to_string(size.height) + " image";
  auto out = [&](const char* name, double v, int extent) -> std::optional<BoxFault> {
    if (v < 0) return BoxFault{false, "reaches outside " + image + " (" + name + " " + num(v) + " < 0)"};
    if (v > extent)
      return BoxFault{false, "reaches outside " + image + " (" + name + " " + num(v) + " > " + std::to_string(extent) + ")"};
    return std::nullopt;
  };
  if (auto f = out("x1", box.x1, size.width)) return f;
  if (auto f = out("y1", box.y1, size.height)) return f;
  if (auto f = out("x2", box.x2, size.width)) return f;
  if (auto f = out("y2", box.y2, size.height)) return f;
  return std::nullopt;
}

std::string describe_box_fault(const Box& box, const BoxFault& fault) {
  return "box " + to_string(box) + ": " + fault.message + (fault.inverted ? "" : " (--clip clips it to the image)");
}

Box rescale(const Box& box, Size from, Size to) {
  const double sx = static_cast<double>(to.width) / from.width;
  const double sy = static_cast<double>(to.height) / from.height;
  return {box.x1 * sx, box.y1 * sy, box.x2 * sx, box.y2 * sy};
}

Box enclose_rotated(double x, double y, double w, double h, double degrees) {
  const double t = degrees * std::numbers::pi / 180.0;
  const double c = std::cos(t), s = std::sin(t);
  // Corners: P0 = (x, y); P1 = P0 + w (c, s); P3 = P0 + h (-s, c); P2 = P1 + P3 - P0.
  const double xs[4] = {x, x + w * c, x + w * c - h * s, x - h * s};
  const double ys[4] = {y, y + w * s, y + w * s + h * c, y + h * c};
  return {*std::min_element(xs, xs + 4), *std::min_element(ys, ys + 4),
          *std::max_element(xs, xs + 4), *std::max_element(ys, ys + 4)};
}

std::string to_string(const Box& box) {
  std::string out;
  for (int i = 0; i < 4; ++i) {
    if (i) out += ',';
    append_json_number(out, box.corners()[i]);
  }
  return out;
}

Result<Box> box_from_text(std::string_view text) {
  const auto n = split_four_numbers(text);
  if (!n) return make_error("'" + std::string(text) + "' is not a box x1,y1,x2,y2");
  const auto& v = n->values;
  for (int i = 0; i < 4; ++i)
    if (!std::isfinite(v[i])) return make_error("coordinate " + std::string(n->tokens[i]) + " is not a finite number");
  return Box{v[0], v[1], v[2], v[3]};
}

}  // namespace imdial
