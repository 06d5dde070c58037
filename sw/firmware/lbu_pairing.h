#pragma once
// How the LBU master chooses a partner for an overloaded worker (lbu_master.h): the least
// loaded free worker (the seed: a connection between "a pair of workers", wherever they
// are), or the nearest free worker on the grid that the disparity allows, so that the
// taker's rays start near where the giver's would have.  A header of its own because the
// machine's configuration (hw/platform/config.h) names it.
#include <cstdint>

namespace transray::fw {

enum class LbuPairing : std::uint8_t { extremes, nearest };
inline const char* to_string(LbuPairing p) { return p == LbuPairing::nearest ? "nearest" : "extremes"; }

}  // namespace transray::fw
