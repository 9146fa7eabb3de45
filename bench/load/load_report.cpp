// pose_load's outputs: report.json (the whole tally), samples.csv (server CPU and RSS over
// time) and the summary printed at the end.
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "load_run.hpp"

namespace pose::load {

std::string reportJson(const LoadReport& r) {
  using nlohmann::json;
  const LoadOptions& o = r.options;
  json j;
  j["options"] = {{"robots", o.robots},
                  {"frame_rate_hz", o.frame_rate_hz},
                  {"image_every", o.image_every},
                  {"duration_s", o.duration_s},
                  {"warmup_s", o.warmup_s},
                  {"ack_every_s", o.ack_every_s},
                  {"cast_rays_hz", o.cast_rays_hz},
                  {"cast_rays", o.cast_rays},
                  {"posture_hz", o.posture_hz},
                  {"posture_candidates", o.posture_candidates},
                  {"sample_every_s", o.sample_every_s},
                  {"loop_poses", o.loop_poses}};
  j["wall_s"] = r.wall_s;
  j["lossless"] = r.lossless();
  for (const RobotTally& t : r.robots)
    j["robots"].push_back({{"session_id", t.session_id},
                           {"sent", t.sent},
                           {"accepted", t.accepted},
                           {"rejected", t.rejected},
                           {"late", t.late},
                           {"max_lag_s", t.max_lag_s},
                           {"errors", t.errors}});
  for (const QueryTally& q : r.queries)
    j["queries"].push_back({{"rpc", q.rpc},
                            {"calls", q.calls},
                            {"failed", q.failed},
                            {"p50_ms", q.p50_ms},
                            {"p95_ms", q.p95_ms},
                            {"p99_ms", q.p99_ms},
                            {"max_ms", q.max_ms},
                            {"errors", q.errors}});
  j["server"] = {{"sampled", !r.samples.empty()},
                 {"rss_at_warmup_mb", r.rss_at_warmup_mb},
                 {"rss_end_mb", r.rss_end_mb},
                 {"rss_max_mb", r.rss_max_mb},
                 {"rss_growth_pct", r.rss_growth_pct},
                 {"rss_slope_mb_per_min", r.rss_slope_mb_per_min},
                 {"cpu_mean_pct", r.server_cpu_mean_pct},
                 {"client_cpu_mean_pct", r.client_cpu_mean_pct}};
  return j.dump(2) + "\n";
}

std::string samplesCsv(const LoadReport& r) {
  std::ostringstream out;
  out << "t_s,server_cpu_pct,server_rss_mb,client_cpu_pct,frames_sent\n";
  char line[160];
  for (const ProcessSample& s : r.samples) {
    std::snprintf(line, sizeof line, "%.3f,%.1f,%.1f,%.1f,%llu\n", s.t_s, s.server_cpu_pct,
                  s.server_rss_mb, s.client_cpu_pct,
                  static_cast<unsigned long long>(s.frames_sent));
    out << line;
  }
  return out.str();
}

std::string reportTable(const LoadReport& r) {
  std::ostringstream out;
  char line[256];
  std::snprintf(line, sizeof line, "%d robots x %.1f Hz for %.0f s (images every %d frames): %s\n",
                r.options.robots, r.options.frame_rate_hz, r.wall_s, r.options.image_every,
                r.lossless() ? "no frame lost, no query failed" : "LOSSES (see below)");
  out << line << "robot  sent  accepted  rejected  late  max lag (s)\n";
  for (size_t i = 0; i < r.robots.size(); ++i) {
    const RobotTally& t = r.robots[i];
    std::snprintf(line, sizeof line, "%5zu %5llu %9llu %9llu %5llu %12.3f\n", i,
                  static_cast<unsigned long long>(t.sent),
                  static_cast<unsigned long long>(t.accepted),
                  static_cast<unsigned long long>(t.rejected),
                  static_cast<unsigned long long>(t.late), t.max_lag_s);
    out << line;
    for (const std::string& e : t.errors) out << "       " << e << "\n";
  }
  out << "query                calls  failed  p50 ms  p95 ms  p99 ms  max ms\n";
  for (const QueryTally& q : r.queries) {
    std::snprintf(line, sizeof line, "%-20s %5llu %7llu %7.1f %7.1f %7.1f %7.1f\n", q.rpc.c_str(),
                  static_cast<unsigned long long>(q.calls),
                  static_cast<unsigned long long>(q.failed), q.p50_ms, q.p95_ms, q.p99_ms,
                  q.max_ms);
    out << line;
    for (const std::string& e : q.errors) out << "       " << e << "\n";
  }
  if (!r.samples.empty()) {
    std::snprintf(line, sizeof line,
                  "server after warm-up: RSS %.1f -> %.1f MB (%+.2f %%, max %.1f, slope %+.2f "
                  "MB/min), CPU %.0f %%; "
                  "client CPU %.0f %%\n",
                  r.rss_at_warmup_mb, r.rss_end_mb, r.rss_growth_pct, r.rss_max_mb,
                  r.rss_slope_mb_per_min, r.server_cpu_mean_pct, r.client_cpu_mean_pct);
    out << line;
  }
  return out.str();
}

}  // namespace pose::load
