#include "server/planning_server.hpp"

#include <chrono>
#include <condition_variable>
#include <fstream>
#include <sstream>
#include <thread>

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>

#include "server/services.hpp"

namespace pose::service {
namespace {

std::string readFile(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(std::string("cannot read the TLS ") + what + " '" + path + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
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
  if (o.tls_cert_path.empty() != o.tls_key_path.empty()) {
    throw InvalidArgument("TLS needs both a certificate and a key (got only one)");
  }
  if (o.max_message_bytes <= 0) throw InvalidArgument("max_message_bytes must be > 0");
  if (!(o.wal_sync_ms > 0) || !(o.snapshot_interval_s > 0)) {
    throw InvalidArgument("wal_sync_ms and snapshot_interval_s must be > 0");
  }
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
                        std::chrono::milliseconds(static_cast<int64_t>(std::max(0.0, grace_s) * 1000));
  impl_->server->Shutdown(deadline);
  impl_->server->Wait();
  const size_t saved = impl_->state.saveAll();
  impl_->state.log("info", "stopped",
                   {{"snapshots_saved", saved},
                    {"ms", std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count()}});
}

}  // namespace pose::service
