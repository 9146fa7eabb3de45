#include "server/frame_waiters.hpp"

namespace pose::service {

uint64_t FrameWaiters::add(uint64_t frames, Clock::time_point expires, Ready ready) {
  const uint64_t ticket = next_ticket_++;
  waiters_.emplace(ticket, Waiter{frames, expires, std::move(ready)});
  return ticket;
}

bool FrameWaiters::cancel(uint64_t ticket) { return waiters_.erase(ticket) > 0; }

template <typename Pred>
std::vector<FrameWaiters::Ready> FrameWaiters::take(Pred&& done) {
  std::vector<Ready> out;
  for (auto it = waiters_.begin(); it != waiters_.end();) {
    if (done(it->second)) {
      out.push_back(std::move(it->second.ready));
      it = waiters_.erase(it);
    } else {
      ++it;
    }
  }
  return out;
}

std::vector<FrameWaiters::Ready> FrameWaiters::reached(uint64_t mapped) {
  return take([mapped](const Waiter& w) { return w.frames <= mapped; });
}

std::vector<FrameWaiters::Ready> FrameWaiters::expired(Clock::time_point now) {
  return take([now](const Waiter& w) { return w.expires <= now; });
}

}  // namespace pose::service
