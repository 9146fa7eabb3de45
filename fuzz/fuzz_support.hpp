#pragma once
/// What every harness shares. The rule they check besides the sanitizers': a decoder either
/// returns or throws one of the engine's typed errors (pose::Error, which the server turns
/// into a status naming the field); any other exception — a library's own, std::out_of_range,
/// bad_alloc — is a defect and aborts, which libFuzzer and the replay driver report as a crash.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <typeinfo>

#include "pose/core/error.hpp"

namespace pose::fuzz {

template <typename F>
void expectTypedErrors(F&& f) {
  try {
    f();
  } catch (const Error&) {
    // refused with a reason: fine
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: untyped exception %s: %s\n", typeid(e).name(), e.what());
    std::abort();
  }
}

inline std::string bytes(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

}  // namespace pose::fuzz
