// Pictures of a scene: boxes drawn on the image and a caption band of text lines under it, for
// `imdial eval --viz`, `imdial run --draw` and `imdial replay --viz`. The images are OpenCV's
// (8-bit, 3 channels, BGR): the callers read them with image_codecs::imread or build them.
//
// Where the callers' pictures differ in a detail, the detail is an option and each caller passes
// what it has always drawn: changing it would change the bytes of their PNGs.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "imdial/formats/box.h"
#include "imdial/formats/colour.h"
#include "imdial/formats/error.h"

namespace imdial {

// Which pixels a Box's corners become.
enum class BoxPixels {
  kRoundedInclusive,    // (round x1, round y1) to (round x2, round y2), both drawn: eval --viz
  kRoundedHalfOpen,     // the same corners as a cv::Rect, its last row and column not drawn, an
                        // empty one not at all: run --draw
  kTruncatedInclusive,  // (int(x1), int(y1)) to (int(x2), int(y2)), both drawn: replay --viz
};

struct BoxStyle {
  Colour colour;
  int thickness = 1;
  bool antialiased = false;  // eval --viz smooths its boxes; run --draw and replay --viz do not
  BoxPixels pixels = BoxPixels::kRoundedInclusive;
};

// Draws the outline of `box` (in image pixels) on `image`. A halo is the same box drawn thicker
// in another colour first.
void draw_box(cv::Mat& image, const Box& box, const BoxStyle& style);

// Text with the left end of its baseline at (x, baseline). The font draws ASCII only.
void draw_text(cv::Mat& image, const std::string& text, int x, int baseline, double font_scale, Colour colour,
               bool antialiased = true);

struct CaptionLine {
  std::string text;
  Colour colour{20, 20, 20};
  bool wrap = false;  // break at spaces to fit the band (eval --viz wraps the dialogue's turns)
};

// The band's look. Defaults are run --draw's; eval --viz passes {0.5, 20, 8, 10, true}.
struct CaptionStyle {
  double font_scale = 0.45;
  int line_height = 18;      // baseline to baseline; the first baseline is one line under the image
  int left = 6;              // x of the text; a wrapped line keeps as far from the right edge
  int padding = 8;           // band rows beyond line_height per line
  bool ascii_only = false;   // fold every line to ASCII first (fold_to_ascii); eval --viz does
};

// A copy of `image` with a white band under it holding `lines`, one per row (a wrapped line may
// take several).
cv::Mat with_caption_band(const cv::Mat& image, const std::vector<CaptionLine>& lines, const CaptionStyle& style = {});

// Drops UTF-8 continuation bytes and turns every other byte outside printable ASCII into '?':
// one '?' per non-ASCII character, as the font cannot draw them.
std::string fold_to_ascii(std::string_view text);

// Encodes `image` as PNG and writes it atomically; errors name `path`.
Status write_png(const cv::Mat& image, const std::filesystem::path& path);

}  // namespace imdial
