// OS-link and DS-link throughput against the protocol arithmetic (docs/links.md) and the
// datasheet figures in hardware-facts.md section 2-3.  One elaboration per case.
#include <boost/test/unit_test.hpp>

#include "link_scenario.h"

using namespace transray::hw::link;
using transray::tb::link_scenario;
using transray::tb::run_link_scenario;

namespace {

link_scenario os(std::uint64_t rate, std::uint64_t bytes, bool bidir) {
  link_scenario s;
  s.p.proto = protocol::os;
  s.p.rate_bps = rate;
  s.p.level = fidelity::message;
  s.bytes = bytes;
  s.bidir = bidir;
  return s;
}

double mbps(std::uint64_t bytes, std::uint64_t ps) { return bytes / (ps * 1e-12) / 1e6; }

// One way: the sender starts a byte every max(11, a + 2 + g + 2 prop/T) bit times; the last
// byte arrives 11 bit times (+ prop) after it starts.
void check_os_uni(std::uint64_t rate) {
  auto s = os(rate, 1000, false);
  const auto r = run_link_scenario(s);
  const auto t = derive_timing(s.p);
  const std::uint64_t period =
      std::max(11 * t.bit_ps, t.ack_delay_ps + 2 * t.bit_ps + t.gap_ps + 2 * t.prop_ps);
  const std::uint64_t last = 999 * period + 11 * t.bit_ps + t.prop_ps;
  BOOST_TEST(r.verified);
  BOOST_TEST(r.recv_done[0] == last);
  // send() ends with the last ack: a + 2 bit times (+ 2 prop) after that byte's start
  BOOST_TEST(r.send_done[0] == 999 * period + t.ack_delay_ps + 2 * t.bit_ps + 2 * t.prop_ps);
  const double rate_mb = mbps(1000, last);
  BOOST_TEST_MESSAGE("OS " << rate << " bit/s one way: " << rate_mb << " MB/s");
  BOOST_TEST(rate_mb < rate / 11.0 / 1e6);  // D: bound 1 byte per 11 bit times
  // U (commonly quoted T800 figure, 1.74 MB/s at 20 Mbit/s); defaults chosen to match it
  BOOST_TEST(rate_mb == rate / 20e6 * 1.74, boost::test_tools::tolerance(0.005));
  BOOST_TEST(r.stats[0].data_chars == 1000u);
  BOOST_TEST(r.stats[1].acks == 1000u);
}

// Both ways: each ack waits for the data packet on its wire, so a byte costs
// 11 + 2 + g bit times per direction (while a < 11).
void check_os_bidir(std::uint64_t rate) {
  auto s = os(rate, 1000, true);
  const auto r = run_link_scenario(s);
  const auto t = derive_timing(s.p);
  const std::uint64_t period = 13 * t.bit_ps + t.gap_ps;
  const std::uint64_t last = 999 * period + 11 * t.bit_ps;
  BOOST_TEST(r.verified);
  for (unsigned d = 0; d < 2; ++d) {
    BOOST_TEST(r.recv_done[d] == last);
    BOOST_TEST(r.stats[d].data_chars == 1000u);
    BOOST_TEST(r.stats[d].acks == 1000u);
  }
  const double per_dir = mbps(1000, last);
  BOOST_TEST_MESSAGE("OS " << rate << " bit/s both ways: " << per_dir << " MB/s per direction");
  BOOST_TEST(per_dir < rate / 13.0 / 1e6);  // D: 11 data + 2 ack bits per byte on each wire
  // U: 2.35 MB/s for the link at 20 Mbit/s (both directions together)
  BOOST_TEST(2 * per_dir == rate / 20e6 * 2.35, boost::test_tools::tolerance(0.005));
}

link_scenario ds(std::uint64_t rate, std::uint64_t bytes, bool bidir, fidelity f) {
  link_scenario s;
  s.p.proto = protocol::ds;
  s.p.rate_bps = rate;
  s.p.level = f;
  s.bytes = bytes;
  s.bidir = bidir;
  return s;
}

}  // namespace

BOOST_AUTO_TEST_CASE(os_uni_10) { check_os_uni(10'000'000); }
BOOST_AUTO_TEST_CASE(os_uni_20) { check_os_uni(20'000'000); }
BOOST_AUTO_TEST_CASE(os_bidir_10) { check_os_bidir(10'000'000); }
BOOST_AUTO_TEST_CASE(os_bidir_20) { check_os_bidir(20'000'000); }

// One way with credit: the FCTs come back on the other wire in time, so the sender never
// stalls; data starts at the first NULL boundary after t = 0 (8 bit times), one character
// every 10 bit times, then the EOP.
BOOST_AUTO_TEST_CASE(ds_uni_credit) {
  const auto s = ds(100'000'000, 1000, false, fidelity::message);
  const auto r = run_link_scenario(s);
  const std::uint64_t T = 10'000;
  BOOST_TEST(r.verified);
  BOOST_TEST(r.recv_done[0] == (8 + 999 * 10 + 9) * T);
  BOOST_TEST(r.send_done[0] == (8 + 1000 * 10 + 4) * T);
  BOOST_TEST(r.stats[0].credit_stalls == 0u);
  BOOST_TEST(r.stats[0].eops == 1u);
  // one FCT per 8 characters consumed (1001 N-chars incl. the EOP)
  BOOST_TEST(r.stats[1].fcts == 1001u / 8);
  BOOST_TEST(mbps(1000, r.recv_done[0]) == 10.0, boost::test_tools::tolerance(0.002));
}

// Both ways: each wire carries 8 data characters plus one FCT per 8 -> 84 bits per 8 bytes.
BOOST_AUTO_TEST_CASE(ds_bidir_credit) {
  const auto s = ds(100'000'000, 20000, true, fidelity::message);
  const auto r = run_link_scenario(s);
  BOOST_TEST(r.verified);
  for (unsigned d = 0; d < 2; ++d) {
    BOOST_TEST(r.stats[d].credit_stalls == 0u);
    BOOST_TEST(mbps(20000, r.recv_done[d]) == 100e6 / 84.0 * 8 / 1e6,
               boost::test_tools::tolerance(0.002));
  }
}

// A small receive buffer (one FCT = 8 characters) and a long path: credit runs out, the
// sender stalls every 8 characters and waits one FCT round trip.
BOOST_AUTO_TEST_CASE(ds_small_buffer_stalls) {
  auto s = ds(100'000'000, 800, false, fidelity::message);
  s.p.ds_rx_buffer_fcts = 1;
  s.p.hops = 20;
  const auto r = run_link_scenario(s);
  BOOST_TEST(r.verified);
  BOOST_TEST(r.stats[0].credit_stalls >= 90u);
  // per 8 characters: 80 bit times of data, the FCT (4 + 3 bit times to be seen) and two
  // propagations (2 x 35 bit times), plus up to two NULL-boundary waits (8 bit times each)
  const double rate = mbps(800, r.recv_done[0]);
  BOOST_TEST_MESSAGE("DS 8-character buffer over 20 hops: " << rate << " MB/s");
  BOOST_TEST(rate <= 8 / (157 * 10e-9) / 1e6);
  BOOST_TEST(rate >= 8 / (173 * 10e-9) / 1e6);
}
