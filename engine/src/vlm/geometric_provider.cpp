// The coverage-driven verdict provider: a weighted set cover over the candidates' reach
// sets, not a model (DESIGN.md §9, #18).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>

#include <nlohmann/json.hpp>

#include "pose/core/types.hpp"
#include "pose/robot/body_state.hpp"
#include "pose/vlm/providers.hpp"

namespace pose::vlm {
namespace {

using nlohmann::json;
using Keys = std::vector<uint64_t>;

size_t countNew(const Keys& reach, const Keys& covered) {
  size_t n = 0;
  auto c = covered.begin();
  for (uint64_t k : reach) {  // both ascending
    while (c != covered.end() && *c < k) ++c;
    if (c == covered.end() || *c != k) ++n;
  }
  return n;
}

Keys unite(const Keys& a, const Keys& b) {
  Keys out;
  out.reserve(a.size() + b.size());
  std::set_union(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
  return out;
}

/// max(at_least, ceil(fraction * voxels)): the provider's floors, relative to the object's
/// mapped size with an absolute minimum.
size_t floorOf(double fraction, size_t at_least, size_t voxels) {
  return std::max(at_least, static_cast<size_t>(std::ceil(fraction * static_cast<double>(voxels))));
}

/// What a candidate must add to be worth a visit (cover) and what the kept ones must
/// still reach for the verdict to hold (heartbeat): one threshold for both.
size_t leastGain(const ConsultFacts& f, const GeometricProvider::Options& o) {
  return floorOf(o.min_gain_fraction, o.min_gain_voxels, f.voxels);
}

std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f s", s);
  return buf;
}

}  // namespace

double GeometricProvider::executionS(const ConsultFacts& f, const planning::CandidateRow& row) {
  // Tilting there and back at the body rates, then the capture dwell (the executor's order).
  return 2.0 * robot::tiltTimeS(row.pitch_rad, row.roll_rad, f.pitch_rate_radps, f.roll_rate_radps) +
         f.posture_hold_s;
}

GeometricProvider::Cover GeometricProvider::cover(const ConsultFacts& f, const Options& o) {
  Cover out;
  std::vector<size_t> open;  // table indices of the candidates of open sectors
  for (size_t i = 0; i < f.table.size(); ++i) {
    if (f.table[i].sector_open) open.push_back(i);
  }
  out.open = open.size();
  Keys all;
  for (size_t i : open) all = unite(all, f.table[i].reach_keys);
  out.reachable = all.size();
  out.complete_below = floorOf(o.complete_fraction, o.complete_min_voxels, f.voxels);
  if (out.reachable < out.complete_below) {
    out.complete = true;
    return out;
  }
  // Paper's guardrail (Sec. IV-C "Output"): a mostly tinted object gets at most one more.
  int seen = 0;
  for (const SectorFacts& s : f.sectors) seen += s.seen;
  const bool mostly_tinted =
      o.guardrail && f.tint_fraction >= o.mostly_tinted && 2 * seen >= static_cast<int>(f.sectors.size());
  const int budget = mostly_tinted ? std::min(1, f.max_keep) : f.max_keep;
  out.budget = budget;
  const size_t min_new = leastGain(f, o);
  // A row without a known path cost travels as far as the farthest known one (neutral; a
  // zero would make it the cheapest).
  double unknown_travel_m = 0.0;
  for (size_t i : open) unknown_travel_m = std::max(unknown_travel_m, f.table[i].travel_m);
  const double goal = o.cover_fraction * static_cast<double>(out.reachable);
  Keys covered;
  std::vector<uint8_t> taken(open.size(), 0);
  while (static_cast<int>(out.keep.size()) < budget && static_cast<double>(covered.size()) < goal) {
    int best = -1;
    double best_ratio = -1.0, best_cost = 0.0;
    size_t best_new = 0;
    for (size_t i = 0; i < open.size(); ++i) {
      if (taken[i] != 0) continue;
      const planning::CandidateRow& r = f.table[open[i]];
      const size_t added = countNew(r.reach_keys, covered);
      if (added < min_new) continue;
      // Travel from the robot or from the nearest kept candidate, whichever is shorter
      // (straight lines between candidates: a lower bound of the walk around the object).
      double travel_m = r.travel_m >= 0 ? r.travel_m : unknown_travel_m;
      for (const Pick& k : out.keep) travel_m = std::min(travel_m, (r.position_W - f.table[k.index].position_W).norm());
      const double cost = std::max(o.min_cost_s, travel_m / std::max(f.speed_mps, 1e-3) + executionS(f, r));
      const double ratio = static_cast<double>(added) / cost;
      // Ties: the lower id (deterministic; rows come in id order, so the first wins).
      if (ratio > best_ratio) {
        best = static_cast<int>(i);
        best_ratio = ratio;
        best_new = added;
        best_cost = cost;
      }
    }
    if (best < 0) break;
    taken[static_cast<size_t>(best)] = 1;
    const planning::CandidateRow& kept = f.table[open[static_cast<size_t>(best)]];
    covered = unite(covered, kept.reach_keys);
    out.keep.push_back({open[static_cast<size_t>(best)], kept.id, best_new, best_cost});
  }
  out.covered = covered.size();
  return out;
}

namespace {

json consult(const ConsultFacts& f, const GeometricProvider::Options& o) {
  const GeometricProvider::Cover c = GeometricProvider::cover(f, o);
  std::vector<int> keep;
  std::string reason = "geometric cover: ";
  if (c.complete) {
    reason += "complete: all " + std::to_string(c.open) + " open candidates together reach " + std::to_string(c.reachable) +
              " unknown voxels of the inflated box (< " + std::to_string(c.complete_below) + ")";
  } else if (c.keep.empty()) {
    reason += "no open candidate adds enough of the " + std::to_string(c.reachable) + " reachable unknown voxels";
  } else {
    reason += "keep";
    for (size_t i = 0; i < c.keep.size(); ++i) {
      const GeometricProvider::Pick& p = c.keep[i];
      keep.push_back(p.id);
      reason += (i ? ", " : " ") + std::to_string(p.id) + " (+" + std::to_string(p.added) + " voxels, " + seconds(p.cost_s) + ")";
    }
    reason += "; prune " + std::to_string(c.open - c.keep.size()) + "; covers " + std::to_string(c.covered) + " of " +
              std::to_string(c.reachable) + " reachable";
    if (c.budget < f.max_keep) reason += " (mostly tinted: at most one more)";
  }
  const double share = c.reachable > 0 ? static_cast<double>(c.covered) / static_cast<double>(c.reachable) : 1.0;
  const bool done = c.complete || keep.empty() || c.budget < f.max_keep;
  return {{"keep", keep}, {"confidence", std::round(100.0 * (0.5 + 0.45 * share)) / 100.0}, {"reason", reason}, {"done", done}};
}

json heartbeat(const ConsultFacts& f, const GeometricProvider::Options& o) {
  if (f.growth_since_verdict > o.growth_tolerance) {
    return {{"status", "stale"},
            {"reason", "geometric cover: the object grew by " + std::to_string(static_cast<int>(std::lround(100.0 * f.growth_since_verdict))) + " % since the verdict"}};
  }
  std::vector<uint64_t> kept_reach;
  bool any_open = false;
  for (int id : f.kept_ids) {
    const auto it = std::find_if(f.table.begin(), f.table.end(), [&](const planning::CandidateRow& r) { return r.id == id; });
    if (it == f.table.end() || !it->sector_open) {
      if (f.verdict_done) continue;  // a finishing visit was made
      return {{"status", "stale"}, {"reason", "geometric cover: kept candidate " + std::to_string(id) + " was visited or is gone"}};
    }
    any_open = true;
    kept_reach = unite(kept_reach, it->reach_keys);
  }
  if (!any_open) return {{"status", "ok"}, {"reason", "geometric cover: the verdict's visits are made or none were asked"}};
  if (kept_reach.size() < leastGain(f, o)) {
    return {{"status", "stale"},
            {"reason", "geometric cover: the kept candidates now reach only " + std::to_string(kept_reach.size()) + " unknown voxels"}};
  }
  return {{"status", "ok"}, {"reason", "geometric cover: the kept candidates still reach what is unknown"}};
}

}  // namespace

Reply GeometricProvider::complete(const Request& request) {
  if (request.kind == CallKind::kArrival) {  // postures at arrival: the rules' highest-gain choice
    Reply r = rules_.complete(request);
    r.provider = name();
    return r;
  }
  const json out = request.kind == CallKind::kConsult ? consult(request.facts, options_) : heartbeat(request.facts, options_);
  return offlineReply(request, out.dump(), name());
}

}  // namespace pose::vlm
