#pragma once
// A provider that answers from a script, for session tests.
#include <deque>
#include <string>

#include "pose/vlm/call.hpp"

namespace pose::vlm::test {

class ScriptedProvider : public Provider {
 public:
  /// Queues a reply; `content` empty with ok = false is an API failure.
  void push(const std::string& content, double latency_s = 2.0, bool ok = true) {
    Reply r;
    r.ok = ok;
    r.content = content;
    r.error = ok ? "" : "HTTP 500 from the script";
    r.latency_s = latency_s;
    r.usage = {100, 10, true};
    r.provider = name();
    replies_.push_back(r);
  }
  Reply complete(const Request& request) override {
    requests.push_back(request);
    if (replies_.empty()) {
      Reply r;
      r.error = "script exhausted";
      return r;
    }
    Reply r = replies_.front();
    replies_.pop_front();
    return r;
  }
  std::string name() const override { return "script"; }
  bool isModel() const override { return true; }
  std::vector<Request> requests;

 private:
  std::deque<Reply> replies_;
};

/// A request whose table offers candidates 1..n (what a verdict is validated against).
inline Request requestWithCandidates(CallKind kind, int n) {
  Request r;
  r.kind = kind;
  r.text = std::string(toString(kind)) + " request";
  for (int id = 1; id <= n; ++id) {
    planning::CandidateRow row;
    row.id = id;
    row.sector = (id - 1) / 3;
    r.facts.table.push_back(row);
  }
  return r;
}

}  // namespace pose::vlm::test
