#include "pose/eval/suite.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "pose/core/error.hpp"

namespace pose::eval {
namespace {

using nlohmann::json;
using ojson = nlohmann::ordered_json;

double valueAt(const std::vector<double>& ts, const std::vector<double>& vs, double t_eff, double t) {
  if (ts.empty()) return 0.0;
  const double tq = std::min(t, t_eff);
  // The sample at or before tq (samples are sorted by time).
  const auto it = std::upper_bound(ts.begin(), ts.end(), tq + 1e-9);
  const size_t i = it == ts.begin() ? 0 : static_cast<size_t>(it - ts.begin()) - 1;
  return vs[i];
}

/// The grid 0, 1, …, ⌊T⌋ and T itself when T is not whole.
std::vector<double> gridTo(double horizon_s) {
  std::vector<double> g;
  for (double t = 0.0; t < horizon_s - 1e-9; t += 1.0) g.push_back(t);
  g.push_back(horizon_s);
  return g;
}

std::string metricLabel(const std::string& m) {
  static const std::map<std::string, std::string> labels = {
      {"auc_o", "AUC_o ↑"}, {"t_eff_s", "t_eff [s] ↓"}, {"l_eff_m", "L_eff [m] ↓"}, {"n_post", "N_post"},
      {"c_o", "C_o ↑"},     {"c_s", "C_s ↑"},          {"tokens_k", "Tokens [k]"},
      {"c_o_max", "C_o max"}, {"c_o_obs", "C_o of observable ↑"},
      {"done_share", "completed"}, {"done_t_s", "t_done [s]"}, {"done_l_m", "L_done [m]"},
      {"done_n_post", "N_post done"}, {"done_c_o", "C_o done ↑"}, {"done_c_s", "C_s done"}};
  const auto it = labels.find(m);
  return it == labels.end() ? m : it->second;
}

/// Decimals the paper prints for a metric.
int decimals(const std::string& m) {
  if (m == "t_eff_s" || m == "l_eff_m" || m == "done_t_s" || m == "done_l_m") return 0;
  if (m == "n_post" || m == "tokens_k" || m == "done_n_post") return 1;
  return 2;
}

std::string num(double v, int d) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", d, v);
  return b;
}

/// The metric's statistic; false for none (no runs, or tokens of a method without VLM use).
bool metricOf(const MethodSummary& s, const std::string& m, Stat* out) {
  if (s.runs == 0) return false;
  if (m == "auc_o") *out = s.auc_o;
  else if (m == "t_eff_s") *out = s.t_eff_s;
  else if (m == "l_eff_m") *out = s.l_eff_m;
  else if (m == "n_post") *out = s.n_post;
  else if (m == "c_o") *out = s.c_o;
  else if (m == "c_s") *out = s.c_s;
  else if (m == "tokens_k") {
    if (!s.tokens_k) return false;
    *out = *s.tokens_k;
  } else if (const std::optional<Stat>* o = m == "c_o_max"       ? &s.c_o_max
                                         : m == "c_o_obs"       ? &s.c_o_obs
                                         : m == "done_share"    ? &s.done_share
                                         : m == "done_t_s"      ? &s.done_t_s
                                         : m == "done_l_m"      ? &s.done_l_m
                                         : m == "done_n_post"   ? &s.done_n_post
                                         : m == "done_c_o"      ? &s.done_c_o
                                         : m == "done_c_s"      ? &s.done_c_s
                                                                : nullptr) {
    if (!*o) return false;
    *out = **o;
  } else {
    throw InvalidArgument("suite table: unknown metric '" + m + "'");
  }
  return true;
}

/// The paper's [mean, std] for (scene, method, metric), if it reports one.
std::optional<std::pair<double, double>> paperValue(const json& paper, const std::string& scene,
                                                    const std::string& method, const std::string& m) {
  if (!paper.is_object() || !paper.contains(scene) || !paper[scene].contains(method)) return std::nullopt;
  const json& row = paper[scene][method];
  if (!row.contains(m) || !row[m].is_array() || row[m].size() != 2) return std::nullopt;
  return std::make_pair(row[m][0].get<double>(), row[m][1].get<double>());
}

/// "| <lead columns> | <metric labels> |" and its separator row.
void tableHeader(std::ostringstream& md, const std::vector<std::string>& lead, const std::vector<std::string>& metrics) {
  md << '|';
  for (const std::string& l : lead) md << ' ' << l << " |";
  for (const std::string& m : metrics) md << ' ' << metricLabel(m) << " |";
  md << "\n|";
  for (size_t i = 0; i < lead.size() + metrics.size(); ++i) md << "---|";
  md << '\n';
}

json parsePaper(const std::string& text) {
  if (text.empty()) return json::object();
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    throw FormatError(std::string("paper results: not JSON: ") + e.what());
  }
}

}  // namespace

double RunRecord::objectCoverageAt(double t) const { return valueAt(t_s, c_o_t, t_eff_s, t); }
double RunRecord::sceneCoverageAt(double t) const { return valueAt(t_s, c_s_t, t_eff_s, t); }

RunRecord loadRun(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError("cannot read run metrics '" + path + "'");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw FormatError(path + ": not JSON: " + e.what());
  }
  RunRecord r;
  auto field = [&](const char* key) -> const json& {
    if (!j.contains(key)) throw FormatError(path + ": no field '" + key + "'");
    return j[key];
  };
  try {
    r.scene = field("scene").get<std::string>();
    r.method = field("method").get<std::string>();
    r.seed = field("seed").get<uint64_t>();
    r.finished = field("finished").get<bool>();
    r.end_reason = j.value("end_reason", "");
    r.t_eff_s = field("t_eff_s").get<double>();
    r.l_eff_m = field("l_eff_m").get<double>();
    r.n_post = field("n_post").get<int>();
    r.c_o = field("c_o").get<double>();
    r.c_s = field("c_s").get<double>();
    r.tokens_k = field("tokens_k").get<double>();
    r.uses_vlm = j.contains("vlm");
    r.c_o_max = j.value("c_o_max", std::nan(""));
    r.c_o_observable = j.value("c_o_observable", std::nan(""));
    // A run stopped at the paper's rule (--stop-at-cutoff) did not measure the completion.
    if (j.contains("completion") && j["completion"].value("end_reason", "") != "cutoff") {
      const json& c = j["completion"];
      r.has_completion = true;
      r.completion_reached = c.at("reached").get<bool>();
      r.done_t_s = c.at("t_s").get<double>();
      r.done_l_m = c.at("l_m").get<double>();
      r.done_n_post = c.at("n_post").get<int>();
      r.done_c_o = c.at("c_o").get<double>();
      r.done_c_s = c.at("c_s").get<double>();
    }
    if (j.contains("targets")) {
      for (const json& t : j["targets"]) r.target_coverage.emplace_back(t.at("name").get<std::string>(), t.at("coverage_at_end").get<double>());
    }
    for (const json& s : field("timeseries")) {
      r.t_s.push_back(s.at("t").get<double>());
      r.c_o_t.push_back(s.at("c_o").get<double>());
      r.c_s_t.push_back(s.at("c_s").get<double>());
    }
  } catch (const json::exception& e) {
    throw FormatError(path + ": " + e.what());
  }
  if (r.t_s.empty()) throw FormatError(path + ": empty 'timeseries'");
  const size_t slash = path.find_last_of('/');
  r.dir = slash == std::string::npos ? "." : path.substr(0, slash);
  return r;
}

double aucOverHorizon(const RunRecord& run, double T) {
  requireArgument(T > 0.0 && std::isfinite(T), "aucOverHorizon", "horizon_s", T, "must be > 0");
  const std::vector<double> g = gridTo(T);
  double area = 0.0;
  for (size_t k = 1; k < g.size(); ++k) {
    area += 0.5 * (run.objectCoverageAt(g[k - 1]) + run.objectCoverageAt(g[k])) * (g[k] - g[k - 1]);
  }
  return area / T;
}

Stat stat(const std::vector<double>& v) {
  Stat s;
  s.n = v.size();
  if (v.empty()) return s;
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  if (v.size() > 1) {
    double ss = 0.0;
    for (double x : v) ss += (x - s.mean) * (x - s.mean);
    s.std = std::sqrt(ss / static_cast<double>(v.size() - 1));
  }
  return s;
}

const MethodSummary* SceneSummary::find(const std::string& method) const {
  for (const MethodSummary& m : methods) {
    if (m.method == method) return &m;
  }
  return nullptr;
}

SceneSummary summarizeScene(const std::string& scene, const std::vector<RunRecord>& all,
                            const std::vector<std::string>& methods) {
  SceneSummary s;
  s.scene = scene;
  std::vector<const RunRecord*> runs;
  for (const RunRecord& r : all) {
    if (r.scene == scene) runs.push_back(&r);
  }
  if (runs.empty()) throw InvalidArgument("suite: no run of scene '" + scene + "'");
  for (const RunRecord* r : runs) s.horizon_s = std::max(s.horizon_s, r->t_eff_s);
  if (!(s.horizon_s > 0.0)) s.horizon_s = 1.0;
  s.grid_s = gridTo(s.horizon_s);
  for (const std::string& method : methods) {
    MethodSummary m;
    m.method = method;
    std::vector<const RunRecord*> mine;
    for (const RunRecord* r : runs) {
      if (r->method == method) mine.push_back(r);
    }
    std::sort(mine.begin(), mine.end(), [](const RunRecord* a, const RunRecord* b) { return a->seed < b->seed; });
    m.runs = mine.size();
    if (mine.empty()) {
      s.methods.push_back(m);
      continue;
    }
    std::vector<double> auc, t, l, n, co, cs, tok, cmax, cobs, dshare, dt, dl, dn, dco, dcs;
    bool vlm = false, bounds = true, completion = true;
    for (const RunRecord* r : mine) {
      m.finished += r->finished;
      m.seeds.push_back(r->seed);
      auc.push_back(aucOverHorizon(*r, s.horizon_s));
      t.push_back(r->t_eff_s);
      l.push_back(r->l_eff_m);
      n.push_back(r->n_post);
      co.push_back(r->c_o);
      cs.push_back(r->c_s);
      tok.push_back(r->tokens_k);
      vlm |= r->uses_vlm;
      bounds = bounds && !std::isnan(r->c_o_max) && !std::isnan(r->c_o_observable);
      cmax.push_back(r->c_o_max);
      cobs.push_back(r->c_o_observable);
      completion = completion && r->has_completion;
      dshare.push_back(r->completion_reached ? 1.0 : 0.0);
      dt.push_back(r->done_t_s);
      dl.push_back(r->done_l_m);
      dn.push_back(r->done_n_post);
      dco.push_back(r->done_c_o);
      dcs.push_back(r->done_c_s);
    }
    m.auc_o = stat(auc);
    m.t_eff_s = stat(t);
    m.l_eff_m = stat(l);
    m.n_post = stat(n);
    m.c_o = stat(co);
    m.c_s = stat(cs);
    if (vlm) m.tokens_k = stat(tok);
    if (bounds) {
      m.c_o_max = stat(cmax);
      m.c_o_obs = stat(cobs);
    }
    if (completion) {
      m.done_share = stat(dshare);
      m.done_t_s = stat(dt);
      m.done_l_m = stat(dl);
      m.done_n_post = stat(dn);
      m.done_c_o = stat(dco);
      m.done_c_s = stat(dcs);
    }
    for (double g : s.grid_s) {
      std::vector<double> vo, vs;
      for (const RunRecord* r : mine) {
        vo.push_back(r->objectCoverageAt(g));
        vs.push_back(r->sceneCoverageAt(g));
      }
      const Stat so = stat(vo), ss = stat(vs);
      m.mean_c_o.push_back(so.mean);
      m.std_c_o.push_back(so.std);
      m.mean_c_s.push_back(ss.mean);
      m.std_c_s.push_back(ss.std);
    }
    std::vector<const RunRecord*> by_cov = mine;
    std::stable_sort(by_cov.begin(), by_cov.end(), [](const RunRecord* a, const RunRecord* b) { return a->c_o < b->c_o; });
    m.median_run_dir = by_cov[(by_cov.size() - 1) / 2]->dir;
    s.methods.push_back(m);
  }
  return s;
}

const std::vector<std::string>& table1Methods() {
  static const std::vector<std::string> m = {"sedem", "sedem-5dof", "vlm-at-arrival", "pose"};
  return m;
}
const std::vector<std::string>& table2Methods() {
  static const std::vector<std::string> m = {"pose", "pose-wo-vp", "pose-wo-ps", "pose-wo-aa"};
  return m;
}

std::string tableMarkdown(const std::string& title, const std::vector<SceneSummary>& scenes,
                          const std::vector<std::string>& methods, const std::vector<std::string>& metrics,
                          const std::string& paper_text, const std::string& paper_source) {
  const json paper = parsePaper(paper_text);
  std::ostringstream md;
  md << "# " << title << "\n\nMeasured: mean ± std over the valid runs (timeouts included); AUC_o over each scene's "
     << "common horizon T.\n\n";
  tableHeader(md, {"scene", "method", "runs (finished)"}, metrics);
  for (const SceneSummary& sc : scenes) {
    for (const std::string& method : methods) {
      const MethodSummary* s = sc.find(method);
      if (s == nullptr) continue;
      md << "| " << sc.scene << " (T = " << num(sc.horizon_s, 0) << " s) | " << method << " | " << s->runs << " ("
         << s->finished << ") |";
      for (const std::string& m : metrics) {
        Stat v;
        md << ' ' << (metricOf(*s, m, &v) ? num(v.mean, decimals(m)) + " ± " + num(v.std, decimals(m)) : std::string("--"))
           << " |";
      }
      md << '\n';
    }
  }
  if (paper.is_object() && !paper.empty()) {
    md << "\n## Beside the paper\n\nEach cell: ours / paper (difference ours − paper).\n\n";
    tableHeader(md, {"scene", "method"}, metrics);
    for (const SceneSummary& sc : scenes) {
      for (const std::string& method : methods) {
        const MethodSummary* s = sc.find(method);
        if (s == nullptr) continue;
        md << "| " << sc.scene << " | " << method << " |";
        for (const std::string& m : metrics) {
          Stat v;
          const bool have = metricOf(*s, m, &v);
          const auto p = paperValue(paper, sc.scene, method, m);
          const int d = decimals(m);
          md << ' ' << (have ? num(v.mean, d) : "--") << " / " << (p ? num(p->first, d) : "--");
          if (have && p) md << " (" << (v.mean - p->first >= 0 ? "+" : "") << num(v.mean - p->first, d) << ")";
          md << " |";
        }
        md << '\n';
      }
    }
    md << "\nPaper values: " << paper_source << "\n";
  }
  return md.str();
}

std::string tableJson(const std::string& title, const std::vector<SceneSummary>& scenes,
                      const std::vector<std::string>& methods, const std::vector<std::string>& metrics,
                      const std::string& paper_text) {
  const json paper = parsePaper(paper_text);
  ojson out;
  out["title"] = title;
  out["metrics"] = metrics;
  ojson sj = ojson::object();
  for (const SceneSummary& sc : scenes) {
    ojson scene = ojson::object();
    scene["horizon_s"] = sc.horizon_s;
    for (const std::string& method : methods) {
      const MethodSummary* s = sc.find(method);
      if (s == nullptr) continue;
      ojson row;
      row["runs"] = s->runs;
      row["finished"] = s->finished;
      row["seeds"] = s->seeds;
      for (const std::string& m : metrics) {
        Stat v;
        const bool have = metricOf(*s, m, &v);
        const auto p = paperValue(paper, sc.scene, method, m);
        ojson cell;
        cell["mean"] = have ? ojson(v.mean) : ojson(nullptr);
        cell["std"] = have ? ojson(v.std) : ojson(nullptr);
        cell["n"] = have ? v.n : 0;
        cell["paper"] = p ? ojson::array({p->first, p->second}) : ojson(nullptr);
        cell["diff"] = have && p ? ojson(v.mean - p->first) : ojson(nullptr);
        row[m] = cell;
      }
      scene[method] = row;
    }
    sj[sc.scene] = scene;
  }
  out["scenes"] = sj;
  return out.dump(2);
}

std::string singleRunMarkdown(const std::string& scene, const std::vector<RunRecord>& runs,
                              const std::string& paper_entry, double share) {
  const json p = parsePaper(paper_entry);
  std::ostringstream md;
  md << "# " << scene << ": single runs beside the paper's real-robot run\n\n"
     << "A target counts as reconstructed with >= " << num(100 * share, 0) << " % of its surface S_o*.\n\n"
     << "| run | t_eff [s] | L_eff [m] | N_post | targets reconstructed | per-target coverage |\n|---|---|---|---|---|---|\n";
  for (const RunRecord& r : runs) {
    if (r.scene != scene) continue;
    int ok = 0;
    std::string per;
    for (const auto& [name, c] : r.target_coverage) {
      ok += c >= share;
      per += (per.empty() ? "" : ", ") + name + " " + num(100 * c, 0) + " %";
    }
    md << "| " << r.method << " seed " << r.seed << " | " << num(r.t_eff_s, 1) << " | " << num(r.l_eff_m, 1) << " | "
       << r.n_post << " | " << ok << " of " << r.target_coverage.size() << " | " << per << " |\n";
  }
  if (p.is_object() && p.contains("pose")) {
    const json& q = p["pose"];
    md << "| paper (pose, real robot) | " << num(q.value("t_eff_s", 0.0), 1) << " | " << num(q.value("l_eff_m", 0.0), 1)
       << " | " << q.value("n_post", 0) << " | " << q.value("targets_reconstructed", 0) << " of 5 | -- |\n";
    if (p.contains("note")) md << "\nPaper: " << p["note"].get<std::string>() << "\n";
  }
  return md.str();
}

std::string suiteJson(const std::vector<SceneSummary>& scenes, const std::vector<RunRecord>& runs) {
  ojson out;
  ojson sj = ojson::array();
  for (const SceneSummary& sc : scenes) {
    ojson scene;
    scene["scene"] = sc.scene;
    scene["horizon_s"] = sc.horizon_s;
    scene["grid_s"] = sc.grid_s;
    ojson methods = ojson::array();
    for (const MethodSummary& m : sc.methods) {
      methods.push_back({{"method", m.method},
                         {"runs", m.runs},
                         {"finished", m.finished},
                         {"median_run_dir", m.median_run_dir},
                         {"mean_c_o", m.mean_c_o},
                         {"std_c_o", m.std_c_o},
                         {"mean_c_s", m.mean_c_s},
                         {"std_c_s", m.std_c_s}});
    }
    scene["methods"] = methods;
    sj.push_back(scene);
  }
  out["scenes"] = sj;
  ojson rj = ojson::array();
  for (const RunRecord& r : runs) {
    rj.push_back({{"scene", r.scene}, {"method", r.method}, {"seed", r.seed}, {"dir", r.dir}, {"finished", r.finished},
                  {"end_reason", r.end_reason}, {"t_eff_s", r.t_eff_s}, {"l_eff_m", r.l_eff_m}, {"n_post", r.n_post},
                  {"c_o", r.c_o}, {"c_s", r.c_s}, {"tokens_k", r.tokens_k},
                  {"c_o_max", std::isnan(r.c_o_max) ? ojson(nullptr) : ojson(r.c_o_max)},
                  {"c_o_observable", std::isnan(r.c_o_observable) ? ojson(nullptr) : ojson(r.c_o_observable)},
                  {"completion", r.has_completion ? ojson{{"reached", r.completion_reached},
                                                          {"t_s", r.done_t_s},
                                                          {"l_m", r.done_l_m},
                                                          {"n_post", r.done_n_post},
                                                          {"c_o", r.done_c_o},
                                                          {"c_s", r.done_c_s}}
                                                  : ojson(nullptr)}});
  }
  out["runs"] = rj;
  return out.dump();
}

}  // namespace pose::eval
