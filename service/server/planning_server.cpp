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
  std::thread housekeeping;  // expires NextCommand waits
};

PlanningServer::PlanningServer(ServerOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}

PlanningServer::~PlanningServer() { shutdown(0.0); }

void PlanningServer::start() {
  const ServerOptions& o = impl_->state.options();
  if (o.tls_cert_path.empty() != o.tls_key_path.empty()) {
    throw InvalidArgument("TLS needs both a certificate and a key (got only one)");
  }
  if (o.max_message_bytes <= 0) throw InvalidArgument("max_message_bytes must be > 0");
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  std::shared_ptr<grpc::ServerCredentials> creds;
  if (!o.tls_cert_path.empty()) {
    grpc::SslServerCredentialsOptions ssl;
    ssl.pem_key_cert_pairs.push_back({readFile(o.tls_key_path, "key"), readFile(o.tls_cert_path, "certificate")});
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
    std::unique_lock lock(impl->mu);
    while (!impl->stopped) {
      impl->cv.wait_for(lock, std::chrono::milliseconds(200));
      lock.unlock();
      impl->state.expireWaits();
      lock.lock();
    }
  });
  impl_->state.log("info", "listening", {{"address", o.listen}, {"port", impl_->port},
                                         {"tls", !o.tls_cert_path.empty()}, {"auth", !o.token.empty()},
                                         {"state_dir", o.state_dir.string()},
                                         {"max_message_bytes", o.max_message_bytes}});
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
  if (!impl_->server) return;
  impl_->server->GetHealthCheckService()->SetServingStatus(false);
  const auto deadline = std::chrono::system_clock::now() +
                        std::chrono::milliseconds(static_cast<int64_t>(std::max(0.0, grace_s) * 1000));
  impl_->server->Shutdown(deadline);
  impl_->server->Wait();
  const size_t saved = impl_->state.saveAll();
  impl_->state.log("info", "stopped", {{"snapshots_saved", saved}});
}

}  // namespace pose::service
