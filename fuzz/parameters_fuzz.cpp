// Parameter files and OpenSession.parameters_yaml (params::ParameterSet), then the profile
// every module's Options are built from (methods::buildProfile validates the values).
#include "fuzz_support.hpp"
#include "pose/methods/profile.hpp"
#include "pose/params/parameter_set.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = pose::fuzz::bytes(data, size);
  // The built-in profile parsed once: it is the same every run, and parsing it dominated.
  static const pose::params::ParameterSet sim = pose::params::ParameterSet::builtin("sim");
  pose::fuzz::expectTypedErrors([&] {
    pose::params::ParameterSet set = sim;
    set.overrideFrom(text, "parameters_yaml");
    (void)pose::methods::buildProfile(set);
  });
  pose::fuzz::expectTypedErrors([&] { (void)pose::params::ParameterSet::parse(text, "fuzz.yaml"); });
  return 0;
}
