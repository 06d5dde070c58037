#pragma once
// splitmix64 (Steele, Lea and Flood, 2014): a seeded stream of 64-bit draws that gives the
// same numbers on every host, turned into reals by our own arithmetic rather than by
// <random>'s distributions (whose results the standard leaves to the library).  For the
// generated scenes (random_scene.cpp) and the tests' random inputs.
#include <cstdint>

namespace transray::scene {

class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (s_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double unit() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double a, double b) { return a + (b - a) * unit(); }

 private:
  std::uint64_t s_;
};

}  // namespace transray::scene
