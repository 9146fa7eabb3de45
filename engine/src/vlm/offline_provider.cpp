// The offline verdict provider: rules over the consult facts, not a model (DESIGN.md §9).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "pose/core/types.hpp"
#include "pose/vlm/providers.hpp"

namespace pose::vlm {
namespace {

using nlohmann::json;

std::string metres(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f m", v);
  return buf;
}

/// The highest point on the object's vertical that the band's upper edge reaches from this
/// candidate over the pitch grid (unclipped; the posture itself is eq. 4's choice on arrival).
double bandReach(const ConsultFacts& f, const planning::CandidateRow& row) {
  double pitch = row.pitch_rad;
  for (double p : f.pitches_rad) pitch = std::min(pitch, p);
  const double el = std::min(f.half_fov_rad - pitch, 89.0 * kDegToRad);
  return f.sensor_height_m + row.standoff_m * std::tan(el);
}

json consult(const ConsultFacts& f, const OfflineProvider::Rules& rules) {
  const int n = static_cast<int>(f.sectors.size());
  auto sector = [&](int s) -> const SectorFacts* {
    for (const SectorFacts& sf : f.sectors) {
      if (sf.sector == s) return &sf;
    }
    return nullptr;
  };
  const double top_gap = f.visible_top_z - f.mapped_top_z;
  const bool top_untinted = top_gap > rules.reach_margin_m;
  struct Scored {
    const planning::CandidateRow* row;
    double priority, reach;
    bool novel, weak, top;
  };
  std::vector<Scored> informative;
  size_t open = 0;
  for (const planning::CandidateRow& row : f.table) {
    if (!row.sector_open) continue;
    ++open;
    const SectorFacts* sf = sector(row.sector);
    const bool novel = sf == nullptr || !sf->seen;
    const bool weak = !novel && sf->tint_fraction >= 0.0 && sf->tint_fraction < rules.sector_tinted;
    const double reach = bandReach(f, row);
    const bool top = top_untinted && reach >= f.mapped_top_z + rules.reach_margin_m;
    if (!novel && !weak && !top) continue;
    const double priority = std::max(row.tilted_score_px2, row.score_px2) * (novel ? 2.0 : 1.0) * (top ? 1.5 : 1.0);
    informative.push_back({&row, priority, reach, novel, weak, top});
  }
  std::stable_sort(informative.begin(), informative.end(),
                   [](const Scored& a, const Scored& b) { return a.priority > b.priority; });
  std::vector<int> keep;
  std::vector<std::string> why;
  bool done = false;
  double confidence = 0.0;
  // "Mostly tinted" needs views from around the object: one well-mapped side is not it.
  int seen_sectors = 0;
  for (const SectorFacts& sf : f.sectors) seen_sectors += sf.seen;
  const bool mostly_tinted = f.tint_fraction >= rules.mostly_tinted && 2 * seen_sectors >= n;
  if (mostly_tinted) {
    // Guardrail: done, with at most one further candidate — the one reaching highest, and
    // only if the top is still untinted.
    done = true;
    confidence = 0.9;
    const Scored* best = nullptr;
    for (const Scored& s : informative) {
      if (s.top && (best == nullptr || s.reach > best->reach)) best = &s;
    }
    if (best != nullptr) {
      keep.push_back(best->row->id);
      why.push_back(std::to_string(best->row->id) + " (band reaches " + metres(best->reach) + ", above the mapped top " + metres(f.mapped_top_z) + ")");
    }
  } else {
    std::vector<int> kept_sectors;
    for (const Scored& s : informative) {
      if (static_cast<int>(keep.size()) >= f.max_keep) break;
      const bool near_kept = std::any_of(kept_sectors.begin(), kept_sectors.end(), [&](int k) {
        const int d = std::abs(k - s.row->sector) % n;
        return std::min(d, n - d) <= 1;  // the same or an adjacent sector: views overlap
      });
      if (near_kept) continue;
      kept_sectors.push_back(s.row->sector);
      keep.push_back(s.row->id);
      why.push_back(std::to_string(s.row->id) + (s.novel ? " (unseen sector " + std::to_string(s.row->sector) + ")"
                                                 : s.weak ? " (sector " + std::to_string(s.row->sector) + " mostly untinted)"
                                                          : " (band reaches " + metres(s.reach) + ", top untinted above " + metres(f.mapped_top_z) + ")"));
    }
    done = keep.empty();
    confidence = 0.6 + 0.3 * (n > 0 ? static_cast<double>(seen_sectors) / n : 0.0);
  }
  std::string reason = "offline rules: ";
  if (keep.empty()) {
    reason += mostly_tinted ? "object mostly tinted and its top mapped; nothing left to visit"
                            : "no open candidate reaches an untinted region or an unseen sector";
  } else {
    reason += "keep";
    for (size_t i = 0; i < why.size(); ++i) reason += (i ? ", " : " ") + why[i];
    reason += "; prune " + std::to_string(open - keep.size()) + " redundant";
    if (mostly_tinted) reason += " (mostly tinted: done after this one)";
  }
  return {{"keep", keep}, {"confidence", confidence}, {"reason", reason}, {"done", done}};
}

json heartbeat(const ConsultFacts& f, const OfflineProvider::Rules& rules) {
  if (f.growth_since_verdict > rules.growth_tolerance) {
    return {{"status", "stale"},
            {"reason", "offline rules: the object grew by " + std::to_string(static_cast<int>(std::lround(100.0 * f.growth_since_verdict))) + " % since the verdict"}};
  }
  if (!f.verdict_done) {
    for (int id : f.kept_ids) {
      const bool open = std::any_of(f.table.begin(), f.table.end(),
                                    [&](const planning::CandidateRow& r) { return r.id == id && r.sector_open; });
      if (!open) {
        return {{"status", "stale"},
                {"reason", "offline rules: kept candidate " + std::to_string(id) + " was visited or is no longer reachable"}};
      }
    }
  }
  return {{"status", "ok"}, {"reason", "offline rules: the kept candidates still cover what is untinted"}};
}

json arrival(const ConsultFacts& f) {
  json postures = json::array();
  std::string reason = "offline rules: no posture sees more than level";
  size_t best = 0;
  int best_i = -1;
  for (size_t i = 0; i < f.posture_gains.size(); ++i) {
    if (f.posture_gains[i] > best) {
      best = f.posture_gains[i];
      best_i = static_cast<int>(i);
    }
  }
  const size_t nr = std::max<size_t>(f.rolls_rad.size(), 1);
  if (best_i >= 0 && best > f.level_gain && !f.pitches_rad.empty() && !f.rolls_rad.empty()) {
    const double pitch = f.pitches_rad[static_cast<size_t>(best_i) / nr] * kRadToDeg;
    const double roll = f.rolls_rad[static_cast<size_t>(best_i) % nr] * kRadToDeg;
    postures.push_back({{"pitch_deg", pitch}, {"roll_deg", roll}});
    reason = "offline rules: the posture reaching the most unknown object voxels (" + std::to_string(best) +
             " vs level " + std::to_string(f.level_gain) + ")";
  }
  return {{"postures", postures}, {"confidence", 0.7}, {"reason", reason}};
}

}  // namespace

Reply OfflineProvider::complete(const Request& request) {
  json out;
  switch (request.kind) {
    case CallKind::kConsult: out = consult(request.facts, rules_); break;
    case CallKind::kHeartbeat: out = heartbeat(request.facts, rules_); break;
    case CallKind::kArrival: out = arrival(request.facts); break;
  }
  return offlineReply(request, out.dump(), name());
}

}  // namespace pose::vlm
