// Counter-based random numbers for the simulator.
//
// Owns: Mix64 (the SplitMix64 finaliser, a bijective 64-bit hash) and CounterRng, whose n-th
// output is Mix64(key + n·γ) — SplitMix64 with the key derived from a tuple of stream ids
// (seed, station, column, ...). Each scan column draws from its own stream, so the bytes of a
// simulation do not depend on how columns are spread over threads.
// Thread-safety: a CounterRng is a small value type; use one per thread/stream.
#pragma once

#include <cmath>
#include <cstdint>

namespace asbuilt::sim {

inline constexpr std::uint64_t kGoldenGamma = 0x9E3779B97F4A7C15ull;

inline std::uint64_t Mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Hash of a tuple of ids: each id is folded in through one Mix64 round.
inline std::uint64_t StreamKey(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0,
                               std::uint64_t c = 0) {
  std::uint64_t key = Mix64(seed + kGoldenGamma);
  key = Mix64(key ^ (a + 0x632BE59BD9B4E019ull));
  key = Mix64(key ^ (b + 0x8CB92BA72F3D8DD7ull));
  key = Mix64(key ^ (c + 0xD1B54A32D192ED03ull));
  return key;
}

class CounterRng {
 public:
  explicit CounterRng(std::uint64_t key) : state_(key) {}

  std::uint64_t NextU64() {
    state_ += kGoldenGamma;
    return Mix64(state_);
  }
  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }
  // Uniform in (0, 1]: safe under log().
  double UniformOpen() { return (static_cast<double>(NextU64() >> 11) + 1.0) * 0x1.0p-53; }
  // Standard normal by Box–Muller (one value per two uniforms; no cached state, so the stream
  // position after each call is fixed).
  double Gaussian() {
    const double radius = std::sqrt(-2.0 * std::log(UniformOpen()));
    return radius * std::cos(6.283185307179586 * Uniform());
  }

 private:
  std::uint64_t state_;
};

}  // namespace asbuilt::sim
