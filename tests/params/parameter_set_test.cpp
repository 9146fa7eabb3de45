// Parameter profiles: both shipped profiles load and every key is used, each key is
// defined once, overrides name their file and line, and a shared value (ρ_max) reaches
// every module's options from its one key.
#include <gtest/gtest.h>

#include <fstream>

#include "common/test_tmp.hpp"
#include "pose/core/error.hpp"
#include "pose/methods/profile.hpp"
#include "pose/params/parameter_set.hpp"

namespace pose::test {
namespace {

using params::ParameterSet;

template <typename F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(ParameterSet, BothShippedProfilesLoadAndBuildEveryModulesOptions) {
  EXPECT_EQ(ParameterSet::builtinNames(), (std::vector<std::string>{"sim", "real"}));
  for (const std::string& name : ParameterSet::builtinNames()) {
    const ParameterSet set = ParameterSet::builtin(name);
    EXPECT_EQ(set.name(), name);
    EXPECT_GT(set.keys().size(), 40u);
    // buildProfile throws for a key it does not read: every parameter is used.
    const methods::Profile p = methods::buildProfile(set);
    EXPECT_EQ(p.name, name);
  }
}

TEST(ParameterSet, RealOverridesOnlyKeysThatSimDefines) {
  const ParameterSet sim = ParameterSet::builtin("sim"), real = ParameterSet::builtin("real");
  EXPECT_EQ(sim.keys(), real.keys());  // `base: sim`: the same keys, some values differ
  size_t differ = 0;
  for (const std::string& k : sim.keys()) {
    if (real.origin(k).find("real.yaml") != std::string::npos) ++differ;
  }
  EXPECT_EQ(differ, 7u);  // DESIGN.md §4's real column (6 keys) + the reference sweep's spacing
  const methods::Profile r = methods::builtinProfile("real");
  EXPECT_EQ(r.planner.semantic.standoffs_m, (std::vector<double>{1.2, 1.8, 2.4}));
  EXPECT_DOUBLE_EQ(r.mission.ray_range_m, 3.5);
  EXPECT_DOUBLE_EQ(r.detection_range_m, 3.5);
  EXPECT_DOUBLE_EQ(r.spot.speed_mps, 0.8);
  EXPECT_DOUBLE_EQ(r.spot.turn_rate_radps, 0.5);
  EXPECT_EQ(r.vlm_session.max_keep, 5);
  EXPECT_DOUBLE_EQ(r.ground_truth.sweep_spacing_m, 1.0);
}

TEST(ParameterSet, AKeyGivenTwiceIsRefusedWithBothLines) {
  const std::string e = errorOf([] { ParameterSet::parse("a:\n  x: 1\n  y: 2\n  x: 3\n", "dup.yaml"); });
  EXPECT_NE(e.find("dup.yaml:4"), std::string::npos) << e;
  EXPECT_NE(e.find("'a.x' is given twice (first on line 2)"), std::string::npos) << e;
}

TEST(ParameterSet, AComplexKeyIsRefusedWithItsLine) {
  // Fuzz finding (libFuzzer, parameters harness): a "? key" whose key is itself a mapping
  // escaped as yaml-cpp's untyped bad conversion.
  const std::string e = errorOf([] { ParameterSet::parse("a:\n  x: 1\n? {b: 1}\n: 2\n", "complex.yaml"); });
  EXPECT_NE(e.find("complex.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("is not a plain name"), std::string::npos) << e;
}

TEST(ParameterSet, OverridesNameTheFileAndLineOfAnUnknownKeyOrAWrongKind) {
  ParameterSet set = ParameterSet::builtin("sim");
  std::string e = errorOf([&] { set.overrideFrom("map:\n  resolution_m: 0.1\n  rho_max: 5\n", "mine.yaml"); });
  EXPECT_NE(e.find("mine.yaml:3: unknown parameter 'map.rho_max'"), std::string::npos) << e;
  e = errorOf([&] { set.overrideFrom("semantic:\n  standoffs_m: 3\n", "mine.yaml"); });
  EXPECT_NE(e.find("mine.yaml:2: 'semantic.standoffs_m' must be a list of numbers"), std::string::npos) << e;
  e = errorOf([&] { set.overrideFrom("posture: {pitches_deg: [0, x]}\n", "mine.yaml"); });
  EXPECT_NE(e.find("item 2 is not a finite number"), std::string::npos) << e;
  e = errorOf([&] { set.overrideFrom("map: [1, 2\n", "broken.yaml"); });
  EXPECT_NE(e.find("broken.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("not valid YAML"), std::string::npos) << e;
  // Nothing was changed by the refused overrides.
  EXPECT_EQ(set.number("map.resolution_m"), 0.1);
  EXPECT_NE(set.origin("map.resolution_m").find("sim.yaml"), std::string::npos);
  e = errorOf([&] { set.setNumber("lidar.channelz", 16, "--channels"); });
  EXPECT_NE(e.find("--channels: 'lidar.channelz' is not a numeric parameter"), std::string::npos) << e;
  e = errorOf([&] { (void)ParameterSet::builtin("moon"); });
  EXPECT_NE(e.find("'moon' is not known (sim, real)"), std::string::npos) << e;
}

TEST(ParameterSet, AFileOverridesFromDiskAndBadValuesAreRefusedByTheBuilder) {
  const auto dir = freshTmpDir("params_file");
  std::ofstream(dir / "p.yaml") << "# a user's file\nmap:\n  ray_range_m: 5.0\nlidar:\n  channels: 16\n";
  ParameterSet set = ParameterSet::builtin("sim");
  set.overrideFromFile(dir / "p.yaml");
  EXPECT_NE(set.origin("map.ray_range_m").find("p.yaml:3"), std::string::npos) << set.origin("map.ray_range_m");
  const methods::Profile p = methods::buildProfile(set);
  // ρ_max reaches every Options struct that casts rays, from its one key.
  EXPECT_EQ(p.mission.ray_range_m, 5.0);
  EXPECT_EQ(p.mapping.ray_range_m, 5.0);
  EXPECT_EQ(p.ground_truth.ray_range_m, 5.0);
  EXPECT_EQ(p.planner.semantic.ray_range_m, 5.0);
  EXPECT_EQ(p.planner.gain.range_m, 5.0);
  EXPECT_EQ(p.planner.posture.range_m, 5.0);
  EXPECT_EQ(p.mission.lidar.channels, 16);
  EXPECT_THROW(set.overrideFromFile(dir / "missing.yaml"), IoError);
  set.overrideFrom("map: {ray_range_m: -1}", "neg.yaml");
  const std::string e = errorOf([&] { (void)methods::buildProfile(set); });
  EXPECT_NE(e.find("'map.ray_range_m' (neg.yaml:1) = -1 must lie in [0.5, 100]"), std::string::npos) << e;
}

// Each of these once passed every check and then took the machine's memory (bad_alloc under
// a 6 GB ulimit, the OOM killer without) — from a --params file or from a client's
// OpenSession.parameters_yaml alike. Each is refused now, naming the key, where it was set
// and its domain; the shipped profiles lie inside every domain.
TEST(ParameterSet, ValuesThatWouldTakeUnboundedMemoryAreRefusedNamingTheDomain) {
  for (const std::string& name : params::ParameterSet::builtinNames()) {
    EXPECT_NO_THROW((void)methods::buildProfile(params::ParameterSet::builtin(name))) << name;
  }
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"posture:\n  lattice_columns: 1000000000\n", "'posture.lattice_columns' (bomb.yaml:2) = 1e+09 must lie in [8, 8192]"},
      {"semantic:\n  sectors: 1000000000\n", "'semantic.sectors' (bomb.yaml:2) = 1e+09 must lie in [1, 64]"},
      {"ground_truth:\n  oracle_spacing_m: 0.000001\n", "'ground_truth.oracle_spacing_m' (bomb.yaml:2) = 1e-06 must lie in [0.05, 10]"},
      {"ground_truth:\n  flood_cell_m: 0.000001\n", "'ground_truth.flood_cell_m'"},
      {"ground_truth:\n  sweep_spacing_m: 0.000001\n", "'ground_truth.sweep_spacing_m'"},
      {"map:\n  resolution_m: 0.001\n", "'map.resolution_m' (bomb.yaml:2) = 0.001 must lie in [0.05, 2]"},
      {"mission:\n  sample_period_s: 0.000000001\n", "'mission.sample_period_s'"},
      {"camera:\n  panorama_width_px: 100000\n", "'camera.panorama_width_px'"},
      {"semantic:\n  standoffs_m: []\n", "'semantic.standoffs_m' (bomb.yaml:2) has 0 values (from 1 to 16)"},
      {"posture:\n  pitches_deg: [-30, 120]\n", "'posture.pitches_deg' (bomb.yaml:2) = 120 must lie in [-89, 89]"},
  };
  for (const auto& [yaml, message] : cases) {
    params::ParameterSet set = params::ParameterSet::builtin("sim");
    set.overrideFrom(yaml, "bomb.yaml");
    const std::string e = errorOf([&] { (void)methods::buildProfile(set); });
    EXPECT_NE(e.find(message), std::string::npos) << yaml << " -> " << e;
  }
}

TEST(ParameterSet, TheSimProfileIsTheModulesOwnDefaults) {
  // The shipped `sim` values are what the Options structs default to, so a library user
  // who never loads a profile gets the paper's simulation column too.
  const methods::Profile p = methods::builtinProfile("sim");
  const planning::PostureGridOptions posture;
  EXPECT_EQ(p.planner.posture.pitches_rad, posture.pitches_rad);
  EXPECT_EQ(p.planner.posture.rolls_rad, posture.rolls_rad);
  EXPECT_EQ(p.planner.posture.half_fov_rad, posture.half_fov_rad);
  EXPECT_EQ(p.planner.posture.azimuth_step_rad, posture.azimuth_step_rad);
  EXPECT_EQ(p.planner.posture.elevation_step_rad, posture.elevation_step_rad);
  EXPECT_EQ(p.planner.posture.box_inflation_m, posture.box_inflation_m);
  const planning::PlannerConfig planner;
  EXPECT_EQ(p.planner.yaw_step_rad, planner.yaw_step_rad);
  EXPECT_EQ(p.planner.gain.half_fov_rad, planner.gain.half_fov_rad);
  EXPECT_EQ(p.planner.semantic.standoffs_m, planner.semantic.standoffs_m);
  const sim::MissionOptions mission;
  EXPECT_EQ(p.mission.lidar.elevation_min_rad, mission.lidar.elevation_min_rad);
  EXPECT_EQ(p.mission.lidar.channels, mission.lidar.channels);
  EXPECT_EQ(p.mission.time_limit_s, mission.time_limit_s);
  EXPECT_EQ(p.mission.plateau_growth, mission.plateau_growth);
  const sim::SpotParams spot;
  EXPECT_EQ(p.spot.pitch_max_rad, spot.pitch_max_rad);
  EXPECT_EQ(p.spot.camera_offset_B, spot.camera_offset_B);
  const vlm::SessionOptions session;
  EXPECT_EQ(p.vlm_session.ttl_s, session.ttl_s);
  EXPECT_EQ(p.vlm_session.max_keep, session.max_keep);
}

}  // namespace
}  // namespace pose::test
