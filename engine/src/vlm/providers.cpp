#include "pose/vlm/providers.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <filesystem>
#include <sstream>
#include <mutex>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "pose/core/base64.hpp"
#include "pose/core/error.hpp"
#include "pose/core/file_io.hpp"

namespace pose::vlm {

const char* toString(CallKind kind) {
  switch (kind) {
    case CallKind::kConsult: return "consult";
    case CallKind::kHeartbeat: return "heartbeat";
    case CallKind::kArrival: return "arrival";
  }
  return "?";
}

std::string Request::hash() const {
  // FNV-1a, 64 bit: stable across platforms and runs (std::hash is not).
  uint64_t h = 1469598103934665603ull;
  auto mix = [&](const void* data, size_t n) {
    const auto* p = static_cast<const uint8_t*>(data);
    for (size_t i = 0; i < n; ++i) {
      h ^= p[i];
      h *= 1099511628211ull;
    }
    const uint8_t sep = 0xff;  // field separator
    h ^= sep;
    h *= 1099511628211ull;
  };
  const auto k = static_cast<uint8_t>(kind);
  mix(&k, 1);
  mix(model.data(), model.size());
  mix(system.data(), system.size());
  mix(text.data(), text.size());
  for (const Image& im : images) mix(im.png.data(), im.png.size());
  mix(json_schema.data(), json_schema.size());
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

int64_t estimateTextTokens(const std::string& text) { return static_cast<int64_t>((text.size() + 3) / 4); }

int64_t estimateImageTokens(int width, int height) {
  if (width <= 0 || height <= 0) return 0;
  double w = width, h = height;
  const double fit = std::min(1.0, 2048.0 / std::max(w, h));
  w *= fit;
  h *= fit;
  const double shorter = std::min(1.0, 768.0 / std::min(w, h));
  w *= shorter;
  h *= shorter;
  const int64_t tiles = static_cast<int64_t>(std::ceil(w / 512.0) * std::ceil(h / 512.0));
  return 85 + 170 * tiles;
}

Usage estimateUsage(const Request& request, const std::string& content) {
  Usage u;
  u.prompt_tokens = estimateTextTokens(request.system) + estimateTextTokens(request.text);
  for (const Image& im : request.images) u.prompt_tokens += estimateImageTokens(im.width, im.height);
  u.completion_tokens = estimateTextTokens(content);
  u.estimated = true;
  return u;
}

double modelLatencyS(CallKind kind, const Usage& u) {
  const double p = static_cast<double>(u.prompt_tokens) / 1000.0;
  const double c = static_cast<double>(u.completion_tokens);
  if (kind == CallKind::kHeartbeat) return 0.5 + 0.25 * p + 0.01 * c;
  return 2.0 + 0.5 * p + 0.02 * c;
}

Reply offlineReply(const Request& request, std::string content, const std::string& provider) {
  Reply r;
  r.ok = true;
  r.content = std::move(content);
  r.usage = estimateUsage(request, r.content);
  r.latency_s = modelLatencyS(request.kind, r.usage);
  r.provider = provider;
  return r;
}

std::string base64Encode(const std::vector<uint8_t>& in) { return pose::base64Encode(in.data(), in.size()); }

// ---- record / replay ----------------------------------------------------------------

struct CachedProvider::Impl {
  std::unique_ptr<Provider> inner;
  std::string path;
  Mode mode;
  std::unordered_map<std::string, Reply> replies;
  std::ofstream append;
  std::mutex mutex;  // sessions may call from worker threads (wall-clock mode)
};

CachedProvider::CachedProvider(std::unique_ptr<Provider> inner, const std::string& path, Mode mode)
    : impl_(std::make_unique<Impl>()) {
  impl_->inner = std::move(inner);
  impl_->path = path;
  impl_->mode = mode;
  // A replay needs the file; a record appends to it (and reads what is there first).
  std::istringstream in;
  if (mode == Mode::kReplay || std::filesystem::exists(path)) {
    in.str(readWholeFile(path, mode == Mode::kReplay ? "VLM replay cache" : "VLM record cache", kMaxBinaryFileBytes));
  }
  std::string line;
  for (int no = 1; std::getline(in, line); ++no) {
    if (line.empty()) continue;
    try {
      const nlohmann::json j = nlohmann::json::parse(line);
      Reply r;
      r.ok = true;
      r.content = j.at("content").get<std::string>();
      r.usage.prompt_tokens = j.at("prompt_tokens").get<int64_t>();
      r.usage.completion_tokens = j.at("completion_tokens").get<int64_t>();
      r.usage.estimated = j.at("tokens_estimated").get<bool>();
      r.latency_s = j.at("latency_s").get<double>();
      r.provider = j.at("provider").get<std::string>();
      impl_->replies[j.at("hash").get<std::string>()] = r;
    } catch (const nlohmann::json::exception& e) {
      throw FormatError(path + ":" + std::to_string(no) + ": not a cache record: " + e.what());
    }
  }
  if (mode == Mode::kRecord) {
    if (!impl_->inner) throw InvalidArgument("VLM record mode needs a provider to record");
    impl_->append.open(path, std::ios::app);
    if (!impl_->append) throw IoError("VLM record cache '" + path + "' cannot be opened for appending");
  }
}

CachedProvider::~CachedProvider() = default;

Reply CachedProvider::complete(const Request& request) {
  const std::string h = request.hash();
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    const auto it = impl_->replies.find(h);
    if (it != impl_->replies.end()) {
      Reply r = it->second;
      r.provider = "replay of " + r.provider;
      return r;
    }
  }
  if (impl_->mode == Mode::kReplay) {
    Reply r;
    r.error = "request " + h + " (" + toString(request.kind) + ") is not in the replay cache " + impl_->path;
    r.provider = name();
    return r;
  }
  Reply r = impl_->inner->complete(request);
  if (r.ok) {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    const nlohmann::json j = {{"hash", h},
                              {"kind", toString(request.kind)},
                              {"model", request.model},
                              {"content", r.content},
                              {"prompt_tokens", r.usage.prompt_tokens},
                              {"completion_tokens", r.usage.completion_tokens},
                              {"tokens_estimated", r.usage.estimated},
                              {"latency_s", r.latency_s},
                              {"provider", r.provider}};
    impl_->append << j.dump() << '\n' << std::flush;
    impl_->replies[h] = r;
  }
  return r;
}

std::string CachedProvider::name() const {
  return (impl_->mode == Mode::kReplay ? "replay " : "record ") + impl_->path +
         (impl_->inner ? " of " + impl_->inner->name() : std::string());
}

bool CachedProvider::isModel() const { return impl_->inner ? impl_->inner->isModel() : true; }

size_t CachedProvider::cached() const { return impl_->replies.size(); }

// ---- configuration ------------------------------------------------------------------

ProviderConfig ProviderConfig::fromEnvironment(ProviderConfig c) {
  auto env = [](const char* name, std::string* out) {
    if (const char* v = std::getenv(name); v != nullptr && *v != '\0') *out = v;
  };
  env("POSE_VLM_PROVIDER", &c.kind);
  env("POSE_VLM_BASE_URL", &c.http.base_url);
  env("OPENAI_API_KEY", &c.http.api_key);
  env("POSE_VLM_API_KEY", &c.http.api_key);
  env("POSE_VLM_CONSULT_MODEL", &c.consult_model);
  env("POSE_VLM_HEARTBEAT_MODEL", &c.heartbeat_model);
  env("POSE_VLM_CACHE", &c.cache_path);
  env("POSE_VLM_TOKEN_FIELD", &c.http.token_limit_field);
  std::string latency;
  env("POSE_VLM_LATENCY", &latency);
  if (!latency.empty()) {
    if (latency != "model" && latency != "measured") {
      throw InvalidArgument("POSE_VLM_LATENCY='" + latency + "' is neither 'model' nor 'measured'");
    }
    c.http.modeled_latency = latency == "model";
  }
  std::string timeout;
  env("POSE_VLM_TIMEOUT_S", &timeout);
  if (!timeout.empty()) {
    char* end = nullptr;
    const double t = std::strtod(timeout.c_str(), &end);
    if (end == timeout.c_str() || *end != '\0' || !(t > 0)) {
      throw InvalidArgument("POSE_VLM_TIMEOUT_S='" + timeout + "' is not a positive number of seconds");
    }
    c.http.read_timeout_s = t;
  }
  return c;
}

std::unique_ptr<Provider> makeProvider(const ProviderConfig& c) {
  if (c.kind == "offline") return std::make_unique<OfflineProvider>();
  if (c.kind == "geometric") return std::make_unique<GeometricProvider>();
  if (c.kind == "openai") return std::make_unique<OpenAiCompatibleProvider>(c.http);
  if (c.kind == "record" || c.kind == "replay") {
    if (c.cache_path.empty()) {
      throw InvalidArgument("VLM provider '" + c.kind + "' needs a cache file (POSE_VLM_CACHE or --vlm-cache)");
    }
    if (c.kind == "replay") return std::make_unique<CachedProvider>(nullptr, c.cache_path, CachedProvider::Mode::kReplay);
    return std::make_unique<CachedProvider>(std::make_unique<OpenAiCompatibleProvider>(c.http), c.cache_path,
                                            CachedProvider::Mode::kRecord);
  }
  throw InvalidArgument("VLM provider '" + c.kind + "' is unknown (offline, geometric, openai, record, replay)");
}

}  // namespace pose::vlm
