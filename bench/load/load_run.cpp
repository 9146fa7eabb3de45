#include "load_run.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <thread>

#include "pose/core/random.hpp"
#include "pose/sensors/fusion.hpp"
#include "pose/sensors/lidar_model.hpp"
#include "pose/sensors/omni_camera.hpp"
#include "pose/sim/demo_world.hpp"
#include "process_stat.hpp"
#include "wire/wire.hpp"

namespace pose::load {
namespace {

using Clock = std::chrono::steady_clock;
constexpr size_t kErrorsKept = 5;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

void keep(std::vector<std::string>* errors, const std::string& e) {
  if (errors->size() < kErrorsKept) errors->push_back(e);
}

/// The frames of one lap of the demo loop, encoded once (a robot driver's own encoding is
/// not what this measures): 64 x 1024 returns each, a 1024 x 512 panorama with its
/// instance mask on every image_every-th frame.
struct Lap {
  sim::DemoWorld world;
  std::vector<v1::SensorFrame> frames;
};

Lap makeLap(const LoadOptions& o) {
  Lap lap{sim::makeDemoWorld(o.loop_poses), {}};
  const sensors::LidarModel lidar;
  const sensors::Panorama camera(1024, 512);
  for (size_t k = 0; k < lap.world.trajectory.size(); ++k) {
    const Isometry3d& T = lap.world.trajectory[k];
    const sensors::LidarScan scan = lidar.simulate(lap.world.scene, T, 0, k);
    v1::SensorFrame f;
    *f.mutable_body_pose() = wire::toWire(T);
    wire::encodePoints(scan.points_W, scan.origin_W, f.mutable_cloud());
    if (o.image_every > 0 && k % static_cast<size_t>(o.image_every) == 0) {
      const sensors::CameraFrame cf = camera.render(lap.world.scene, T);
      v1::Image* im = f.add_images();
      wire::encodePng(cf.rgb, im);
      im->set_camera_model("equirectangular");
      wire::setCameraPose(cf.T_W_C, im);
      const auto masks =
          sensors::masksFromInstanceImage(cf.instance, [](int32_t) { return uint16_t{1}; });
      v1::InstanceMask* m = f.add_masks();
      wire::encodeMasks(cf.instance, masks, {"background", "thing"}, m);
      m->set_image_index(0);
    }
    lap.frames.push_back(std::move(f));
  }
  return lap;
}

v1::OpenSessionRequest openRequest(int robot, const Lap& lap, bool images) {
  v1::OpenSessionRequest r;
  r.set_robot_name("load-" + std::to_string(robot));
  r.set_method("sedem");
  *r.mutable_exploration_bounds() = wire::toWire(lap.world.room_W);
  r.add_class_names("background");
  r.add_class_names("thing");
  r.set_panorama_width(1024);
  r.set_panorama_height(512);
  r.set_occupancy_only(!images);
  return r;
}

void addSummary(const v1::StreamSummary& s, RobotTally* t) {
  t->accepted += s.frames_accepted();
  t->rejected += s.frames_rejected();
  for (const std::string& r : s.rejections()) keep(&t->errors, "rejected: " + r);
}

/// One robot: frame k leaves at start + k / rate (never earlier), on one stream that is
/// ended every ack_every_s so the server's summary counts what it accepted.
void streamRobot(const LoadOptions& o, const Lap& lap, int robot, client::RobotClient* c,
                 Clock::time_point start, Clock::time_point end, std::atomic<uint64_t>* frames_sent,
                 RobotTally* t) {
  const double period = 1.0 / o.frame_rate_hz;
  const size_t offset =
      static_cast<size_t>(robot) * lap.frames.size() / static_cast<size_t>(std::max(1, o.robots));
  Clock::time_point last_ack = start;
  for (uint64_t k = 0;; ++k) {
    const Clock::time_point slot = start + seconds(static_cast<double>(k) * period);
    if (slot >= end) break;
    std::this_thread::sleep_until(slot);
    v1::SensorFrame f = lap.frames[(k + offset) % lap.frames.size()];
    const double t_s = static_cast<double>(k) * period;
    f.set_mission_time_s(t_s);
    f.mutable_stamp()->set_seconds(static_cast<int64_t>(t_s));
    f.mutable_stamp()->set_nanos(static_cast<int32_t>((t_s - std::floor(t_s)) * 1e9));
    try {
      c->send(std::move(f));
    } catch (const std::exception& e) {
      keep(&t->errors, e.what());  // the stream broke; the next send opens a new one
    }
    ++t->sent;
    frames_sent->fetch_add(1, std::memory_order_relaxed);
    const double lag = std::chrono::duration<double>(Clock::now() - slot).count();
    t->max_lag_s = std::max(t->max_lag_s, lag);
    if (lag > period) ++t->late;
    if (Clock::now() - last_ack >= seconds(o.ack_every_s)) {
      try {
        addSummary(c->finishStream(), t);
      } catch (const std::exception& e) {
        keep(&t->errors, e.what());
      }
      last_ack = Clock::now();
    }
  }
  try {
    addSummary(c->finishStream(), t);
  } catch (const std::exception& e) {
    keep(&t->errors, e.what());
  }
}

/// The query client's two requests on the first robot's map, built once.
struct Queries {
  v1::CastRaysRequest cast;
  v1::PostureGridRequest posture;
};

Queries makeQueries(const LoadOptions& o, const Lap& lap, const std::string& session) {
  Queries q;
  const auto& poses = lap.world.trajectory;
  std::vector<wire::Ray> rays(static_cast<size_t>(std::max(0, o.cast_rays)));
  for (size_t i = 0; i < rays.size(); ++i) {
    const Vector3d d(gaussianFromCounter(7, i, 0), gaussianFromCounter(7, i, 1),
                     gaussianFromCounter(7, i, 2));
    rays[i] = {poses[i % poses.size()].translation(), d.normalized()};
  }
  q.cast.mutable_map()->set_session_id(session);
  q.cast.set_rays(wire::encodeRays(rays));
  q.cast.set_max_range_m(8.0);
  // Candidates spread over the loop, each facing a 1 m box 1.5 m ahead of it.
  q.posture.mutable_map()->set_session_id(session);
  for (int i = 0; i < o.posture_candidates; ++i) {
    const Isometry3d& T =
        poses[static_cast<size_t>(i) * poses.size() / static_cast<size_t>(o.posture_candidates)];
    const Vector3d ahead = T.linear().col(0);
    const double yaw = std::atan2(ahead.y(), ahead.x());
    const Vector3d c = T.translation() + 1.5 * Vector3d(std::cos(yaw), std::sin(yaw), 0.0);
    v1::PostureQuery* pq = q.posture.add_queries();
    *pq->mutable_sensor() = wire::toWire(Vector3d(T.translation()));
    pq->set_yaw(yaw);
    *pq->mutable_object_box() = wire::toWire(
        AlignedBox3d(c - Vector3d(0.5, 0.5, c.z()), c + Vector3d(0.5, 0.5, 1.0 - c.z())));
  }
  return q;
}

/// Calls at fixed rates; a call that overruns its period delays the next one (no burst).
void runQueries(const LoadOptions& o, const Queries& q, client::RobotClient* c,
                Clock::time_point start, Clock::time_point end, QueryTally* cast,
                QueryTally* posture) {
  struct Lane {
    double period_s;
    std::function<void()> call;
    QueryTally* tally;
    std::vector<double> ms;
    Clock::time_point next;
  };
  std::vector<Lane> lanes;
  if (o.cast_rays_hz > 0 && o.cast_rays > 0)
    lanes.push_back({1.0 / o.cast_rays_hz, [&] { (void)c->castRays(q.cast); }, cast, {}, start});
  if (o.posture_hz > 0 && o.posture_candidates > 0)
    lanes.push_back({1.0 / o.posture_hz, [&] { (void)c->evaluatePostureGrid(q.posture); }, posture, {}, start});
  while (!lanes.empty()) {
    Lane& lane = *std::min_element(lanes.begin(), lanes.end(),
                                   [](const Lane& a, const Lane& b) { return a.next < b.next; });
    if (lane.next >= end) break;
    std::this_thread::sleep_until(lane.next);
    const Clock::time_point t0 = Clock::now();
    try {
      lane.call();
    } catch (const std::exception& e) {
      ++lane.tally->failed;
      keep(&lane.tally->errors, e.what());
    }
    ++lane.tally->calls;
    lane.ms.push_back(1e3 * since(t0));
    lane.next = std::max(lane.next + seconds(lane.period_s), Clock::now());
  }
  for (Lane& lane : lanes) {
    lane.tally->p50_ms = quantile(lane.ms, 0.50);
    lane.tally->p95_ms = quantile(lane.ms, 0.95);
    lane.tally->p99_ms = quantile(lane.ms, 0.99);
    lane.tally->max_ms = quantile(lane.ms, 1.0);
  }
}

/// Server and client CPU and RSS every sample_every_s until `end`.
std::vector<ProcessSample> sample(const LoadOptions& o, pid_t server, Clock::time_point start,
                                  Clock::time_point end, const std::atomic<uint64_t>& frames_sent) {
  std::vector<ProcessSample> out;
  if (server <= 0) {
    std::this_thread::sleep_until(end);
    return out;
  }
  std::optional<ProcessStat> last_server = readProcessStat(server),
                             last_self = readProcessStat(getpid());
  double last_t = 0;
  for (int i = 1;; ++i) {
    const Clock::time_point at = start + seconds(i * o.sample_every_s);
    if (at > end) break;
    std::this_thread::sleep_until(at);
    const std::optional<ProcessStat> s = readProcessStat(server), self = readProcessStat(getpid());
    const double t = since(start);
    if (!s || !last_server || !self || !last_self)
      break;  // the server has gone: the robots say why
    out.push_back({t, 100.0 * (s->cpu_s - last_server->cpu_s) / (t - last_t), s->rss_mb,
                   100.0 * (self->cpu_s - last_self->cpu_s) / (t - last_t), frames_sent.load()});
    last_server = s;
    last_self = self;
    last_t = t;
  }
  std::this_thread::sleep_until(end);
  return out;
}

void summariseSamples(LoadReport* r) {
  std::vector<const ProcessSample*> after;
  for (const ProcessSample& s : r->samples)
    if (s.t_s >= r->options.warmup_s) after.push_back(&s);
  if (after.empty()) return;
  r->rss_at_warmup_mb = after.front()->server_rss_mb;
  r->rss_end_mb = after.back()->server_rss_mb;
  double sx = 0, sy = 0, sxx = 0, sxy = 0, cpu = 0, self = 0;
  for (const ProcessSample* s : after) {
    r->rss_max_mb = std::max(r->rss_max_mb, s->server_rss_mb);
    sx += s->t_s;
    sy += s->server_rss_mb;
    sxx += s->t_s * s->t_s;
    sxy += s->t_s * s->server_rss_mb;
    cpu += s->server_cpu_pct;
    self += s->client_cpu_pct;
  }
  const double n = static_cast<double>(after.size());
  r->rss_growth_pct =
      100.0 * (r->rss_end_mb - r->rss_at_warmup_mb) / std::max(1e-9, r->rss_at_warmup_mb);
  const double den = n * sxx - sx * sx;
  r->rss_slope_mb_per_min = den > 0 ? 60.0 * (n * sxy - sx * sy) / den : 0.0;
  r->server_cpu_mean_pct = cpu / n;
  r->client_cpu_mean_pct = self / n;
}

}  // namespace

bool LoadReport::lossless() const {
  for (const RobotTally& t : robots)
    if (t.accepted != t.sent || t.rejected != 0 || !t.errors.empty()) return false;
  for (const QueryTally& q : queries)
    if (q.failed != 0) return false;
  return true;
}

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double rank = std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(values.size()));
  return values[static_cast<size_t>(std::max(1.0, rank)) - 1];
}

LoadReport runLoad(const LoadOptions& o, const client::ClientOptions& target, pid_t server_pid) {
  if (o.robots < 1 || !(o.frame_rate_hz > 0) || !(o.duration_s > 0) || o.loop_poses < 2 ||
      !(o.sample_every_s > 0))
    throw InvalidArgument(
        "load: robots >= 1, rate > 0, duration > 0, loop poses >= 2 and a sampling period > 0 are "
        "needed");
  const Lap lap = makeLap(o);
  LoadReport report;
  report.options = o;
  report.robots.resize(static_cast<size_t>(o.robots));
  std::vector<std::unique_ptr<client::RobotClient>> clients;
  for (int i = 0; i < o.robots; ++i) {
    clients.push_back(std::make_unique<client::RobotClient>(target));
    report.robots[static_cast<size_t>(i)].session_id =
        clients.back()->open(openRequest(i, lap, o.image_every > 0)).session_id();
  }
  const Queries queries = makeQueries(o, lap, report.robots[0].session_id);
  client::RobotClient query_client(target);
  report.queries.resize(2);
  report.queries[0].rpc = "CastRays";
  report.queries[1].rpc = "EvaluatePostureGrid";

  std::atomic<uint64_t> frames_sent{0};
  const Clock::time_point start = Clock::now(), end = start + seconds(o.duration_s);
  std::vector<std::thread> threads;
  for (int i = 0; i < o.robots; ++i)
    threads.emplace_back(streamRobot, std::cref(o), std::cref(lap), i,
                         clients[static_cast<size_t>(i)].get(), start, end, &frames_sent,
                         &report.robots[static_cast<size_t>(i)]);
  threads.emplace_back(runQueries, std::cref(o), std::cref(queries), &query_client, start, end,
                       &report.queries[0], &report.queries[1]);
  report.samples = sample(o, server_pid, start, end, frames_sent);
  for (std::thread& t : threads) t.join();
  report.wall_s = since(start);
  for (size_t i = 0; i < clients.size(); ++i) {
    try {
      clients[i]->close(false);
    } catch (const std::exception& e) {
      keep(&report.robots[i].errors, std::string("close: ") + e.what());
    }
  }
  summariseSamples(&report);
  return report;
}

}  // namespace pose::load
