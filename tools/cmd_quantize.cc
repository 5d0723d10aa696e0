// imdial quantize / dequantize: one box or a whole dataset.
#include <cmath>
#include <filesystem>
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/formats/json.h"
#include "imdial/formats/quantize.h"
#include "imdial/formats/text.h"

namespace imdial::tools {
namespace {

struct QuantArgs {
  std::string input;
  std::filesystem::path output;
  std::string size;
  Quantizer quantizer;  // --bins, --mode
  std::string mode;     // parsed when given
  OutputFormat format = OutputFormat::kText;
  bool clip = false;  // quantize: clip boxes reaching outside the image instead of failing
};

// The command line quantize and dequantize share (--mode: quantize only). Returns -1 to carry
// on, else the exit code. --bins is checked by the caller: dequantizing a dataset ignores it.
int parse_quant_args(int argc, char** argv, CommandApp& app, std::string input_help, bool with_mode, QuantArgs& a) {
  app.add_option("input", a.input, std::move(input_help))->required();
  app.add_option("-o,--output", a.output, "output dataset (dataset mode)");
  app.add_option("--size", a.size, "image size WIDTHxHEIGHT (single-box mode)");
  add_option_with_default(app, "--bins", a.quantizer.bins, "number of bins (default {})");
  if (with_mode) {
    app.add_option("--mode", a.mode,
                   choices_help("round (default) or floor (the reference VG training files)", a.quantizer.mode, parse_quant_mode));
    app.add_flag("--clip", a.clip,
                 "clip a box that reaches outside the image to it, and say so (default: an error; an inverted box is "
                 "always one)");
  }
  add_format_option(app, a.format);
  if (int rc = parse(app, argc, argv); rc >= 0) return rc;
  return with_mode ? parse_if_given(app, "--mode", a.mode, parse_quant_mode, a.quantizer.mode) : -1;
}

// Exit code 2 for a bad --bins, else -1.
int check_bins(const Quantizer& q) {
  if (auto s = q.check(); !s) return report_error(make_error(s.error().message, "--bins"));
  return -1;
}

// The single box's image size, from --size.
Result<Size> single_box_size(const QuantArgs& a, const char* missing) {
  if (a.size.empty()) return make_error(missing, "--size");
  return parse_size(a.size);
}

int dataset_mode(const QuantArgs& a, const std::function<Status(Record&)>& fn) {
  if (a.output.empty()) return report_error(make_error("dataset mode needs -o OUTPUT", "-o"));
  if (!a.size.empty()) return report_error(make_error("--size is for a single box; a dataset uses each record's image size", "--size"));
  std::size_t n = 0;
  Progress progress("records");
  auto errors = map_imdial_file(a.input, a.output, fn, &n, [&](std::size_t done) { progress.update(done); });
  if (!errors.empty()) return report_errors(errors);
  print_records_written(n, a.output, a.format);
  return 0;
}

// "a,b,c,d" as four bins: every field an integer in 0..bins-1. Empty when `text` is not four
// comma-separated numbers at all.
std::optional<Result<std::array<int, 4>>> parse_bin_list(std::string_view text, int bins) {
  auto numbers = split_four_numbers(text);
  if (!numbers) return std::nullopt;
  std::array<int, 4> k{};
  for (int i = 0; i < 4; ++i) {
    const double v = numbers->values[i];
    const std::string token(numbers->tokens[i]);
    if (!(v == std::floor(v))) return make_error("bin " + token + " is not an integer");
    if (v < 0 || v >= bins) return make_error("bin " + token + " outside 0.." + std::to_string(bins - 1));
    k[i] = static_cast<int>(v);
  }
  return k;
}

}  // namespace

int run_quantize(int argc, char** argv) {
  QuantArgs a;
  CommandApp app("quantize",
                 "Quantise a box x1,y1,x2,y2 (pixels) to <bin_k> tokens, or add the quantised view "
                 "(regions[].bins, quant) to every record of a dataset.");
  if (int rc = parse_quant_args(argc, argv, app, "x1,y1,x2,y2, or an IM-Dial dataset file", true, a); rc >= 0) return rc;
  const Quantizer& q = a.quantizer;
  if (int rc = check_bins(q); rc >= 0) return rc;

  if (std::filesystem::is_regular_file(a.input)) {
    // A box outside its image would get the edge bins (the reference writes bins past 999): an
    // error naming the record and field, or with --clip clipped first and counted.
    std::size_t clipped = 0;
    const int rc = dataset_mode(a, [&](Record& r) {
      auto errors = check_region_boxes(r, a.clip, clipped);
      if (!errors.empty()) return Status(std::move(errors.front()));
      add_quantized_view(r, q);
      return Status{};
    });
    if (rc == 0 && clipped) report_warnings({plural(clipped, "region box", "region boxes") + " clipped to their image (--clip)"});
    return rc;
  }
  if (!split_four_numbers(a.input))
    return report_error(make_error("'" + a.input + "' is neither a file nor a box x1,y1,x2,y2"));
  // A NaN or infinite corner has no bin (and cast to int it is undefined).
  const auto parsed = box_from_text(a.input);
  if (!parsed) return report_error(parsed.error());
  const Box given = *parsed;
  auto size = single_box_size(a, "a single box needs --size WIDTHxHEIGHT");
  if (!size) return report_error(size.error());
  Box box = given;
  const auto fault = box_fault(box, *size);
  if (fault && (!a.clip || fault->inverted))
    return report_error(make_error(describe_box_fault(box, *fault), "BOX"));
  const bool clamped = fault.has_value();
  if (clamped) {
    box = clip(box, *size);
    report_warnings({"box " + to_string(given) + " " + fault->message + ": clipped to " + to_string(box) + " (--clip)"});
  }
  const auto k = q.to_bins(box, *size);
  if (a.format == OutputFormat::kJson) {
    JsonWriter w;
    w.begin_object().key("tokens").value(q.to_tokens(box, *size)).key("bins").begin_array();
    for (int v : k) w.value(v);
    w.end_array().key("mode").value(to_string(q.mode)).key("num_bins").value(q.bins).key("clipped").value(clamped).end_object();
    std::cout << w.str() << '\n';
  } else {
    std::cout << q.to_tokens(box, *size) << '\n';
  }
  return 0;
}

int run_dequantize(int argc, char** argv) {
  QuantArgs a;
  CommandApp app("dequantize",
                 "Turn \"<bin_a> <bin_b> <bin_c> <bin_d>\" (or a,b,c,d) back into a box in pixels, or "
                 "replace every region's box of a dataset by its dequantised bins.");
  if (int rc = parse_quant_args(argc, argv, app, "4 bin tokens, 4 comma-separated bins, or an IM-Dial dataset file", false, a);
      rc >= 0)
    return rc;
  if (std::filesystem::is_regular_file(a.input)) return dataset_mode(a, apply_quantized_view);
  const Quantizer& q = a.quantizer;
  if (int rc = check_bins(q); rc >= 0) return rc;
  std::array<int, 4> k{};
  if (auto t = parse_bin_tokens(a.input, q.bins)) {
    k = *t;
  } else if (auto list = parse_bin_list(a.input, q.bins)) {
    if (!*list) return report_error(list->error());
    k = **list;
  } else {
    return report_error(make_error(t.error().message + " (and '" + a.input + "' is not a file)"));
  }
  auto size = single_box_size(a, "bins need --size WIDTHxHEIGHT");
  if (!size) return report_error(size.error());
  const Box box = q.from_bins(k, *size);
  if (a.format == OutputFormat::kJson) {
    JsonWriter w;
    w.begin_object().key("box").value(box).end_object();
    std::cout << w.str() << '\n';
  } else {
    std::cout << to_string(box) << '\n';
  }
  return 0;
}

}  // namespace imdial::tools
