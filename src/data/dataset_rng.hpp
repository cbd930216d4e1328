/// @file
/// @brief A portable seeded random source for the data engine: std::mt19937_64 (fully
/// specified by the standard) with our own uniform and normal transforms, because the
/// standard library's distributions differ between implementations and datasets must be
/// byte-identical for a seed.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace gears::detail {

/// splitmix64 finaliser: decorrelates seeds derived as base + index.
inline uint64_t mix_seed(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// A seed for item `index` of stream `stream` under the run's `seed`.
inline uint64_t derive_seed(uint64_t seed, uint64_t stream, uint64_t index) {
  return mix_seed(mix_seed(seed ^ mix_seed(stream)) + index);
}

class DataRng {
 public:
  explicit DataRng(uint64_t seed) : m_gen(mix_seed(seed)) {}
  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(m_gen() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Integer uniform in [0, n).
  uint64_t below(uint64_t n) { return n == 0 ? 0 : m_gen() % n; }
  /// Standard normal by Box–Muller (one value per call; the pair's second half is dropped to
  /// keep the stream position independent of call order).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  double normal(double sigma) { return sigma * normal(); }

 private:
  std::mt19937_64 m_gen;
};

}  // namespace gears::detail
