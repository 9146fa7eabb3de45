// Property test of the validation layer (#21): every field of every request type, set to the
// extreme values of its type (NaN, infinities, 1e300, the integer bounds, enum values the
// contract lacks, empty, long and non-UTF-8 text), on top of a valid request of that type,
// goes through the server's own path (fuzz/rpc_dispatch.hpp: validation, then the kernel or
// session). Each one is either served or refused with one of the engine's typed errors —
// never another exception — and the session the requests run against keeps answering.
#include <gtest/gtest.h>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <google/protobuf/stubs/logging.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <typeinfo>
#include <vector>

#include "pose/core/error.hpp"
#include "rpc_dispatch.hpp"

namespace pose::test {
namespace {

namespace fs = std::filesystem;
using google::protobuf::Descriptor;
using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;

using Path = std::vector<const FieldDescriptor*>;

/// The prototype of the request message `rpc` parses (rpc_dispatch.hpp's switch); null for
/// ListSessions, which takes none.
std::unique_ptr<Message> requestFor(uint8_t rpc) {
  switch (rpc % 13) {
    case 0: return std::make_unique<v1::OpenSessionRequest>();
    case 1: return std::make_unique<v1::CloseSessionRequest>();
    case 3: return std::make_unique<v1::SensorFrame>();
    case 4:
    case 5: return std::make_unique<v1::GetTourRequest>();
    case 6: return std::make_unique<v1::ArrivalReport>();
    case 7: return std::make_unique<v1::ExportMapRequest>();
    case 8: return std::make_unique<v1::NextCommandRequest>();
    case 9: return std::make_unique<v1::GetReportRequest>();
    case 10: return std::make_unique<v1::CastRaysRequest>();
    case 11: return std::make_unique<v1::PostureGridRequest>();
    case 12: return std::make_unique<v1::SolveTspRequest>();
    default: return nullptr;
  }
}

/// Every scalar field reachable from `d` through message fields, at most `depth` deep.
void leafPaths(const Descriptor* d, Path prefix, int depth, std::vector<Path>* out) {
  for (int i = 0; i < d->field_count(); ++i) {
    const FieldDescriptor* f = d->field(i);
    Path p = prefix;
    p.push_back(f);
    if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) {
      if (depth > 1) leafPaths(f->message_type(), p, depth - 1, out);
    } else {
      out->push_back(p);
    }
  }
}

std::string pathName(const Path& p) {
  std::string s;
  for (const FieldDescriptor* f : p) s += (s.empty() ? "" : ".") + f->name();
  return s;
}

/// The extreme values of a field's type, each as a setter of element `index` (or the field).
using Setter = std::function<void(Message*, const FieldDescriptor*)>;
std::vector<Setter> extremes(const FieldDescriptor* f) {
  std::vector<Setter> out;
  const bool rep = f->is_repeated();
  auto add = [&](auto set_one, auto add_one) {
    out.push_back([=](Message* m, const FieldDescriptor* fd) {
      const Reflection* r = m->GetReflection();
      if (rep && r->FieldSize(*m, fd) > 0) {
        set_one(r, m, fd);
      } else if (rep) {
        add_one(r, m, fd);
      } else {
        set_one(r, m, fd);
      }
    });
  };
  constexpr double kInf = std::numeric_limits<double>::infinity();
  switch (f->cpp_type()) {
    case FieldDescriptor::CPPTYPE_DOUBLE:
    case FieldDescriptor::CPPTYPE_FLOAT:
      for (double v : {std::nan(""), kInf, -kInf, 1e300, -1e300, 4e154, 1e-300, -1.0, 0.0, 1e6}) {
        if (f->cpp_type() == FieldDescriptor::CPPTYPE_DOUBLE) {
          add([v](const Reflection* r, Message* m, const FieldDescriptor* fd) {
                fd->is_repeated() ? r->SetRepeatedDouble(m, fd, 0, v) : r->SetDouble(m, fd, v);
              },
              [v](const Reflection* r, Message* m, const FieldDescriptor* fd) { r->AddDouble(m, fd, v); });
        } else {
          const float x = static_cast<float>(v);
          add([x](const Reflection* r, Message* m, const FieldDescriptor* fd) {
                fd->is_repeated() ? r->SetRepeatedFloat(m, fd, 0, x) : r->SetFloat(m, fd, x);
              },
              [x](const Reflection* r, Message* m, const FieldDescriptor* fd) { r->AddFloat(m, fd, x); });
        }
      }
      break;
    case FieldDescriptor::CPPTYPE_INT32:
      for (int32_t v : {std::numeric_limits<int32_t>::min(), -1, 0, 1 << 30, std::numeric_limits<int32_t>::max()}) {
        add([v](const Reflection* r, Message* m, const FieldDescriptor* fd) {
              fd->is_repeated() ? r->SetRepeatedInt32(m, fd, 0, v) : r->SetInt32(m, fd, v);
            },
            [v](const Reflection* r, Message* m, const FieldDescriptor* fd) { r->AddInt32(m, fd, v); });
      }
      break;
    case FieldDescriptor::CPPTYPE_INT64:
      for (int64_t v : {std::numeric_limits<int64_t>::min(), int64_t{-1}, int64_t{0}, int64_t{1} << 62,
                        std::numeric_limits<int64_t>::max()}) {
        add([v](const Reflection* r, Message* m, const FieldDescriptor* fd) {
              fd->is_repeated() ? r->SetRepeatedInt64(m, fd, 0, v) : r->SetInt64(m, fd, v);
            },
            [v](const Reflection* r, Message* m, const FieldDescriptor* fd) { r->AddInt64(m, fd, v); });
      }
      break;
    case FieldDescriptor::CPPTYPE_UINT32:
      for (uint32_t v : {0u, 1u, 1u << 31, std::numeric_limits<uint32_t>::max()}) {
        add([v](const Reflection* r, Message* m, const FieldDescriptor* fd) {
              fd->is_repeated() ? r->SetRepeatedUInt32(m, fd, 0, v) : r->SetUInt32(m, fd, v);
            },
            [v](const Reflection* r, Message* m, const FieldDescriptor* fd) { r->AddUInt32(m, fd, v); });
      }
      break;
    case FieldDescriptor::CPPTYPE_UINT64:
      for (uint64_t v : {uint64_t{0}, uint64_t{1} << 32, uint64_t{1} << 62, std::numeric_limits<uint64_t>::max()}) {
        add([v](const Reflection* r, Message* m, const FieldDescriptor* fd) {
              fd->is_repeated() ? r->SetRepeatedUInt64(m, fd, 0, v) : r->SetUInt64(m, fd, v);
            },
            [v](const Reflection* r, Message* m, const FieldDescriptor* fd) { r->AddUInt64(m, fd, v); });
      }
      break;
    case FieldDescriptor::CPPTYPE_BOOL:
      for (bool v : {false, true}) {
        add([v](const Reflection* r, Message* m, const FieldDescriptor* fd) {
              fd->is_repeated() ? r->SetRepeatedBool(m, fd, 0, v) : r->SetBool(m, fd, v);
            },
            [v](const Reflection* r, Message* m, const FieldDescriptor* fd) { r->AddBool(m, fd, v); });
      }
      break;
    case FieldDescriptor::CPPTYPE_ENUM:
      for (int v : {-1, 0, 1, 2, 99}) {  // proto3 enums are open: values the contract lacks arrive
        add([v](const Reflection* r, Message* m, const FieldDescriptor* fd) {
              fd->is_repeated() ? r->SetRepeatedEnumValue(m, fd, 0, v) : r->SetEnumValue(m, fd, v);
            },
            [v](const Reflection* r, Message* m, const FieldDescriptor* fd) { r->AddEnumValue(m, fd, v); });
      }
      break;
    case FieldDescriptor::CPPTYPE_STRING:
      for (const std::string& v : {std::string(), std::string(".."), std::string("s"), std::string(4096, 'a'),
                                   std::string("\xff\xfe\x00\x01", 4), std::string(100000, '\0')}) {
        if (f->type() == FieldDescriptor::TYPE_STRING && !v.empty() && static_cast<uint8_t>(v[0]) == 0xff) continue;
        add([v](const Reflection* r, Message* m, const FieldDescriptor* fd) {
              fd->is_repeated() ? r->SetRepeatedString(m, fd, 0, v) : r->SetString(m, fd, v);
            },
            [v](const Reflection* r, Message* m, const FieldDescriptor* fd) { r->AddString(m, fd, v); });
      }
      break;
    case FieldDescriptor::CPPTYPE_MESSAGE:
      break;
  }
  return out;
}

/// The message holding the leaf of `p` within `m`, creating the way there (element 0 of a
/// repeated message field, added when there is none).
Message* parentOf(Message* m, const Path& p) {
  for (size_t i = 0; i + 1 < p.size(); ++i) {
    const Reflection* r = m->GetReflection();
    if (p[i]->is_repeated()) {
      m = r->FieldSize(*m, p[i]) > 0 ? r->MutableRepeatedMessage(m, p[i], 0) : r->AddMessage(m, p[i]);
    } else {
      m = r->MutableMessage(m, p[i]);
    }
  }
  return m;
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(RequestProperties, EveryFieldAtTheExtremesOfItsTypeIsServedOrRefusedWithATypedError) {
  google::protobuf::SetLogHandler(nullptr);  // non-UTF-8 strings in `string` fields log when parsed
  fuzz::Harness h;
  size_t served = 0, refused = 0, seeds = 0;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(POSE_FUZZ_CORPUS "/rpc_requests")) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const fs::path& file : files) {
    const std::string seed = readFile(file);
    ASSERT_FALSE(seed.empty()) << file;
    const uint8_t rpc = static_cast<uint8_t>(seed[0]);
    const std::unique_ptr<Message> base = requestFor(rpc);
    if (!base) continue;
    ASSERT_TRUE(base->ParseFromString(seed.substr(1))) << file << " is not a " << base->GetTypeName();
    ++seeds;
    std::vector<Path> paths;
    leafPaths(base->GetDescriptor(), {}, 5, &paths);
    for (const Path& path : paths) {
      for (const Setter& set : extremes(path.back())) {
        std::unique_ptr<Message> m(base->New());
        m->CopyFrom(*base);
        set(parentOf(m.get(), path), path.back());
        const std::string bytes = m->SerializeAsString();
        try {
          fuzz::run(h, rpc, reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
          ++served;
        } catch (const Error&) {
          ++refused;
        } catch (const std::exception& e) {
          ADD_FAILURE() << file.filename() << ": " << pathName(path) << " gave " << typeid(e).name() << ": "
                        << e.what();
        }
        EXPECT_NO_THROW((void)h.state.find(h.session->id())->describe());
        if (++h.runs >= 500 || h.state.sessions().size() != 1) h.reset();
      }
    }
  }
  EXPECT_GE(seeds, 12u) << "a seed of every request type";
  // Both outcomes occur: the values are neither all refused nor all served.
  EXPECT_GT(served, 100u);
  EXPECT_GT(refused, 500u);
  std::printf("request properties: %zu seeds, %zu served, %zu refused\n", seeds, served, refused);
}

}  // namespace
}  // namespace pose::test
