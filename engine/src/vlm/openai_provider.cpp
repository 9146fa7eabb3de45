// OpenAI-compatible Chat Completions over libcurl (DESIGN.md §9). The same request works
// against api.openai.com, llama.cpp's server, vLLM and Ollama's /v1 endpoint: images as
// base64 PNG data URLs, the reply constrained by response_format json_schema.
#include <chrono>
#include <mutex>

#include <curl/curl.h>
#include <nlohmann/json.hpp>

#include "pose/vlm/providers.hpp"

namespace pose::vlm {
namespace {

using nlohmann::json;

/// A Chat Completions reply is a few kB; an endpoint that sends more than this (a
/// misconfigured proxy, a hostile server) is cut off instead of filling memory.
constexpr size_t kMaxReplyBytes = size_t{16} << 20;

struct ReplyBody {
  std::string text;
  bool cut = false;  ///< the endpoint sent more than kMaxReplyBytes
};

size_t appendBody(char* data, size_t size, size_t n, void* user) {
  auto* body = static_cast<ReplyBody*>(user);
  if (body->text.size() + size * n > kMaxReplyBytes) {
    body->cut = true;
    return 0;  // libcurl ends the transfer (CURLE_WRITE_ERROR)
  }
  body->text.append(data, size * n);
  return size * n;
}

void curlGlobalInit() {
  static std::once_flag once;
  std::call_once(once, [] { curl_global_init(CURL_GLOBAL_DEFAULT); });
}

}  // namespace

OpenAiCompatibleProvider::OpenAiCompatibleProvider(const HttpOptions& options) : options_(options) { curlGlobalInit(); }

std::string OpenAiCompatibleProvider::requestBody(const Request& request, const HttpOptions& options) {
  json content = json::array();
  content.push_back({{"type", "text"}, {"text", request.text}});
  for (const Image& im : request.images) {
    content.push_back({{"type", "image_url"},
                       {"image_url", {{"url", "data:image/png;base64," + base64Encode(im.png)}, {"detail", "high"}}}});
  }
  json body = {{"model", request.model},
               {"messages", json::array({{{"role", "system"}, {"content", request.system}},
                                         {{"role", "user"}, {"content", content}}})},
               {"temperature", options.temperature}};
  body[options.token_limit_field] = request.max_completion_tokens;
  if (!request.json_schema.empty()) {
    body["response_format"] = {{"type", "json_schema"},
                               {"json_schema",
                                {{"name", request.schema_name.empty() ? "reply" : request.schema_name},
                                 {"schema", json::parse(request.json_schema)},
                                 {"strict", true}}}};
  }
  return body.dump();
}

Reply OpenAiCompatibleProvider::complete(const Request& request) {
  Reply r;
  r.provider = name();
  const auto t0 = std::chrono::steady_clock::now();
  auto finish = [&](Reply& out) -> Reply& {
    out.latency_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (options_.modeled_latency && out.ok) out.latency_s = modelLatencyS(request.kind, out.usage);
    return out;
  };
  std::string body;
  try {
    body = requestBody(request, options_);
  } catch (const json::exception& e) {
    r.error = std::string("cannot build the request: ") + e.what();
    return finish(r);
  }
  CURL* curl = curl_easy_init();
  if (curl == nullptr) {
    r.error = "libcurl could not create a handle";
    return finish(r);
  }
  ReplyBody reply_body;
  const std::string& response = reply_body.text;
  curl_slist* headers = curl_slist_append(nullptr, "Content-Type: application/json");
  if (!options_.api_key.empty()) headers = curl_slist_append(headers, ("Authorization: Bearer " + options_.api_key).c_str());
  std::string url = options_.base_url;
  while (!url.empty() && url.back() == '/') url.pop_back();
  url += "/chat/completions";
  curl_easy_setopt(curl, CURLOPT_URL, url.c_str());
  curl_easy_setopt(curl, CURLOPT_HTTPHEADER, headers);
  curl_easy_setopt(curl, CURLOPT_POSTFIELDS, body.c_str());
  curl_easy_setopt(curl, CURLOPT_POSTFIELDSIZE_LARGE, static_cast<curl_off_t>(body.size()));
  curl_easy_setopt(curl, CURLOPT_WRITEFUNCTION, appendBody);
  curl_easy_setopt(curl, CURLOPT_WRITEDATA, &reply_body);
  curl_easy_setopt(curl, CURLOPT_CONNECTTIMEOUT_MS, static_cast<long>(options_.connect_timeout_s * 1000));
  curl_easy_setopt(curl, CURLOPT_TIMEOUT_MS, static_cast<long>(options_.read_timeout_s * 1000));
  curl_easy_setopt(curl, CURLOPT_NOSIGNAL, 1L);  // timeouts from worker threads
  const CURLcode rc = curl_easy_perform(curl);
  long status = 0;
  curl_easy_getinfo(curl, CURLINFO_RESPONSE_CODE, &status);
  curl_slist_free_all(headers);
  curl_easy_cleanup(curl);
  if (reply_body.cut) {
    r.error = "the reply from " + url + " passed " + std::to_string(kMaxReplyBytes >> 20) +
              " MiB (a Chat Completions reply is a few kB): not read further";
    return finish(r);
  }
  if (rc != CURLE_OK) {
    r.error = std::string("HTTP request to ") + url + " failed: " + curl_easy_strerror(rc);
    return finish(r);
  }
  if (status < 200 || status >= 300) {
    r.error = "HTTP " + std::to_string(status) + " from " + url + ": " + response.substr(0, 200);
    return finish(r);
  }
  try {
    const json j = json::parse(response);
    const json& msg = j.at("choices").at(0).at("message");
    if (!msg.contains("content") || !msg["content"].is_string()) {
      r.error = "reply has no message content" + (msg.contains("refusal") ? " (refusal: " + msg["refusal"].dump() + ")" : "");
      return finish(r);
    }
    r.content = msg["content"].get<std::string>();
    if (j.contains("usage") && j["usage"].is_object() && j["usage"].contains("prompt_tokens")) {
      r.usage.prompt_tokens = j["usage"]["prompt_tokens"].get<int64_t>();
      r.usage.completion_tokens = j["usage"].value("completion_tokens", int64_t{0});
      r.usage.estimated = false;
    } else {
      r.usage = estimateUsage(request, r.content);
    }
    r.ok = true;
  } catch (const json::exception& e) {
    r.error = std::string("not a Chat Completions reply: ") + e.what();
  }
  return finish(r);
}

}  // namespace pose::vlm
