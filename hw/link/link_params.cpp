// Parameter checks and the integer-ps timing shared by every fidelity.
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "link/link_if.h"
#include "sched/time_range.h"

namespace transray::hw::link {

const char* to_string(protocol p) { return p == protocol::os ? "os" : "ds"; }

const char* to_string(fidelity f) {
  switch (f) {
    case fidelity::message: return "message";
    case fidelity::character: return "character";
    case fidelity::bit: return "bit";
  }
  return "?";
}

bool parse_protocol(const std::string& s, protocol& out) {
  if (s == "os") { out = protocol::os; return true; }
  if (s == "ds") { out = protocol::ds; return true; }
  return false;
}

bool parse_fidelity(const std::string& s, fidelity& out) {
  if (s == "message") { out = fidelity::message; return true; }
  if (s == "character") { out = fidelity::character; return true; }
  if (s == "bit") { out = fidelity::bit; return true; }
  return false;
}

namespace {
// At most sched::max_duration_seconds (1e6 s): a delay past simulated time's range
// wrapped (an ack delay of 1e300 bits finished a transfer at 2^63 ps).  The machine's
// configuration holds its durations to the same bound (hw/platform).
std::uint64_t bits_to_ps(double bits, std::uint64_t bit_ps, const char* field) {
  if (!(bits >= 0.0) || !std::isfinite(bits))
    throw std::invalid_argument(std::string(field) + ": expected a non-negative number of bit times");
  const double ps = bits * static_cast<double>(bit_ps);
  if (ps > sched::max_duration_ps) {
    char got[32];
    std::snprintf(got, sizeof got, "%g", ps * 1e-12);
    throw std::invalid_argument(std::string(field) + ": at most 1e6 s of bit times (simulated time is 64-bit "
                                                     "picoseconds), got " + got + " s");
  }
  return static_cast<std::uint64_t>(std::llround(ps));
}
}  // namespace

link_timing derive_timing(const link_params& p) {
  if (p.proto == protocol::os) {
    if (p.rate_bps != 5'000'000 && p.rate_bps != 10'000'000 && p.rate_bps != 20'000'000)
      throw std::invalid_argument("rate: OS-links run at 5000000, 10000000 or 20000000 bit/s, got " +
                                  std::to_string(p.rate_bps));
  } else {
    if (p.rate_bps < 10'000'000 || p.rate_bps > 200'000'000)
      throw std::invalid_argument("rate: DS-links run at 10000000..200000000 bit/s, got " +
                                  std::to_string(p.rate_bps));
    if (p.ds_rx_buffer_fcts < 1 || p.ds_rx_buffer_fcts > 64)
      throw std::invalid_argument("ds_rx_buffer_fcts: expected 1..64 (8 characters each)");
    if (p.ds_disconnect_ps == 0)
      throw std::invalid_argument("ds_disconnect_ps: expected a positive time");
  }
  if (p.hops > 1000) throw std::invalid_argument("hops: expected 0..1000");
  link_timing t;
  // Nearest integer ps; every fidelity uses exactly these numbers.
  t.bit_ps = (1'000'000'000'000ull + p.rate_bps / 2) / p.rate_bps;
  t.bit_ps_exact = 1'000'000'000'000ull % p.rate_bps == 0;
  t.hop_ps = bits_to_ps(p.hop_delay_bits, t.bit_ps, "hop_delay_bits");
  t.prop_ps = p.cable_delay_ps + p.hops * t.hop_ps;
  t.ack_delay_ps = bits_to_ps(p.os_ack_delay_bits, t.bit_ps, "os_ack_delay_bits");
  t.gap_ps = bits_to_ps(p.os_gap_bits, t.bit_ps, "os_gap_bits");
  return t;
}

}  // namespace transray::hw::link
