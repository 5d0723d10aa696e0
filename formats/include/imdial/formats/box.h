// The one box type of imdial and its geometry. Boxes are axis-aligned, in pixels of the image they
// belong to, corners [x1, y1, x2, y2] with x to the right and y down (image frame, as OpenCV and
// Label Studio). IoU follows the reference implementation exactly (see ../../../REFERENCE notes in
// formats/IMDIAL.md): no +1 pixel, 1e-6 in the denominator, and a hit also needs a positive overlap.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "imdial/formats/error.h"

namespace imdial {

struct Size {
  int width = 0;
  int height = 0;
  friend bool operator==(const Size&, const Size&) = default;
};

struct Box {
  double x1 = 0, y1 = 0, x2 = 0, y2 = 0;

  double width() const { return x2 - x1; }
  double height() const { return y2 - y1; }
  // Area as the reference computes it: (x2 - x1) * (y2 - y1), which may be negative for an inverted box.
  double area() const { return width() * height(); }
  // x1 < x2 and y1 < y2.
  bool proper() const { return x1 < x2 && y1 < y2; }
  std::array<double, 4> corners() const { return {x1, y1, x2, y2}; }
  friend bool operator==(const Box&, const Box&) = default;
};

// Intersection width and height as the reference: min of bottom-right minus max of top-left
// (may be zero or negative when the boxes do not overlap).
struct Overlap {
  double width = 0;
  double height = 0;
};
Overlap overlap(const Box& a, const Box& b);

// inter / (area(a) + area(b) - inter + 1e-6), inter = max(w, 0) * max(h, 0).
double iou(const Box& a, const Box& b);

// The box clipped to [0, size.width] x [0, size.height].
Box clip(const Box& box, Size size);
// Every corner within [0, width] x [0, height]. Quantisation clamps a box that is not to the edge
// bins (quantize.h); the callers report it.
bool inside_image(const Box& box, Size size);

// What makes a box unusable as a region of an image of `size`, for the commands that use boxes
// (export, quantize, replay): "inverted (x1 300 > x2 200)" first, then "reaches outside the
// 640x480 image (x2 700 > 640)"; nullopt for a good box. Callers name the record and field, and
// `--clip` (where offered) clips an outside box instead. An inverted box is never clipped: which
// corner is wrong cannot be known.
struct BoxFault {
  bool inverted = false;
  std::string message;
};
std::optional<BoxFault> box_fault(const Box& box, Size size);
// "box B: FAULT", with the --clip hint when clipping would help: the one wording of a bad box.
std::string describe_box_fault(const Box& box, const BoxFault& fault);

// The same box in an image of another size (scale each axis by to / from).
Box rescale(const Box& box, Size from, Size to);

// The axis-aligned box enclosing a rectangle of size (w, h) whose top-left corner before rotation
// is (x, y), turned `degrees` clockwise on screen (y down) about that corner.
Box enclose_rotated(double x, double y, double w, double h, double degrees);

// "x1,y1,x2,y2" (shortest round-trip numbers).
std::string to_string(const Box& box);
// The inverse of to_string, for boxes given on a command line: four finite numbers separated by
// commas, nothing else ("'T' is not a box x1,y1,x2,y2", "coordinate nan is not a finite
// number"). Like the JSON reader (json_read.h), it does not check the corner order.
Result<Box> box_from_text(std::string_view text);

}  // namespace imdial
