#include "server/planning_server.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>

#include "pose/core/error.hpp"
#include "pose/core/file_io.hpp"
#include "server/services.hpp"

namespace pose::service {
namespace {

std::string readFile(const std::string& path, const char* what) {
  return readWholeFile(path, std::string("the TLS ") + what, kMaxTextFileBytes);
}

/// The TLS files hold what their names say (gRPC only reports "cannot listen" otherwise).
void checkPem(const std::string& pem, const std::string& path, bool key) {
  const bool has_key = pem.find("PRIVATE KEY-----") != std::string::npos;
  const bool has_cert = pem.find("-----BEGIN CERTIFICATE-----") != std::string::npos;
  if (key && !has_key) {
    throw InvalidArgument("the TLS key file '" + path + "' holds " +
                          (has_cert ? std::string("a certificate, not a private key")
                                    : std::string("no PEM private key")) +
                          " (--tls-key takes the key, --tls-cert the certificate)");
  }
  if (!key && !has_cert) {
    throw InvalidArgument("the TLS certificate file '" + path + "' holds " +
                          (has_key ? std::string("a private key, not a certificate")
                                   : std::string("no PEM certificate")) +
                          " (--tls-cert takes the certificate, --tls-key the key)");
  }
}

bool within(double v, double lo, double hi) { return v >= lo && v <= hi; }  // false for NaN

/// What the options must be before anything binds; CLI11's range checks let a NaN through,
/// and gRPC binds "host:99999" to some other port instead of failing.
void validateOptions(const ServerOptions& o) {
  if (o.tls_cert_path.empty() != o.tls_key_path.empty()) {
    throw InvalidArgument("TLS needs both a certificate and a key (got only one)");
  }
  if (o.max_message_bytes <= 0) throw InvalidArgument("max_message_bytes must be > 0");
  if (!(o.wal_sync_ms > 0) || !(o.snapshot_interval_s > 0)) {
    throw InvalidArgument("wal_sync_ms and snapshot_interval_s must be > 0");
  }
  const size_t colon = o.listen.rfind(':');
  const std::string port = colon == std::string::npos ? "" : o.listen.substr(colon + 1);
  if (!port.empty() && port.find_first_not_of("0123456789") == std::string::npos &&
      (port.size() > 5 || std::stoi(port) > 65535)) {
    throw InvalidArgument("--listen '" + o.listen + "': port " + port + " is not in [0, 65535]");
  }
  requireArgument(within(o.frame_wait_s, 0.0, ServerOptions::kMaxFrameWaitS), "ServerOptions", "frame_wait_s (--frame-wait)",
                  o.frame_wait_s, "must lie in [0, 3600]");
  const ServiceLimits& l = o.limits;
  requireArgument(l.max_session_area_m2 > 0 && std::isfinite(l.max_session_area_m2), "ServiceLimits",
                  "max_session_area_m2", l.max_session_area_m2, "must be finite and > 0");
  requireArgument(l.max_session_height_m > 0 && std::isfinite(l.max_session_height_m), "ServiceLimits",
                  "max_session_height_m", l.max_session_height_m, "must be finite and > 0");
  requireArgument(within(l.max_coordinate_m, 1.0, 1e6), "ServiceLimits", "max_coordinate_m", l.max_coordinate_m,
                  "must lie in [1, 1e6]");
  requireArgument(l.max_tsp_time_ms > 0 && std::isfinite(l.max_tsp_time_ms), "ServiceLimits", "max_tsp_time_ms",
                  l.max_tsp_time_ms, "must be finite and > 0");
}

/// The state folder exists (or is made) and takes files: found at start, not when the first
/// robot's session cannot be saved.
void requireWritableDir(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  const std::filesystem::path probe = dir / ".pose_write_probe";
  if (!ec) {
    std::ofstream(probe) << "";
    if (!std::filesystem::exists(probe, ec)) ec = std::make_error_code(std::errc::permission_denied);
    std::error_code ignored;
    std::filesystem::remove(probe, ignored);
  }
  if (ec) throw IoError("--state-dir '" + dir.string() + "' cannot hold the server's state (" + ec.message() + ")");
}

}  // namespace

struct PlanningServer::Impl {
  explicit Impl(ServerOptions o)
      : state(std::move(o)), sessions(state), sensors(state), planner(state), queries(state) {}

  ServerState state;
  SessionsService sessions;
  SensorsService sensors;
  PlannerService planner;
  QueriesService queries;
  std::unique_ptr<grpc::Server> server;
  int port = 0;
  bool stopped = false;
  std::mutex mu;
  std::condition_variable cv;
  std::thread housekeeping;  // expires NextCommand waits, syncs the frame logs
  std::thread snapshots;     // periodic snapshots (they may take a while: not on housekeeping)
};

PlanningServer::PlanningServer(ServerOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}

PlanningServer::~PlanningServer() { shutdown(0.0); }

void PlanningServer::start() {
  const ServerOptions& o = impl_->state.options();
  validateOptions(o);
  if (!o.state_dir.empty()) requireWritableDir(o.state_dir);
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  std::shared_ptr<grpc::ServerCredentials> creds;
  if (!o.tls_cert_path.empty()) {
    grpc::SslServerCredentialsOptions ssl;
    const std::string key = readFile(o.tls_key_path, "key"), cert = readFile(o.tls_cert_path, "certificate");
    checkPem(key, o.tls_key_path, true);
    checkPem(cert, o.tls_cert_path, false);
    ssl.pem_key_cert_pairs.push_back({key, cert});
    creds = grpc::SslServerCredentials(ssl);
  } else {
    creds = grpc::InsecureServerCredentials();
  }
  builder.AddListeningPort(o.listen, creds, &impl_->port);
  builder.SetMaxReceiveMessageSize(o.max_message_bytes);
  builder.SetMaxSendMessageSize(o.max_message_bytes);
  builder.RegisterService(&impl_->sessions);
  builder.RegisterService(&impl_->sensors);
  builder.RegisterService(&impl_->planner);
  builder.RegisterService(&impl_->queries);
  impl_->server = builder.BuildAndStart();
  if (!impl_->server || impl_->port == 0) throw IoError("cannot listen on '" + o.listen + "'");
  impl_->server->GetHealthCheckService()->SetServingStatus(true);
  impl_->housekeeping = std::thread([impl = impl_.get()] {
    const auto sync_every = std::chrono::duration<double, std::milli>(impl->state.options().wal_sync_ms);
    auto last_sync = std::chrono::steady_clock::now();
    std::unique_lock lock(impl->mu);
    while (!impl->stopped) {
      impl->cv.wait_for(lock, std::chrono::milliseconds(impl->state.options().wal_sync_ms < 200 ? 20 : 200));
      lock.unlock();
      impl->state.expireWaits();
      if (impl->state.options().wal_sync == WalSync::kInterval && std::chrono::steady_clock::now() - last_sync >= sync_every) {
        impl->state.syncLogs();
        last_sync = std::chrono::steady_clock::now();
      }
      lock.lock();
    }
  });
  impl_->snapshots = std::thread([impl = impl_.get()] {
    std::unique_lock lock(impl->mu);
    while (!impl->stopped) {
      impl->cv.wait_for(lock, std::chrono::seconds(1));
      if (impl->stopped) break;
      lock.unlock();
      impl->state.snapshotDue();
      lock.lock();
    }
  });
  impl_->state.log("info", "listening", {{"address", o.listen}, {"port", impl_->port},
                                         {"tls", !o.tls_cert_path.empty()}, {"auth", !o.token.empty()},
                                         {"state_dir", o.state_dir.string()},
                                         {"max_message_bytes", o.max_message_bytes},
                                         {"wal_sync", walSyncName(o.wal_sync)},
                                         {"snapshot_interval_s", o.snapshot_interval_s}});
}

int PlanningServer::port() const { return impl_->port; }

void PlanningServer::shutdown(double grace_s) {
  if (std::isnan(grace_s)) grace_s = 0.0;
  {
    std::lock_guard lock(impl_->mu);
    if (impl_->stopped) return;
    impl_->stopped = true;
  }
  impl_->cv.notify_all();
  if (impl_->housekeeping.joinable()) impl_->housekeeping.join();
  if (impl_->snapshots.joinable()) impl_->snapshots.join();
  if (!impl_->server) return;
  const auto t0 = std::chrono::steady_clock::now();
  impl_->server->GetHealthCheckService()->SetServingStatus(false);
  // Streams and parked NextCommand calls never end by themselves: end them now, so that
  // the grace period is for running unary calls only (a supervisor's kill timeout is short).
  impl_->state.cancelLongCalls();
  impl_->state.syncLogs();  // whatever happens next, the accepted frames are on disk
  const auto deadline = std::chrono::system_clock::now() +
                        std::chrono::milliseconds(static_cast<int64_t>(std::clamp(grace_s, 0.0, kMaxGraceS) * 1000));
  impl_->server->Shutdown(deadline);
  impl_->server->Wait();
  const size_t saved = impl_->state.saveAll();
  impl_->state.log("info", "stopped",
                   {{"snapshots_saved", saved},
                    {"ms", std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count()}});
}

}  // namespace pose::service
