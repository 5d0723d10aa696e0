// imdial quantize / dequantize: one box or a whole dataset.
#include <filesystem>
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/formats/json.h"
#include "imdial/formats/quantize.h"

namespace imdial::tools {
namespace {

struct QuantArgs {
  std::string input;
  std::filesystem::path output;
  std::string size;
  int bins = 1000;
  std::string mode = "round";
  OutputFormat format = OutputFormat::kText;
};

void add_common(CLI::App& app, QuantArgs& a, bool with_mode) {
  app.add_option("-o,--output", a.output, "output dataset (dataset mode)");
  app.add_option("--size", a.size, "image size WIDTHxHEIGHT (single-box mode)");
  app.add_option("--bins", a.bins, "number of bins (default 1000)");
  if (with_mode) app.add_option("--mode", a.mode, "round (default) or floor (the reference VG training files)");
  add_format_option(app, a.format);
}

int dataset_mode(const QuantArgs& a, const std::function<Status(Record&)>& fn) {
  if (a.output.empty()) return report_error(make_error("dataset mode needs -o OUTPUT", "-o"));
  if (!a.size.empty()) return report_error(make_error("--size is for a single box; a dataset uses each record's image size", "--size"));
  std::size_t n = 0;
  Progress progress("records");
  auto errors = map_imdial_file(a.input, a.output, fn, &n, [&](std::size_t done) { progress.update(done); });
  if (!errors.empty()) return report_errors(errors);
  if (a.format == OutputFormat::kJson) {
    JsonWriter w;
    w.begin_object().key("records").value(static_cast<std::int64_t>(n)).key("output").value(a.output.string()).end_object();
    std::cout << w.str() << '\n';
  } else {
    std::cout << "wrote " << n << " records to " << a.output.string() << '\n';
  }
  return 0;
}

}  // namespace

int run_quantize(int argc, char** argv) {
  QuantArgs a;
  auto app_ptr = make_app("quantize",
                          "Quantise a box x1,y1,x2,y2 (pixels) to <bin_k> tokens, or add the quantised view "
                          "(regions[].bins, quant) to every record of a dataset.");
  CLI::App& app = *app_ptr;
  app.add_option("input", a.input, "x1,y1,x2,y2, or an IM-Dial dataset file")->required();
  add_common(app, a, true);
  if (int rc = parse(app, argc, argv); rc >= 0) return rc;
  Quantizer q;
  q.bins = a.bins;
  auto mode = parse_quant_mode(a.mode);
  if (!mode) return report_error(make_error(mode.error().message, "--mode"));
  q.mode = *mode;
  if (auto s = q.check(); !s) return report_error(make_error(s.error().message, "--bins"));

  if (std::filesystem::is_regular_file(a.input)) {
    return dataset_mode(a, [&](Record& r) {
      add_quantized_view(r, q);
      return Status{};
    });
  }
  auto box = parse_box(a.input);
  if (!box) return report_error(make_error("'" + a.input + "' is neither a file nor a box x1,y1,x2,y2"));
  if (a.size.empty()) return report_error(make_error("a single box needs --size WIDTHxHEIGHT", "--size"));
  auto size = parse_size(a.size);
  if (!size) return report_error(size.error());
  const auto k = q.to_bins(*box, *size);
  if (a.format == OutputFormat::kJson) {
    JsonWriter w;
    w.begin_object().key("tokens").value(q.to_tokens(*box, *size)).key("bins").begin_array();
    for (int v : k) w.value(v);
    w.end_array().key("mode").value(to_string(q.mode)).key("num_bins").value(q.bins).end_object();
    std::cout << w.str() << '\n';
  } else {
    std::cout << q.to_tokens(*box, *size) << '\n';
  }
  return 0;
}

int run_dequantize(int argc, char** argv) {
  QuantArgs a;
  auto app_ptr = make_app("dequantize",
                          "Turn \"<bin_a> <bin_b> <bin_c> <bin_d>\" (or a,b,c,d) back into a box in pixels, or "
                          "replace every region's box of a dataset by its dequantised bins.");
  CLI::App& app = *app_ptr;
  app.add_option("input", a.input, "4 bin tokens, 4 comma-separated bins, or an IM-Dial dataset file")->required();
  add_common(app, a, false);
  if (int rc = parse(app, argc, argv); rc >= 0) return rc;
  if (std::filesystem::is_regular_file(a.input)) return dataset_mode(a, apply_quantized_view);
  Quantizer q;
  q.bins = a.bins;
  if (auto s = q.check(); !s) return report_error(make_error(s.error().message, "--bins"));
  std::array<int, 4> k{};
  if (auto t = parse_bin_tokens(a.input, q.bins)) {
    k = *t;
  } else if (auto b = parse_box(a.input); b && b->x1 == static_cast<int>(b->x1)) {
    k = {static_cast<int>(b->x1), static_cast<int>(b->y1), static_cast<int>(b->x2), static_cast<int>(b->y2)};
    for (int v : k)
      if (v < 0 || v >= q.bins || v != static_cast<double>(v))
        return report_error(make_error("bin " + std::to_string(v) + " outside 0.." + std::to_string(q.bins - 1)));
  } else {
    return report_error(make_error(t.error().message + " (and '" + a.input + "' is not a file)"));
  }
  if (a.size.empty()) return report_error(make_error("bins need --size WIDTHxHEIGHT", "--size"));
  auto size = parse_size(a.size);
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
