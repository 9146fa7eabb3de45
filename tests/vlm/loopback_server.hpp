#pragma once
// A loopback HTTP server that speaks enough of Chat Completions for the client tests.
#include <atomic>
#include <chrono>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include <httplib.h>
#include <nlohmann/json.hpp>

namespace pose::vlm::test {

/// The body of a Chat Completions reply whose message content is `content`.
inline std::string chatReply(const std::string& content, bool with_usage = true) {
  nlohmann::json j = {{"id", "chatcmpl-test"},
                      {"object", "chat.completion"},
                      {"choices", {{{"index", 0},
                                    {"message", {{"role", "assistant"}, {"content", content}}},
                                    {"finish_reason", "stop"}}}}};
  if (with_usage) j["usage"] = {{"prompt_tokens", 1234}, {"completion_tokens", 56}, {"total_tokens", 1290}};
  return j.dump();
}

struct Response {
  int status = 200;
  std::string body;
  double delay_s = 0.0;
};

class LoopbackServer {
 public:
  using Handler = std::function<Response(const httplib::Request&)>;
  explicit LoopbackServer(Handler handler) : handler_(std::move(handler)) {
    server_.Post("/v1/chat/completions", [this](const httplib::Request& req, httplib::Response& res) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        last_body_ = req.body;
        last_auth_ = req.get_header_value("Authorization");
        ++requests_;
      }
      const Response r = handler_(req);
      if (r.delay_s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(r.delay_s));
      res.status = r.status;
      res.set_content(r.body, "application/json");
    });
    port_ = server_.bind_to_any_port("127.0.0.1");
    thread_ = std::thread([this] { server_.listen_after_bind(); });
    while (!server_.is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ~LoopbackServer() {
    server_.stop();
    thread_.join();
  }
  std::string baseUrl() const { return "http://127.0.0.1:" + std::to_string(port_) + "/v1"; }
  std::string lastBody() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_body_;
  }
  std::string lastAuthorization() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_auth_;
  }
  int requests() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return requests_;
  }

 private:
  Handler handler_;
  httplib::Server server_;
  int port_ = 0;
  std::thread thread_;
  mutable std::mutex mutex_;
  std::string last_body_, last_auth_;
  int requests_ = 0;
};

}  // namespace pose::vlm::test
