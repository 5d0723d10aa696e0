// The report's renderings but latex (render_latex.cc). Text and md are for people (counts beside every percentage),
// csv and json for programs (every number, shortest round-trip form), latex for the paper.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "imdial/eval/evaluate.h"
#include "render_internal.h"
#include "imdial/formats/json.h"
#include "imdial/formats/record.h"

namespace imdial::eval {
namespace internal {

std::string fixed(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string tau_str(double tau) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", tau);
  return buf;
}

std::string rule_text(HitRule r) {
  return r == HitRule::kPaper ? "IoU > 0.5 (paper)" : "IoU >= 0.5 with overlap (reference code)";
}

// The scoring settings, printed in every report: the hit rule of Acc@tau and the upper bound,
// the efficiency rule, and the IoU arithmetic (eval/README.md, "Settings").
std::string iou_text(IouArithmetic a) {
  return a == IouArithmetic::kFloat32 ? "IoU in float32 (the reference's arithmetic)" : "IoU in double (--iou double)";
}
std::string scoring_text(const Report& rep) {
  return "hit: IoU >= tau with overlap (reference code); " + iou_text(rep.iou) + "; dialogue end: " +
         rule_text(rep.efficiency);
}

}  // namespace internal
namespace {

using namespace internal;

std::string num(double v) {
  if (!std::isfinite(v)) return "";
  std::string s;
  append_json_number(s, v);
  return s;
}

std::string pct(double v) { return std::isfinite(v) ? fixed(100 * v, 1) + "%" : "-"; }

std::string interval_pct(const Interval& i) {
  if (!std::isfinite(i.low)) return "[-]";
  return "[" + fixed(100 * i.low, 1) + ", " + fixed(100 * i.high, 1) + "]";
}

std::string interval_fixed(const Interval& i, int d) {
  if (!std::isfinite(i.low)) return "[-]";
  return "[" + fixed(i.low, d) + ", " + fixed(i.high, d) + "]";
}

std::string count_cell(const Count& c) {
  std::string s = std::to_string(c.k) + "/" + std::to_string(c.n) + " " + pct(c.rate()) + " " + interval_pct(c.wilson);
  if (c.bootstrap) s += " boot " + interval_pct(*c.bootstrap);
  return s;
}

std::string p_str(double p) {
  if (!std::isfinite(p)) return "-";
  char buf[32];
  if (p < 1e-4) std::snprintf(buf, sizeof buf, "%.2e", p);
  else std::snprintf(buf, sizeof buf, "%.4f", p);
  return buf;
}

// A table rendered as aligned text or as markdown.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  std::string render(bool markdown) const {
    std::vector<std::size_t> w(header.size());
    for (std::size_t i = 0; i < header.size(); ++i) w[i] = header[i].size();
    for (const auto& r : rows)
      for (std::size_t i = 0; i < r.size(); ++i) w[i] = std::max(w[i], r[i].size());
    std::string out;
    auto line = [&](const std::vector<std::string>& cells) {
      if (markdown) out += "| ";
      for (std::size_t i = 0; i < cells.size(); ++i) {
        out += cells[i];
        const bool last = i + 1 == cells.size();
        if (!last || markdown) out.append(w[i] - cells[i].size(), ' ');
        if (!last) out += markdown ? " | " : "  ";
      }
      if (markdown) out += " |";
      out += '\n';
    };
    line(header);
    if (markdown) {
      out += "|";
      for (std::size_t i = 0; i < header.size(); ++i) out += std::string(w[i] + 2, '-') + "|";
      out += '\n';
    }
    for (const auto& r : rows) line(r);
    return out;
  }
};

std::string render_human(const Report& rep, bool md) {
  std::string out;
  auto heading = [&](const std::string& h) {
    out += md ? "\n## " + h + "\n\n" : "\n" + h + "\n";
  };
  if (md) out += "# imdial eval\n\n";
  out += "dataset " + rep.dataset + " (" + std::to_string(rep.records) + " dialogues); predictions";
  for (const auto& f : rep.files) out += " " + f;
  out += md ? "\n\n" : "\n";
  out += "95% Wilson intervals";
  if (rep.bootstrap > 0) out += "; percentile bootstrap, " + std::to_string(rep.bootstrap) + " resamples, seed " + std::to_string(rep.seed);
  out += md ? "\n\n" : "\n";
  out += "scoring: " + scoring_text(rep) + "\n";
  // What each method ran with (a trace's settings: T, lambda, strategy, seed, merging, IoU, ...).
  for (std::size_t m = 0; m < rep.methods.size(); ++m)
    if (!rep.method_settings[m].empty()) out += (md ? "\n" : "") + rep.methods[m] + " settings: " + rep.method_settings[m] + "\n";

  // The ambiguity column only when --by ambiguity asked for it (the other tables keep their columns).
  const bool by_ambiguity = std::any_of(rep.rows.begin(), rep.rows.end(), [](const GroupRow& r) { return r.ambiguity != "all"; });
  auto group = [&](const GroupRow& r) {
    std::vector<std::string> cells = {r.method, r.split, r.category};
    if (by_ambiguity) cells.push_back(r.ambiguity);
    return cells;
  };
  auto group_header = [&](std::vector<std::string> rest) {
    std::vector<std::string> cells = {"method", "split", "category"};
    if (by_ambiguity) cells.push_back("ambiguity");
    cells.insert(cells.end(), rest.begin(), rest.end());
    return cells;
  };
  heading("Accuracy (Acc@tau: the final box hits r*; counts, percentage, 95% interval)");
  Table acc;
  acc.header = group_header({"n", "missing"});
  for (double t : rep.thresholds) acc.header.push_back("Acc@" + tau_str(t));
  for (const GroupRow& r : rep.rows) {
    std::vector<std::string> row = group(r);
    row.push_back(std::to_string(r.n));
    row.push_back(std::to_string(r.missing));
    for (const Count& c : r.acc) row.push_back(count_cell(c));
    acc.rows.push_back(std::move(row));
  }
  out += acc.render(md);

  Table ub;
  ub.header = group_header({"T"});
  for (double t : rep.thresholds) ub.header.push_back("UB@" + tau_str(t));
  for (const GroupRow& r : rep.rows)
    for (std::size_t t = 0; t < r.upper.size(); ++t) {
      std::vector<std::string> row = group(r);
      row.push_back(std::to_string(t + 1));
      for (const Count& c : r.upper[t]) row.push_back(count_cell(c));
      ub.rows.push_back(std::move(row));
    }
  if (!ub.rows.empty()) {
    heading("Upper bound (the candidates after T rounds contain a hit)");
    out += ub.render(md);
  }

  Table ce;
  ce.header = group_header({"n", "mean", "95% interval", "ended after k = 1, 2, ..."});
  for (const GroupRow& r : rep.rows) {
    if (!r.efficiency) continue;
    const Efficiency& e = *r.efficiency;
    std::string iv = interval_fixed(e.normal, 2);
    if (e.bootstrap) iv += " boot " + interval_fixed(*e.bootstrap, 2);
    std::string hist;
    for (std::size_t k = 0; k < e.histogram.size(); ++k) hist += (k ? " " : "") + std::to_string(e.histogram[k]);
    std::vector<std::string> row = group(r);
    for (std::string c : {std::to_string(e.n), fixed(e.mean, 2), iv, hist}) row.push_back(std::move(c));
    ce.rows.push_back(std::move(row));
  }
  if (!ce.rows.empty()) {
    heading("Communicative efficiency (interactions until " + rule_text(rep.efficiency) + "; the dialogue ends there; 1..T)");
    out += ce.render(md);
  }

  Table gs;
  gs.header = group_header({"n", "grasp success", "graspable", "no grasps line"});
  for (const GroupRow& r : rep.rows) {
    if (!r.grasp) continue;
    std::vector<std::string> row = group(r);
    for (std::string c : {std::to_string(r.n), count_cell(r.grasp->success), std::to_string(r.grasp->graspable),
                          std::to_string(r.grasp->no_line)})
      row.push_back(std::move(c));
    gs.rows.push_back(std::move(row));
  }
  if (!gs.rows.empty()) {
    heading("Grasp success (the final box hits r* at 0.5 and its replay line has failure \"none\"; no line = failure)");
    out += gs.render(md);
  }

  if (!rep.comparisons.empty()) {
    heading("Paired comparison (same dialogues): " + rep.comparisons[0].method_a + " vs " + rep.comparisons[0].method_b);
    Table cmp;
    cmp.header = {"split", "tau", "n", "A hits", "B hits", "A only", "B only", "A - B", "McNemar exact p"};
    if (rep.bootstrap > 0) {
      cmp.header.push_back("paired bootstrap 95%");
      cmp.header.push_back("bootstrap p");
    }
    for (const Comparison& c : rep.comparisons) {
      std::vector<std::string> row = {c.split, tau_str(c.tau), std::to_string(c.n), std::to_string(c.a_hits),
                                      std::to_string(c.b_hits), std::to_string(c.a_only), std::to_string(c.b_only),
                                      fixed(100 * c.difference, 1) + " pts", p_str(c.mcnemar_p)};
      if (c.bootstrap) {
        row.push_back(interval_pct(c.bootstrap->interval));
        row.push_back(p_str(c.bootstrap->p_value));
      }
      cmp.rows.push_back(std::move(row));
    }
    out += cmp.render(md);
  }
  if (!rep.missing.empty()) {
    heading("Missing predictions (" + std::to_string(rep.missing.size()) + ", counted as misses)");
    Table t;
    t.header = {"method", "id", "split", "reason"};
    for (const auto& m : rep.missing) t.rows.push_back({m.method, m.id, m.split, m.reason});
    out += t.render(md);
  }
  if (!rep.errors.empty()) {
    heading("Malformed lines (" + std::to_string(rep.errors.size()) + ", their dialogues count as missing)");
    for (const auto& e : rep.errors) out += (md ? "- " : "  ") + e + "\n";
  }
  if (!rep.notes.empty()) {
    heading("Notes");
    for (const auto& n : rep.notes) out += (md ? "- " : "  ") + n + "\n";
  }
  return out;
}

// --- csv ------------------------------------------------------------------------------------

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

constexpr const char* kCsvHeader =
    "kind,method,method_b,split,category,id,metric,tau,rounds,k,n,value,low,high,boot_low,boot_high,p_value,boot_p,a_only,b_only,ambiguity";

struct CsvRow {
  // Default member initializers keep designated initialisation free of -Wmissing-field-initializers.
  std::string kind{}, method{}, method_b{}, split{}, category{}, id{}, metric{}, tau{}, rounds{}, k{}, n{}, value{},
      low{}, high{}, boot_low{}, boot_high{}, p_value{}, boot_p{}, a_only{}, b_only{}, ambiguity{};
  std::string str() const {
    const std::string* f[] = {&kind, &method, &method_b, &split, &category, &id, &metric, &tau, &rounds, &k,
                              &n, &value, &low, &high, &boot_low, &boot_high, &p_value, &boot_p, &a_only, &b_only, &ambiguity};
    std::string out;
    for (std::size_t i = 0; i < std::size(f); ++i) out += (i ? "," : "") + csv_field(*f[i]);
    return out + "\n";
  }
};

CsvRow group_row(const GroupRow& g, std::string metric) {
  return {.kind = "group", .method = g.method, .split = g.split, .category = g.category, .metric = std::move(metric),
          .ambiguity = g.ambiguity};
}

void fill_count(CsvRow& r, const Count& c) {
  r.k = std::to_string(c.k);
  r.n = std::to_string(c.n);
  r.value = num(c.rate());
  r.low = num(c.wilson.low);
  r.high = num(c.wilson.high);
  if (c.bootstrap) {
    r.boot_low = num(c.bootstrap->low);
    r.boot_high = num(c.bootstrap->high);
  }
}

std::string render_csv(const Report& rep) {
  std::string out = std::string(kCsvHeader) + "\n";
  out += CsvRow{.kind = "setting", .metric = "iou", .value = std::string(to_string(rep.iou))}.str();
  out += CsvRow{.kind = "setting", .metric = "efficiency_rule", .value = std::string(to_string(rep.efficiency))}.str();
  for (const GroupRow& g : rep.rows) {
    CsvRow m = group_row(g, "missing");
    m.k = std::to_string(g.missing);
    m.n = std::to_string(g.n);
    out += m.str();
    for (std::size_t i = 0; i < g.acc.size(); ++i) {
      CsvRow r = group_row(g, "acc");
      r.tau = num(rep.thresholds[i]);
      fill_count(r, g.acc[i]);
      out += r.str();
    }
    if (g.grasp) {
      CsvRow r = group_row(g, "grasp_success");
      r.tau = "0.5";
      fill_count(r, g.grasp->success);
      out += r.str();
      CsvRow a = group_row(g, "graspable");
      a.k = std::to_string(g.grasp->graspable);
      a.n = std::to_string(g.n);
      out += a.str();
      CsvRow l = group_row(g, "no_grasps_line");
      l.k = std::to_string(g.grasp->no_line);
      l.n = std::to_string(g.n);
      out += l.str();
    }
    for (std::size_t t = 0; t < g.upper.size(); ++t)
      for (std::size_t i = 0; i < g.upper[t].size(); ++i) {
        CsvRow r = group_row(g, "upper_bound");
        r.tau = num(rep.thresholds[i]);
        r.rounds = std::to_string(t + 1);
        fill_count(r, g.upper[t][i]);
        out += r.str();
      }
    if (g.efficiency) {
      const Efficiency& e = *g.efficiency;
      CsvRow r = group_row(g, "interactions");
      r.rounds = std::to_string(e.histogram.size());
      r.n = std::to_string(e.n);
      r.value = num(e.mean);
      r.low = num(e.normal.low);
      r.high = num(e.normal.high);
      if (e.bootstrap) {
        r.boot_low = num(e.bootstrap->low);
        r.boot_high = num(e.bootstrap->high);
      }
      out += r.str();
      for (std::size_t k = 0; k < e.histogram.size(); ++k) {
        CsvRow h = group_row(g, "interactions_ended");
        h.rounds = std::to_string(k + 1);
        h.k = std::to_string(e.histogram[k]);
        h.n = std::to_string(e.n);
        out += h.str();
      }
    }
  }
  for (const Comparison& c : rep.comparisons) {
    CsvRow r{.kind = "compare", .method = c.method_a, .method_b = c.method_b, .split = c.split, .category = "all",
             .metric = "acc_difference", .tau = num(c.tau), .k = std::to_string(c.a_hits - c.b_hits),
             .n = std::to_string(c.n), .value = num(c.difference), .p_value = num(c.mcnemar_p),
             .a_only = std::to_string(c.a_only), .b_only = std::to_string(c.b_only)};
    if (c.bootstrap) {
      r.boot_low = num(c.bootstrap->interval.low);
      r.boot_high = num(c.bootstrap->interval.high);
      r.boot_p = num(c.bootstrap->p_value);
    }
    out += r.str();
  }
  for (const MissingPrediction& m : rep.missing) {
    out += CsvRow{.kind = "missing", .method = m.method, .split = m.split, .id = m.id, .metric = m.reason}.str();
  }
  return out;
}

// --- json -----------------------------------------------------------------------------------

void jnum(JsonWriter& w, double v) {
  if (std::isfinite(v)) w.value(v);
  else w.null();
}

void jinterval(JsonWriter& w, const Interval& i) {
  w.begin_array();
  jnum(w, i.low);
  jnum(w, i.high);
  w.end_array();
}

void jcount(JsonWriter& w, const Count& c) {
  w.key("k").value(c.k).key("n").value(c.n).key("rate");
  jnum(w, c.rate());
  w.key("wilson");
  jinterval(w, c.wilson);
  if (c.bootstrap) {
    w.key("bootstrap");
    jinterval(w, *c.bootstrap);
  }
}

std::string render_json(const Report& rep) {
  JsonWriter w;
  w.begin_object().key("dataset").value(rep.dataset).key("files").begin_array();
  for (const auto& f : rep.files) w.value(f);
  w.end_array().key("records").value(rep.records).key("thresholds").begin_array();
  for (double t : rep.thresholds) w.value(t);
  w.end_array().key("bootstrap").value(rep.bootstrap).key("seed").value(static_cast<std::int64_t>(rep.seed));
  w.key("efficiency_rule").value(to_string(rep.efficiency)).key("iou").value(to_string(rep.iou));
  w.key("methods").begin_array();
  for (std::size_t m = 0; m < rep.methods.size(); ++m) {
    w.begin_object().key("name").value(rep.methods[m]);
    if (!rep.method_settings[m].empty()) w.key("settings").raw(rep.method_settings[m]);
    w.end_object();
  }
  w.end_array().key("groups").begin_array();
  for (const GroupRow& g : rep.rows) {
    w.begin_object().key("dimension").value(g.dimension).key("method").value(g.method);
    w.key("split").value(g.split).key("category").value(g.category).key("ambiguity").value(g.ambiguity);
    w.key("n").value(g.n).key("missing").value(g.missing).key("acc").begin_array();
    for (std::size_t i = 0; i < g.acc.size(); ++i) {
      w.begin_object().key("tau").value(rep.thresholds[i]);
      jcount(w, g.acc[i]);
      w.end_object();
    }
    w.end_array().key("upper_bound").begin_array();
    for (std::size_t t = 0; t < g.upper.size(); ++t)
      for (std::size_t i = 0; i < g.upper[t].size(); ++i) {
        w.begin_object().key("rounds").value(static_cast<std::int64_t>(t + 1)).key("tau").value(rep.thresholds[i]);
        jcount(w, g.upper[t][i]);
        w.end_object();
      }
    w.end_array();
    if (g.grasp) {
      w.key("grasp").begin_object().key("tau").value(0.5);
      jcount(w, g.grasp->success);
      w.key("graspable").value(g.grasp->graspable).key("no_line").value(g.grasp->no_line).end_object();
    }
    if (g.efficiency) {
      const Efficiency& e = *g.efficiency;
      w.key("interactions").begin_object().key("n").value(e.n).key("mean");
      jnum(w, e.mean);
      w.key("normal");
      jinterval(w, e.normal);
      if (e.bootstrap) {
        w.key("bootstrap");
        jinterval(w, *e.bootstrap);
      }
      w.key("histogram").begin_array();
      for (auto h : e.histogram) w.value(h);
      w.end_array().end_object();
    }
    w.end_object();
  }
  w.end_array().key("comparisons").begin_array();
  for (const Comparison& c : rep.comparisons) {
    w.begin_object().key("method_a").value(c.method_a).key("method_b").value(c.method_b).key("split").value(c.split);
    w.key("tau").value(c.tau).key("n").value(c.n).key("a_hits").value(c.a_hits).key("b_hits").value(c.b_hits);
    w.key("a_only").value(c.a_only).key("b_only").value(c.b_only).key("difference").value(c.difference);
    w.key("mcnemar_p").value(c.mcnemar_p);
    if (c.bootstrap) {
      w.key("bootstrap");
      jinterval(w, c.bootstrap->interval);
      w.key("bootstrap_p");
      jnum(w, c.bootstrap->p_value);
    }
    w.end_object();
  }
  w.end_array().key("missing").begin_array();
  for (const auto& m : rep.missing)
    w.begin_object().key("method").value(m.method).key("id").value(m.id).key("split").value(m.split).key("reason").value(m.reason).end_object();
  w.end_array().key("errors").begin_array();
  for (const auto& e : rep.errors) w.value(e);
  w.end_array().key("notes").begin_array();
  for (const auto& n : rep.notes) w.value(n);
  w.end_array().end_object();
  return w.take() + "\n";
}

}  // namespace

std::string render_report(const Report& report, ReportFormat format) {
  switch (format) {
    case ReportFormat::kText: return render_human(report, false);
    case ReportFormat::kMarkdown: return render_human(report, true);
    case ReportFormat::kCsv: return render_csv(report);
    case ReportFormat::kJson: return render_json(report);
    case ReportFormat::kLatex: return internal::render_latex(report);
  }
  return {};
}

}  // namespace imdial::eval
