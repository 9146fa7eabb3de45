#include "pose/vlm/session.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pose::vlm {

const char* toString(SessionState s) {
  switch (s) {
    case SessionState::kObserving: return "OBSERVING";
    case SessionState::kConsulting: return "CONSULTING";
    case SessionState::kMonitoring: return "MONITORING";
    case SessionState::kClosed: return "CLOSED";
  }
  return "?";
}

CallRunner::Pending CallRunner::submit(Request request, double t_s) {
  Pending p;
  p.t_submit_s = t_s;
  p.request = request;
  Provider* provider = &provider_;
  // Simulated time: deferred, i.e. run on the first poll — deterministic, one thread.
  const auto policy = clock_ == Clock::kSimulated ? std::launch::deferred : std::launch::async;
  p.reply = std::async(policy, [provider, req = std::move(request)] {
              try {
                return provider->complete(req);
              } catch (const std::exception& e) {  // providers should not throw; never let it escape
                Reply r;
                r.error = std::string("provider threw: ") + e.what();
                r.provider = provider->name();
                return r;
              }
            }).share();
  return p;
}

std::optional<Reply> CallRunner::poll(const Pending& p, double t_s) const {
  if (clock_ == Clock::kWallClock) {
    if (p.reply.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return std::nullopt;
    return p.reply.get();
  }
  const Reply& r = p.reply.get();  // runs the deferred call once
  if (t_s + 1e-9 < p.t_submit_s + r.latency_s) return std::nullopt;
  return r;
}

ObjectSession::ObjectSession(uint32_t object_id, const SessionOptions& options, CallRunner& runner, Observer observer)
    : id_(object_id), options_(options), runner_(runner), observer_(std::move(observer)) {}

void ObjectSession::to(SessionState s, double t_s, const std::string& why) {
  if (s == state_) return;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.1f s: ", t_s);
  transitions_.push_back(std::string(buf) + toString(state_) + " -> " + toString(s) + " (" + why + ")");
  state_ = s;
}

void ObjectSession::record(const CallRecord& r) {
  usage_.add(r.reply.usage);
  if (observer_) observer_(r);
}

ConsultInputs ConsultInputs::of(const ConsultFacts& f) {
  ConsultInputs in;
  std::vector<uint64_t> reach;
  for (const planning::CandidateRow& r : f.table) {
    if (!r.sector_open) continue;
    in.open_ids.push_back(r.id);
    reach.insert(reach.end(), r.reach_keys.begin(), r.reach_keys.end());
  }
  std::sort(in.open_ids.begin(), in.open_ids.end());
  std::sort(reach.begin(), reach.end());
  in.reach = static_cast<size_t>(std::unique(reach.begin(), reach.end()) - reach.begin());
  for (const SectorFacts& sf : f.sectors) {
    if (sf.seen) in.seen_tints.emplace_back(sf.sector, sf.tint_fraction);
  }
  return in;
}

bool ConsultInputs::closeTo(const ConsultInputs& o, double tolerance) const {
  if (open_ids != o.open_ids || seen_tints.size() != o.seen_tints.size()) return false;
  for (size_t i = 0; i < seen_tints.size(); ++i) {
    if (seen_tints[i].first != o.seen_tints[i].first) return false;
    if (std::abs(seen_tints[i].second - o.seen_tints[i].second) > tolerance) return false;
  }
  const double allowed = std::max(20.0, tolerance * static_cast<double>(std::max(reach, o.reach)));
  return std::abs(static_cast<double>(reach) - static_cast<double>(o.reach)) <= allowed;
}

void ObjectSession::consultOrRenew(const SessionObservation& obs, const RequestBuilder& build) {
  Request req = build(CallKind::kConsult);
  if (options_.skip_unchanged && verdict_ && verdict_inputs_ && !heartbeat_stale_ &&
      (obs.centroid_W - verdict_centroid_).norm() <= options_.drift_tolerance_m &&
      ConsultInputs::of(req.facts).closeTo(*verdict_inputs_, options_.input_tolerance)) {
    // Nothing a verdict depends on has moved: the answer would be the same one.
    // The centroid and the inputs stay the consulted ones: slow drift still adds up.
    ++skipped_;
    last_consult_t_ = obs.t_s;
    verdict_t_ = obs.t_s;
    verdict_voxels_ = obs.voxels;
    history_.voxels_at_last_consult = obs.voxels;  // the heartbeat's growth baseline
    heartbeat_voxels_ = obs.voxels;
    heartbeat_retired_ = obs.retired_sectors;
    last_heartbeat_t_ = obs.t_s;
    to(SessionState::kMonitoring, obs.t_s, "consult skipped: its inputs match the verdict's; verdict renewed");
    return;
  }
  submit(CallKind::kConsult, obs, std::move(req));
  to(SessionState::kConsulting, obs.t_s, "consult submitted");
}

void ObjectSession::submit(CallKind kind, const SessionObservation& obs, Request req) {
  pending_kind_ = kind;
  if (kind == CallKind::kConsult) heartbeat_stale_ = false;
  pending_centroid_ = obs.centroid_W;
  pending_voxels_ = obs.voxels;
  pending_ = runner_.submit(std::move(req), obs.t_s);
  if (kind == CallKind::kConsult) {
    last_consult_t_ = obs.t_s;
    ++consults_;
  } else {
    last_heartbeat_t_ = obs.t_s;
    heartbeat_voxels_ = obs.voxels;
    heartbeat_retired_ = obs.retired_sectors;
    ++heartbeats_;
  }
}

void ObjectSession::finishConsult(const Reply& reply, const SessionObservation& obs) {
  CallRecord rec{id_, CallKind::kConsult, pending_->t_submit_s, obs.t_s, pending_->request, reply, ""};
  ConsultRecord cr;
  cr.t_s = pending_->t_submit_s;
  std::string error;
  std::optional<Verdict> v;
  if (reply.ok) {
    std::vector<int> ids;  // the candidates the request offered
    for (const planning::CandidateRow& r : pending_->request.facts.table) ids.push_back(r.id);
    v = parseVerdict(reply.content, ids, options_.max_keep, &error);
  }
  if (!reply.ok || !v) {
    ++failures_;
    rec.outcome = "failed: " + (reply.ok ? error : reply.error);
    cr.outcome = rec.outcome;
    waiting_retry_ = true;
    retry_at_ = obs.t_s + options_.retry_wait_s;
  } else {
    cr.keep = v->keep;
    cr.confidence = v->confidence;
    cr.done = v->done;
    cr.reason = v->reason;
    const double drift = (obs.centroid_W - pending_centroid_).norm();
    if (obs.t_s > pending_->t_submit_s + options_.ttl_s) {
      rec.outcome = cr.outcome = "late";  // expired before it arrived
      to(SessionState::kObserving, obs.t_s, "reply arrived after its T_ttl");
    } else if (drift > options_.drift_tolerance_m) {
      rec.outcome = cr.outcome = "drifted";
      to(SessionState::kObserving, obs.t_s, "object centroid drifted while the consult ran");
    } else {
      rec.outcome = cr.outcome = "accepted";
      verdict_ = *v;
      verdict_t_ = pending_->t_submit_s;  // the observations it judged
      verdict_centroid_ = pending_centroid_;
      verdict_voxels_ = pending_voxels_;
      verdict_inputs_ = ConsultInputs::of(pending_->request.facts);
      heartbeat_voxels_ = obs.voxels;
      heartbeat_retired_ = obs.retired_sectors;
      last_heartbeat_t_ = obs.t_s;
      to(SessionState::kMonitoring, obs.t_s, "verdict keep " + std::to_string(v->keep.size()) + (v->done ? ", done" : ""));
    }
  }
  history_.records.push_back(cr);
  history_.voxels_at_last_consult = pending_voxels_;
  pending_.reset();
  record(rec);
}

void ObjectSession::tick(const SessionObservation& obs, const RequestBuilder& build) {
  // [1] cacheObservations
  if (!seen_) {
    seen_ = true;
    history_.first_seen_s = obs.t_s;
  }
  history_.t_s = obs.t_s;
  history_.consult_count = consults_;
  const auto grown = [&](size_t since) {
    return since > 0 && static_cast<double>(obs.voxels) > (1.0 + options_.regrow_fraction) * static_cast<double>(since);
  };

  switch (state_) {
    case SessionState::kObserving:  // [2]
      if (obs.t_s - last_consult_t_ >= options_.consult_period_s) consultOrRenew(obs, build);
      break;
    case SessionState::kConsulting:
      if (pending_) {  // [4] / [6]
        if (const std::optional<Reply> r = runner_.poll(*pending_, obs.t_s)) finishConsult(*r, obs);
      } else if (waiting_retry_ && obs.t_s >= retry_at_) {  // [7]: waited; consult again
        waiting_retry_ = false;
        submit(CallKind::kConsult, obs, build(CallKind::kConsult));
      }
      break;
    case SessionState::kMonitoring: {  // [8]–[11]
      if (pending_) {
        if (const std::optional<Reply> r = runner_.poll(*pending_, obs.t_s)) {
          CallRecord rec{id_, CallKind::kHeartbeat, pending_->t_submit_s, obs.t_s, pending_->request, *r, ""};
          std::string error;
          const std::optional<HeartbeatAnswer> a = r->ok ? parseHeartbeat(r->content, &error) : std::nullopt;
          if (!r->ok || !a) ++failures_;
          rec.outcome = !r->ok ? "failed: " + r->error : !a ? "failed: " + error : a->status;
          pending_.reset();
          record(rec);
          if (!a || !a->ok()) {
            heartbeat_stale_ = a.has_value();  // the verdict was judged stale: consult, never renew
            to(SessionState::kObserving, obs.t_s, "heartbeat: " + rec.outcome);
          }
        }
        break;
      }
      const bool expired = obs.t_s > verdict_t_ + options_.ttl_s ||
                           (obs.centroid_W - verdict_centroid_).norm() > options_.drift_tolerance_m;
      if (obs.new_object_nearby) {
        to(SessionState::kObserving, obs.t_s, "new object nearby");
      } else if (grown(verdict_voxels_)) {
        to(SessionState::kObserving, obs.t_s, "object grew since the verdict");
      } else if (expired) {
        to(SessionState::kObserving, obs.t_s, "verdict expired");
      } else if (obs.t_s - last_consult_t_ >= options_.idle_periods * options_.consult_period_s) {
        to(SessionState::kClosed, obs.t_s, "idle: no consult for " + std::to_string(options_.idle_periods) + " periods");
      } else if (obs.t_s - last_heartbeat_t_ >= options_.heartbeat_period_s &&
                 (obs.voxels != heartbeat_voxels_ || obs.retired_sectors != heartbeat_retired_)) {
        submit(CallKind::kHeartbeat, obs, build(CallKind::kHeartbeat));  // only when something changed to re-check
      }
      break;
    }
    case SessionState::kClosed:
      if (grown(verdict_voxels_) || obs.new_object_nearby) {
        to(SessionState::kObserving, obs.t_s, "reopened: the object changed");
      }
      break;
  }
}

std::optional<std::vector<int>> ObjectSession::keep(double t_s, const Vector3d& centroid_W) const {
  if (!verdict_) return std::nullopt;
  if (state_ != SessionState::kClosed) {
    if (t_s > verdict_t_ + options_.ttl_s) return std::nullopt;
    if ((centroid_W - verdict_centroid_).norm() > options_.drift_tolerance_m) return std::nullopt;
  }
  return verdict_->keep;
}

}  // namespace pose::vlm
