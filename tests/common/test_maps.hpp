#pragma once
// Random occupancy maps with block structure, for the parity tests of the two-level walk:
// whole blocks absent, allocated but unknown, all free, all at the lower clamp, all
// occupied, and mixed blocks of several mixtures.
#include <array>
#include <cstdint>
#include <random>

#include "pose/map/occupancy_map.hpp"

namespace pose::test {

/// Stored values of the four voxel classes under `m`'s sensor model.
struct ClassValues {
  int16_t free, clamped, occupied;
  explicit ClassValues(const map::OccupancyMap& m) {
    free = m.updatedValue(map::kUnknownLogOdds, false);
    clamped = free;
    for (int i = 0; i < 20; ++i) clamped = m.updatedValue(clamped, false);
    occupied = m.updatedValue(map::kUnknownLogOdds, true);
  }
};

/// The cube [-4, 4)³ m at 0.1 m (10³ blocks), each block of a random kind.
inline map::OccupancyMap randomBlockMap(uint32_t seed) {
  map::OccupancyMap m({.resolution_m = 0.1});
  const ClassValues v(m);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::array<int16_t, map::kVoxelsPerBlock> values;
  auto mixture = [&](double p_unknown, double p_free, double p_clamped) {
    for (int16_t& x : values) {
      const double r = u(rng);
      x = r < p_unknown ? map::kUnknownLogOdds
          : r < p_unknown + p_free ? v.free
          : r < p_unknown + p_free + p_clamped ? v.clamped
                                                : v.occupied;
    }
  };
  for (int bz = -5; bz < 5; ++bz)
    for (int by = -5; by < 5; ++by)
      for (int bx = -5; bx < 5; ++bx) {
        const map::BlockIndex b(bx, by, bz);
        switch (std::uniform_int_distribution<int>(0, 9)(rng)) {
          case 0: continue;                         // never allocated
          case 1: m.getOrCreateBlock(b); continue;  // allocated, all unknown
          case 2: mixture(0, 1, 0); break;          // all free
          case 3: mixture(0, 0, 1); break;          // all clamped
          case 4: mixture(0, 0, 0); break;          // all occupied
          case 5: mixture(0.3, 0.3, 0.3); break;    // mixed
          case 6: mixture(0.0, 0.6, 0.399); break;  // free with a few occupied
          case 7: mixture(0.02, 0.0, 0.98); break;  // clamped with a few unknown
          case 8: mixture(0.9, 0.1, 0.0); break;    // mostly unknown, some free
          default: mixture(0.5, 0.0, 0.5); break;   // unknown and clamped
        }
        m.setBlock(b, values.data());
      }
  return m;
}

}  // namespace pose::test
