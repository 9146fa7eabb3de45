#pragma once
/// The server reads and writes its messages itself (gRPC's raw callback methods) rather
/// than letting gRPC parse them: a request that is not a valid message is then answered
/// INVALID_ARGUMENT naming its type (gRPC's own parse failure is UNIMPLEMENTED with an
/// empty message), and an unparseable frame inside a stream is rejected and named while
/// the stream goes on.
#include <string>

#include <grpcpp/grpcpp.h>
#include <grpcpp/support/proto_buffer_reader.h>

#include "pose/core/error.hpp"

namespace pose::service {

/// Parses `in` into `msg`; throws InvalidArgument("<what>: <N> bytes are not a valid
/// pose.v1.<Type> message").
template <typename Msg>
void parseMessage(const grpc::ByteBuffer& in, Msg* msg, const std::string& what = "the request") {
  grpc::ByteBuffer copy(in);  // shares the slices; the reader needs a mutable buffer
  grpc::ProtoBufferReader reader(&copy);
  if (!msg->ParseFromZeroCopyStream(&reader)) {
    throw InvalidArgument(what + ": " + std::to_string(in.Length()) + " bytes are not a valid " +
                          msg->GetDescriptor()->full_name() + " message");
  }
}

/// The message's bytes (a frame as it is logged).
inline std::string bufferBytes(const grpc::ByteBuffer& in) {
  std::vector<grpc::Slice> slices;
  std::string out;
  if (!in.Dump(&slices).ok()) return out;
  out.reserve(in.Length());
  for (const grpc::Slice& s : slices) out.append(reinterpret_cast<const char*>(s.begin()), s.size());
  return out;
}

/// Replaces `out` with the message's bytes.
template <typename Msg>
void serializeMessage(const Msg& msg, grpc::ByteBuffer* out) {
  out->Clear();
  bool own = false;
  const grpc::Status s = grpc::SerializationTraits<Msg>::Serialize(msg, out, &own);
  if (!s.ok()) throw Error("cannot serialize " + msg.GetDescriptor()->full_name() + ": " + s.error_message());
}

}  // namespace pose::service
