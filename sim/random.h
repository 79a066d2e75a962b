// Seeded random streams for the simulator.
//
// Every noise source draws from its own std::mt19937_64 seeded from
// (scenario seed, stream, ids), so adding a drone or a sensor leaves the other
// streams unchanged. The distributions are implemented here rather than taken
// from <random> because std::normal_distribution and friends differ between
// standard libraries; with these a seed gives the same log on every platform.
#ifndef SWARMFUSE_SIM_RANDOM_H_
#define SWARMFUSE_SIM_RANDOM_H_

#include <cmath>
#include <cstdint>
#include <random>

namespace swarmfuse::sim {

// Purposes of the random streams. Values are part of the log's identity: do
// not renumber.
enum class Stream : uint64_t {
  kVio = 1,
  kUwbNoise = 2,
  kUwbBias = 3,
  kUwbCalibration = 4,
  kDetection = 5,
  kComm = 6,
  kCommFaults = 7,  // duplicates and reordering (sim/comm_model.h)
  kFaults = 8,      // injected sensor faults (sim/faults.h)
};

// splitmix64 finalizer: a bijective, well-mixing hash of 64 bits.
inline uint64_t Mix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

inline uint64_t StreamSeed(uint64_t seed, Stream stream, int64_t a = 0, int64_t b = 0) {
  uint64_t h = Mix64(seed);
  h = Mix64(h ^ static_cast<uint64_t>(stream));
  h = Mix64(h ^ static_cast<uint64_t>(a));
  return Mix64(h ^ static_cast<uint64_t>(b));
}

class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}

  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  bool Bernoulli(double p) { return Uniform() < p; }
  // Standard normal by Box–Muller; uses two uniforms per draw so the stream
  // position does not depend on a cached second value.
  double Normal() {
    const double u1 = 1.0 - Uniform();  // (0, 1]
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
  double Normal(double mean, double stddev) { return mean + stddev * Normal(); }
  double Exponential(double mean) { return -mean * std::log(1.0 - Uniform()); }
  // Uniform integer in [0, n).
  uint64_t Index(uint64_t n) { return static_cast<uint64_t>(Uniform() * static_cast<double>(n)); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace swarmfuse::sim

#endif  // SWARMFUSE_SIM_RANDOM_H_
