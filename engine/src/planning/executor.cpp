#include "pose/planning/executor.hpp"

#include <cmath>
#include <cstdio>

#include "pose/core/rotation.hpp"
#include "pose/planning/arrival_posture.hpp"

namespace pose::planning {
namespace {

constexpr const char* kNothingLeft = "exploration complete: no reachable frontier or open sector left";

/// "(x, y)" with one decimal.
std::string at(double x, double y) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "(%.1f, %.1f)", x, y);
  return buf;
}

std::string describe(const Viewpoint& v) {
  if (v.kind == Viewpoint::Kind::kSemantic) {
    return "semantic viewpoint (object " + std::to_string(v.object_id) + ", sector " + std::to_string(v.sector) +
           ") at " + at(v.position_W.x(), v.position_W.y());
  }
  return "exploration viewpoint at " + at(v.position_W.x(), v.position_W.y());
}

}  // namespace

const char* toString(Executor::State s) {
  switch (s) {
    case Executor::State::kPlan: return "plan";
    case Executor::State::kTravel: return "travel";
    case Executor::State::kAlign: return "align";
    case Executor::State::kRecover: return "recover";
    case Executor::State::kDone: return "done";
  }
  return "?";
}

Executor::Executor(const PlannerConfig& config, const RobotModel& robot, const ExecutorOptions& options)
    : planner_(config, robot), options_(options) {}

void Executor::log(double t_s, const std::string& text) {
  events_.push_back({t_s, text});
  if (plannerProfiling()) std::fprintf(stderr, "%.1f s  %s\n", t_s, text.c_str());
}

std::optional<robot::Command> Executor::finish(const ExecutorInput& in, const std::string& reason,
                                             const std::string& text) {
  state_ = State::kDone;
  end_reason_ = reason;
  log(in.t_s, text);
  return std::nullopt;
}

bool Executor::replan(const ExecutorInput& in, const std::string& why) {
  pending_.reset();
  last_plan_ = planner_.plan(*in.map, in.objects, in.position_W, in.yaw_rad, in.t_s);
  cycle_ms_.push_back(last_plan_.stats.ms);
  last_plan_t_ = in.t_s;
  last_object_count_ = in.objects ? in.objects->objects().size() : 0;
  const std::optional<Viewpoint> previous = target_;
  target_.reset();
  waypoints_.clear();
  if (last_plan_.empty()) return false;
  target_ = last_plan_.tour.front();
  // Commitment: a periodic re-plan keeps the current target while the tour still holds it
  // (two near-equal tours would otherwise swap the first target every cycle and the robot
  // would oscillate between them).
  if (previous && why == "period") {
    for (const Viewpoint& v : last_plan_.tour) {
      if (sameViewpoint(v, *previous)) {
        target_ = v;
        break;
      }
    }
  }
  const bool same = previous && sameViewpoint(*previous, *target_);
  if (!same) {
    blocks_on_target_ = 0;
    log(in.t_s, "plan (" + why + "): next " + describe(*target_) + ", tour of " +
                    std::to_string(last_plan_.tour.size()) + " viewpoints");
  }
  waypoints_ = planner_.pathTo(*target_);
  if (!waypoints_.empty()) waypoints_.erase(waypoints_.begin());  // the robot's own cell
  if (waypoints_.empty()) waypoints_.push_back(target_->position_W);
  state_ = State::kTravel;
  return true;
}

std::optional<robot::Command> Executor::recover(const ExecutorInput& in) {
  // Back up to the latest travelled position at least backup_m away.
  while (!history_.empty() && (history_.back() - in.position_W).norm() < options_.backup_m) history_.pop_back();
  state_ = State::kRecover;
  target_.reset();
  pending_.reset();
  waypoints_.clear();
  if (history_.empty()) return std::nullopt;
  const Vector2d back = history_.back();
  history_.pop_back();
  log(in.t_s, "recover: backing up to " + at(back.x(), back.y()));
  return robot::Command{robot::Command::Kind::kMoveBack, back.x(), back.y(), 0.0};
}

std::optional<robot::Command> Executor::observeSemantic(const ExecutorInput& in) {
  if (!pending_) {
    // Choose the observation once, on arrival: the posture the candidate carries from
    // sampling, re-evaluated only where the map changed along its rays since.
    PendingObservation p;
    p.yaw_rad = target_->yaw_rad;
    p.ask = advisor_ != nullptr;
    if (!p.ask) {
      const semantic::ObjectModel* object = in.objects ? in.objects->find(target_->object_id) : nullptr;
      ArrivalPosture a;
      if (planner_.config().posture_mode == PostureMode::kLevel || object == nullptr) {
        a = chooseArrivalPosture(*in.map, nullptr, in.position_W, in.yaw_rad, target_->yaw_rad, planner_.config(),
                                 planner_.robot());
      } else {
        bool fresh = false;
        a = arrivalPosture(carriedPosture(in, *object, &fresh), in.yaw_rad, target_->yaw_rad, planner_.config(),
                           planner_.robot());
        if (a.tilted) a.how += fresh ? "; re-evaluated (the map changed along its rays)" : "; carried from sampling";
      }
      p.yaw_rad = a.yaw_rad;
      p.tilted = a.tilted;
      p.pitch_rad = a.pitch_rad;
      p.roll_rad = a.roll_rad;
      if (a.tilted) {
        log(in.t_s, "posture at " + describe(*target_) + ": G* " +
                        std::to_string(a.gains.gains[static_cast<size_t>(a.gains.best)]) + " > G0 " +
                        std::to_string(a.gains.level_gain) + ", pitch " +
                        std::to_string(static_cast<int>(std::lround(p.pitch_rad * kRadToDeg))) + " roll " +
                        std::to_string(static_cast<int>(std::lround(p.roll_rad * kRadToDeg))) + " deg, " + a.how);
      }
    }
    pending_ = p;
  }
  if (std::abs(wrapAngle(pending_->yaw_rad - in.yaw_rad)) > options_.yaw_tolerance_rad) {
    state_ = State::kAlign;
    return robot::Command{robot::Command::Kind::kTurn, 0.0, 0.0, pending_->yaw_rad};
  }
  if (pending_->ask) return adviseAndObserve(in);
  const PendingObservation p = *pending_;
  completeObservation(in);
  if (p.tilted) return postureCommand(in, p.pitch_rad, p.roll_rad);
  return robot::Command{robot::Command::Kind::kCapture, in.position_W.x(), in.position_W.y(), in.yaw_rad};
}

void Executor::completeObservation(const ExecutorInput& in) {
  pending_.reset();
  planner_.sectors().retire(target_->object_id, target_->sector);
  ++visited_semantic_;
  log(in.t_s, "observed from " + describe(*target_));
  target_.reset();
  state_ = State::kPlan;
}

std::optional<robot::Command> Executor::adviseAndObserve(const ExecutorInput& in) {
  PendingObservation& p = *pending_;
  if (!p.captured) {  // the panorama the advisor looks at
    p.captured = true;
    return robot::Command{robot::Command::Kind::kCapture, in.position_W.x(), in.position_W.y(), in.yaw_rad};
  }
  if (!p.asked) {
    p.asked = true;
    const PlannerConfig& cfg = planner_.config();
    ArrivalQuery q;
    q.t_s = in.t_s;
    q.position_W = in.position_W;
    q.yaw_rad = in.yaw_rad;
    q.map = in.map;
    q.object = in.objects ? in.objects->find(target_->object_id) : nullptr;
    q.panorama = in.panorama;
    q.grid = &cfg.posture;
    if (q.object != nullptr) q.gains = carriedPosture(in, *q.object, nullptr);
    const ArrivalAdvice a = advisor_->advise(q);
    if (a.ok) {
      p.queue = a.postures_rad;
    } else if (q.gains.adopt) {  // no usable advice: the geometric choice of eq. (4)
      p.queue = {{q.gains.pitch_rad, q.gains.roll_rad}};
    }
    log(in.t_s, "arrival advice at " + describe(*target_) + ": " + std::to_string(p.queue.size()) + " postures" +
                    (a.note.empty() ? "" : " (" + a.note + ")"));
    if (a.wait_s > 0.0) {
      robot::Command w{robot::Command::Kind::kWait, in.position_W.x(), in.position_W.y(), in.yaw_rad};
      w.hold_s = a.wait_s;
      return w;
    }
  }
  if (p.queue.empty()) {
    completeObservation(in);
    return std::nullopt;  // nothing to tilt for: plan on
  }
  const auto [pitch, roll] = p.queue.front();
  p.queue.erase(p.queue.begin());
  if (p.queue.empty()) completeObservation(in);  // resets pending_: p is not used after this
  return postureCommand(in, pitch, roll);
}

PostureGains Executor::carriedPosture(const ExecutorInput& in, const semantic::ObjectModel& object, bool* fresh) {
  // The candidate's own query (its position, yaw and scored box), so an unchanged map
  // returns exactly the posture it was sampled with; a viewpoint without a box (not from a
  // planning cycle) looks into the object's box as it is now.
  const AlignedBox3d box = target_->object_box_W.isEmpty() ? object.box() : target_->object_box_W;
  const size_t misses = planner_.postureCache().misses();
  const PostureGains g = planner_.postureGains(*in.map, planner_.postureQuery(target_->position_W, target_->yaw_rad, box));
  if (fresh != nullptr) *fresh = planner_.postureCache().misses() != misses;
  return g;
}

robot::Command Executor::postureCommand(const ExecutorInput& in, double pitch_rad, double roll_rad) {
  ++postures_;
  robot::Command c{robot::Command::Kind::kObserve, in.position_W.x(), in.position_W.y(), in.yaw_rad};
  c.pitch_rad = pitch_rad;
  c.roll_rad = roll_rad;
  c.hold_s = planner_.robot().posture_hold_s;
  return c;
}

std::optional<robot::Command> Executor::next(const ExecutorInput& in) {
  if (state_ == State::kDone) return std::nullopt;
  // Commands that take no time (captures, zero-length legs) must not repeat forever.
  if (in.t_s > last_call_t_ + 1e-9) {
    last_call_t_ = in.t_s;
    calls_at_same_time_ = 0;
  } else if (++calls_at_same_time_ > options_.max_calls_without_time) {
    return finish(in, "stuck", "stuck: " + std::to_string(calls_at_same_time_) + " commands at " +
                                   at(in.position_W.x(), in.position_W.y()) + " without time passing");
  }
  planner_.integrate(*in.map, in.touched_blocks, have_last_position_ ? last_position_ : in.position_W, in.position_W,
                     in.t_s);
  last_position_ = in.position_W;
  have_last_position_ = true;
  if (history_.empty() || (history_.back() - in.position_W).norm() >= 0.5) history_.push_back(in.position_W);
  if (!started_) {  // look around before the first plan: the map is still empty
    started_ = true;
    log(in.t_s, "start at " + at(in.position_W.x(), in.position_W.y()) + ": initial observation");
    return robot::Command{robot::Command::Kind::kCapture, in.position_W.x(), in.position_W.y(), in.yaw_rad};
  }

  bool force = false;
  std::string why = "period";
  if (in.blocked) {
    if (blocked_streak_ == 0) streak_start_ = in.position_W;
    ++blocked_streak_;
    log(in.t_s, "blocked at " + at(in.position_W.x(), in.position_W.y()) +
                    (target_ ? " on the way to " + describe(*target_) : std::string()));
    if (blocked_streak_ >= options_.max_blocked_streak) {
      return finish(in, "stuck",
                    "stuck: " + std::to_string(blocked_streak_) + " blocked legs in a row near " +
                        at(streak_start_.x(), streak_start_.y()));
    }
    if (target_ && ++blocks_on_target_ >= options_.max_blocks_per_target) {
      log(in.t_s, "excluding " + describe(*target_) + " (blocked " + std::to_string(blocks_on_target_) + " times)");
      planner_.exclude(*target_);
      target_.reset();
    }
    if (blocked_streak_ >= 2) {
      if (auto cmd = recover(in)) return cmd;
    }
    force = true;
    why = "blocked";
  } else if (blocked_streak_ > 0 && (in.position_W - streak_start_).norm() > 0.5) {
    blocked_streak_ = 0;
  }

  // Arrival.
  if (target_ && (in.position_W - target_->position_W).norm() <= options_.arrive_tolerance_m) {
    if (target_->kind == Viewpoint::Kind::kSemantic) {
      if (std::optional<robot::Command> c = observeSemantic(in)) return c;
      force = true;  // observed without a posture (arrival advisor): plan on now
      why = "observed";
    } else {
      // Visited: later tours skip it even if some gain is left (unknown space it cannot see
      // would otherwise keep it first in the tour while the robot stands on it).
      planner_.exclude(*target_);
      target_.reset();
      force = true;
      why = "arrived";
    }
  }

  const size_t objects_now = in.objects ? in.objects->objects().size() : 0;
  if (!force && objects_now != last_object_count_) {
    force = true;
    why = "new object";
  }
  if (force || !target_ || in.t_s - last_plan_t_ >= options_.replan_period_s) {
    if (!replan(in, target_ ? why : (force ? why : "no target"))) {
      return finish(in, "exploration_complete", kNothingLeft);
    }
  }

  // Follow the local path; validate the leg against the current map first.
  for (int attempt = 0; attempt < 2; ++attempt) {
    while (waypoints_.size() > 1 && (waypoints_.front() - in.position_W).norm() < 0.05) {
      waypoints_.erase(waypoints_.begin());
    }
    const Vector2d w = waypoints_.front();
    const Vector2d d = w - in.position_W;
    const double len = d.norm();
    // The robot's own cell may be inside the inflation band: check from 0.3 m on.
    const Vector2d from = len > 0.3 ? Vector2d(in.position_W + d * (0.3 / len)) : w;
    if (len <= 0.3 || planner_.grid().segmentClear(from, w)) {
      if (len <= options_.max_leg_m && waypoints_.size() > 1) waypoints_.erase(waypoints_.begin());
      state_ = State::kTravel;
      return legTowards(in.position_W, w);
    }
    log(in.t_s, "leg to " + at(w.x(), w.y()) + " crosses an obstacle now: re-planning");
    if (!replan(in, "leg invalid")) {
      return finish(in, "exploration_complete", kNothingLeft);
    }
  }
  // Even the fresh plan's first leg is not clear (the robot stands in an inflated band):
  // take it anyway; the simulator or robot reports a real collision as blocked.
  return legTowards(in.position_W, waypoints_.front());
}

robot::Command Executor::legTowards(const Vector2d& from, const Vector2d& w) const {
  const Vector2d d = w - from;
  const double len = d.norm();
  const double step = std::min(len, options_.max_leg_m);
  const Vector2d to = len > 0 ? Vector2d(from + d * (step / len)) : w;
  return robot::Command{robot::Command::Kind::kMove, to.x(), to.y(), 0.0};
}

}  // namespace pose::planning
