#pragma once
/// The NextCommand calls of one session that wait for frames the robot has sent but the
/// server has not mapped yet. Not thread-safe: the session calls it under its own lock, and
/// runs the returned callbacks after releasing it.
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <vector>

namespace pose::service {

class FrameWaiters {
 public:
  using Clock = std::chrono::steady_clock;
  using Ready = std::function<void(bool)>;

  /// Parks a waiter for `frames` mapped frames, expiring at `expires`; returns its ticket.
  uint64_t add(uint64_t frames, Clock::time_point expires, Ready ready);
  /// Removes a waiter that has not run yet; false if it already ran (or never existed).
  bool cancel(uint64_t ticket);
  /// Removes and returns the waiters whose frame count `mapped` reaches (to run with true).
  std::vector<Ready> reached(uint64_t mapped);
  /// Removes and returns the waiters past their expiry at `now` (to run with false).
  std::vector<Ready> expired(Clock::time_point now);
  /// A ticket for something else that needs one (watchers share the numbering).
  uint64_t nextTicket() { return next_ticket_++; }
  size_t size() const { return waiters_.size(); }

 private:
  struct Waiter {
    uint64_t frames;
    Clock::time_point expires;
    Ready ready;
  };
  /// Removes and returns the waiters for which done(waiter) holds, in ticket order.
  template <typename Pred>
  std::vector<Ready> take(Pred&& done);

  std::map<uint64_t, Waiter> waiters_;  // by ticket
  uint64_t next_ticket_ = 1;
};

}  // namespace pose::service
