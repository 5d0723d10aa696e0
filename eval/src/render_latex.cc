// The report as LaTeX in the paper's layout: Table 1 (Acc@tau by split, GDH rows), Table 3
// (average interactions) and Table 4 (ambiguous / non-ambiguous: object discovery / success rate).
#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "render_internal.h"

namespace imdial::eval::internal {
namespace {

constexpr std::string_view kGdhSuffix = "+GDH";

bool is_gdh(const std::string& method) {
  return method.size() > kGdhSuffix.size() && method.ends_with(kGdhSuffix);
}

std::string tex_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': case '%': case '$': case '#': case '_': case '{': case '}': out += '\\'; out += c; break;
      case '~': out += "\\textasciitilde{}"; break;
      case '^': out += "\\textasciicircum{}"; break;
      case '\\': out += "\\textbackslash{}"; break;
      default: out += c;
    }
  }
  return out;
}

std::string split_title(std::string_view split) {
  if (split == "val") return "Validation";
  if (split == "test-seen") return "Test-Seen";
  if (split == "test-unseen") return "Test-Unseen";
  if (split == "test-cluttered") return "Test-Cluttered";
  if (split == "train") return "Train";
  return "Unassigned";
}

// Marks the best value of each column bold and the runner-up underlined, as the paper does.
void mark_best(std::vector<std::vector<std::string>>& cells, const std::vector<std::vector<double>>& values,
               bool lower_is_better) {
  if (values.empty()) return;
  for (std::size_t col = 0; col < values[0].size(); ++col) {
    std::vector<double> v;
    for (const auto& row : values)
      if (std::isfinite(row[col])) v.push_back(row[col]);
    if (v.size() < 2) continue;
    std::sort(v.begin(), v.end());
    if (!lower_is_better) std::reverse(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
    for (std::size_t r = 0; r < values.size(); ++r) {
      if (!std::isfinite(values[r][col])) continue;
      if (values[r][col] == v[0]) cells[r][col] = "\\textbf{" + cells[r][col] + "}";
      else if (v.size() > 1 && values[r][col] == v[1]) cells[r][col] = "\\underline{" + cells[r][col] + "}";
    }
  }
}

std::string render_tables_1_and_3(const Report& rep) {
  std::vector<std::string> splits;  // splits with a row for some method, in the paper's order
  for (std::string_view s : {"val", "test-seen", "test-unseen", "test-cluttered", "train", "unassigned"})
    for (const GroupRow& g : rep.rows)
      if (g.dimension == "split" && g.split == s) {
        splits.push_back(std::string(s));
        break;
      }
  const bool by_split = !splits.empty();
  if (!by_split) splits.push_back("all");
  auto row_of = [&](const std::string& method, const std::string& split) {
    return rep.find(method, split, "all");
  };
  const std::size_t K = rep.thresholds.size();
  std::string out;
  out += "% imdial eval: " + tex_escape(rep.dataset) + ", " + std::to_string(rep.records) + " dialogues. ";
  out += "Needs booktabs and multirow.\n";
  out += "% scoring: " + scoring_text(rep) + "\n";
  // One split is the paper's Table 2 (val only, with Acc@0.1): its float, caption and label.
  const bool table2 = splits.size() == 1;
  const std::string env = table2 ? "table" : "table*";
  out += "\\begin{" + env + "}[t]\n  \\centering\n";
  out += table2 ? "  \\caption{\\textnormal{\\textbf{Comparison with the Multimodal Foundation Model.}}}\n"
                : "  \\caption{\\textnormal{\\textbf{Results on the offline experiments.}}}\n";
  // The paper's GDH column: methods named "...+GDH" are listed after the others, under their base
  // name with a check mark.
  std::vector<std::string> methods;
  for (const std::string& m : rep.methods)
    if (!is_gdh(m)) methods.push_back(m);
  const std::size_t plain = methods.size();
  for (const std::string& m : rep.methods)
    if (is_gdh(m)) methods.push_back(m);
  const bool gdh = plain < methods.size();
  const std::size_t first = gdh ? 3 : 2;  // the first Acc column
  out += "  \\begin{tabular}{l" + std::string(gdh ? "c" : "") + std::string(K * splits.size(), 'c') + "}\n    \\toprule\n";
  // One split (the paper's Table 2, on val) has no split header: Method & Acc@... only.
  if (splits.size() > 1) {
    out += std::string("    \\multirow{2}{*}{}") + (gdh ? " & \\multirow{2}{*}{}" : "");
    for (const auto& s : splits) out += " & \\multicolumn{" + std::to_string(K) + "}{c}{" + split_title(s) + "}";
    out += " \\\\\n    ";
    for (std::size_t i = 0; i < splits.size(); ++i)
      out += "\\cmidrule(lr){" + std::to_string(first + i * K) + "-" + std::to_string(first - 1 + (i + 1) * K) + "}";
    out += "\n";
  } else {
    out += "    % " + (by_split ? split_title(splits[0]) : std::string("All")) + "\n";
  }
  out += std::string("    Method") + (gdh ? " & GDH" : "");
  for (std::size_t i = 0; i < splits.size(); ++i)
    for (double t : rep.thresholds) out += " & Acc$@" + tau_str(t) + "$";
  out += " \\\\\n    \\midrule\n";
  std::vector<std::vector<std::string>> cells;
  std::vector<std::vector<double>> values;
  for (const std::string& m : methods) {
    std::vector<std::string> c;
    std::vector<double> v;
    for (const auto& s : splits) {
      const GroupRow* g = row_of(m, s);
      for (std::size_t i = 0; i < K; ++i) {
        if (!g) {
          c.push_back("-");
          v.push_back(std::nan(""));
        } else {
          const double r = g->acc[i].rate();
          c.push_back(fixed(100 * r, 0) + "\\%");
          v.push_back(std::round(100 * r));
        }
      }
    }
    cells.push_back(std::move(c));
    values.push_back(std::move(v));
  }
  mark_best(cells, values, false);
  for (std::size_t m = 0; m < methods.size(); ++m) {
    if (gdh && m == plain && plain > 0) out += "    \\midrule\n";
    const bool row_gdh = m >= plain;
    out += "    " + tex_escape(row_gdh ? methods[m].substr(0, methods[m].size() - kGdhSuffix.size()) : methods[m]);
    if (gdh) out += row_gdh ? " & $\\checkmark$" : " & ";
    for (const auto& c : cells[m]) out += " & " + c;
    out += " \\\\\n";
  }
  out += "    \\bottomrule\n  \\end{tabular}\n  \\label{" + std::string(table2 ? "tab:mfm" : "tab:offline") + "}\n\\end{" + env +
         "}\n";

  // Table 3: average interactions per split, for methods with rounds.
  std::vector<std::string> ce_methods;
  for (const std::string& m : rep.methods) {
    const GroupRow* g = rep.find(m);
    if (g && g->efficiency) ce_methods.push_back(m);
  }
  if (ce_methods.empty()) return out;
  out += "\n\\begin{table}[t]\n  \\centering\n";
  out += "  \\caption{\\textnormal{\\textbf{Analysis of Communicative Efficiency.} $\\downarrow$ indicates lower is better.}}\n";
  out += "  \\begin{tabular}{l" + std::string(splits.size(), 'c') + "}\n    \\toprule\n";
  out += "    \\multirow{2}{*}{} & \\multicolumn{" + std::to_string(splits.size()) + "}{c}{Avg. \\# of Interactions $\\downarrow$}\\\\\n";
  out += "    \\cmidrule(lr){2-" + std::to_string(1 + splits.size()) + "}\n    Method";
  for (const auto& s : splits) out += " & " + (by_split ? split_title(s) : std::string("All"));
  out += " \\\\\n    \\midrule\n";
  cells.clear();
  values.clear();
  for (const std::string& m : ce_methods) {
    std::vector<std::string> c;
    std::vector<double> v;
    for (const auto& s : splits) {
      const GroupRow* g = row_of(m, s);
      const double mean = g && g->efficiency ? g->efficiency->mean : std::nan("");
      c.push_back(fixed(mean, 2));
      v.push_back(std::isfinite(mean) ? std::round(mean * 100) / 100 : mean);
    }
    cells.push_back(std::move(c));
    values.push_back(std::move(v));
  }
  mark_best(cells, values, true);
  for (std::size_t m = 0; m < ce_methods.size(); ++m) {
    out += "    " + tex_escape(ce_methods[m]);
    for (const auto& c : cells[m]) out += " & " + c;
    out += " \\\\\n";
  }
  out += "    \\bottomrule\n  \\end{tabular}\n  \\label{tab:ce}\n\\end{table}\n";
  return out;
}

// Table 4: per method, Ambiguous / Non-Ambiguous / Total, each "object discovery / success rate"
// (Acc@0.5 / grasp success, integer percentages; only object discovery without --grasps), the
// best of each number per column bold.
std::string render_table_4(const Report& rep) {
  const auto tau = std::find(rep.thresholds.begin(), rep.thresholds.end(), 0.5);
  if (tau == rep.thresholds.end()) return {};
  const std::size_t ti = static_cast<std::size_t>(tau - rep.thresholds.begin());
  const std::string_view groups[] = {kAmbiguous, kNonAmbiguous, "all"};
  std::vector<std::string> methods;
  for (const std::string& m : rep.methods)
    if (rep.find(m, "all", "all", kAmbiguous)) methods.push_back(m);
  if (methods.empty()) return {};
  bool grasps = false;
  for (const std::string& m : methods) grasps = grasps || rep.find(m)->grasp.has_value();
  // values[method][group][0 discovery, 1 success], in rounded percent
  std::vector<std::array<std::array<double, 2>, 3>> values(methods.size());
  for (std::size_t m = 0; m < methods.size(); ++m)
    for (std::size_t g = 0; g < 3; ++g) {
      const GroupRow* row = rep.find(methods[m], "all", "all", groups[g]);
      values[m][g][0] = std::round(100 * row->acc[ti].rate());
      values[m][g][1] = row->grasp ? std::round(100 * row->grasp->success.rate()) : std::nan("");
    }
  auto cell = [&](std::size_t m, std::size_t g, std::size_t k) {
    const double v = values[m][g][k];
    std::string s = fixed(v, 0);
    if (!std::isfinite(v)) return s;
    double best = v;
    for (std::size_t o = 0; o < methods.size(); ++o)
      if (std::isfinite(values[o][g][k])) best = std::max(best, values[o][g][k]);
    return methods.size() > 1 && v == best ? "\\textbf{" + s + "}" : s;
  };
  std::string out = "\n\\begin{table}[t]\n  \\centering\n";
  out += "  \\caption{\\textnormal{\\textbf{Results on the online experiments.}}}\n";
  out += "  \\begin{tabular}{lccc}\n    \\toprule\n";
  out += "    \\multirow{2}{*}{} & Ambiguous & Non-Ambiguous & Total \\\\\n    \\cmidrule(lr){2-4}\n";
  out += std::string("    Method & \\multicolumn{3}{c}{") + (grasps ? "Object Discovery / Success Rate" : "Object Discovery") +
         "}\\\\\n    \\midrule\n";
  for (std::size_t m = 0; m < methods.size(); ++m) {
    out += "    " + tex_escape(methods[m]);
    for (std::size_t g = 0; g < 3; ++g) out += " & " + cell(m, g, 0) + (grasps ? " / " + cell(m, g, 1) : "");
    out += " \\\\\n";
  }
  out += "    \\bottomrule\n  \\end{tabular}\n  \\label{tab:online}\n\\end{table}\n";
  return out;
}

}  // namespace

std::string render_latex(const Report& rep) { return render_tables_1_and_3(rep) + render_table_4(rep); }

}  // namespace imdial::eval::internal
