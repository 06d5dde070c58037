// DS-link credit exhaustion (all fidelities), parity errors and disconnects (bit level),
// OS-link framing errors (bit level).  One elaboration per case.
#include <boost/test/unit_test.hpp>

#include "link_scenario.h"

using namespace transray::hw::link;

namespace {

struct probe : sc_core::sc_module {
  probe(const sc_core::sc_module_name& nm, const link_params& p) : sc_core::sc_module(nm) {
    link = make_link("link0", p);
  }
  std::unique_ptr<link_if> link;
};

link_params ds_params(fidelity f) {
  link_params p;
  p.proto = protocol::ds;
  p.rate_bps = 100'000'000;
  p.level = f;
  return p;
}

sc_core::sc_time ps(std::uint64_t v) { return sc_core::sc_time::from_value(v); }

// The receiver does not read: the sender gets 56 characters out (the initial credit) and
// stalls; once the receiver reads, the rest follows.
void credit_exhaustion(fidelity f) {
  sc_core::sc_report_handler::set_actions(sc_core::SC_INFO, sc_core::SC_DO_NOTHING);
  probe top("top", ds_params(f));
  std::vector<std::uint8_t> out(100), in(100, 0);
  for (int i = 0; i < 100; ++i) out[i] = static_cast<std::uint8_t>(i * 7 + 1);
  std::uint64_t send_done = 0, recv_done = 0;
  std::size_t avail_at_50us = 0;
  direction_stats st_mid;
  sc_core::sc_spawn([&] {
    top.link->end(0).send(out.data(), out.size());
    send_done = sc_core::sc_time_stamp().value();
  });
  sc_core::sc_spawn([&] {
    sc_core::wait(ps(50'000'000));  // 50 us, long after 56 characters could have arrived
    avail_at_50us = top.link->end(1).available();
    st_mid = top.link->stats(0);
    top.link->end(1).receive(in.data(), in.size());
    recv_done = sc_core::sc_time_stamp().value();
    sc_core::sc_stop();
  });
  sc_core::sc_start(ps(1'000'000'000));
  BOOST_TEST(avail_at_50us == 56u);
  BOOST_TEST(st_mid.bytes == 56u);
  BOOST_TEST(st_mid.credit_stalls == 1u);
  BOOST_TEST(send_done == 0u);  // still blocked at 50 us
  BOOST_TEST(recv_done > 50'000'000u);
  BOOST_TEST(in == out);
  // after the read: 44 more characters + EOP, first after an FCT round trip
  BOOST_TEST(recv_done < 50'000'000u + 60 * 10 * 10'000u);
}

}  // namespace

BOOST_AUTO_TEST_CASE(ds_credit_exhaustion_message) { credit_exhaustion(fidelity::message); }
BOOST_AUTO_TEST_CASE(ds_credit_exhaustion_character) { credit_exhaustion(fidelity::character); }
BOOST_AUTO_TEST_CASE(ds_credit_exhaustion_bit) { credit_exhaustion(fidelity::bit); }

// Flip the parity bit of the 6th character (index 5) on wire 0.  With the link idle it is
// a NULL half (4-bit control characters from t = 0), so the error shows at its flag bit:
// 5 * 4 + 1 bit times.
BOOST_AUTO_TEST_CASE(ds_parity_error_detected) {
  probe top("top", ds_params(fidelity::bit));
  top.link->inject_parity_error(0, 5);
  std::uint64_t seen = 0;
  sc_core::sc_spawn([&] {
    sc_core::wait(top.link->error_event(0));
    seen = sc_core::sc_time_stamp().value();
  });
  sc_core::sc_start(ps(10'000'000));
  BOOST_TEST(top.link->stats(0).parity_errors == 1u);
  BOOST_TEST(top.link->stats(1).parity_errors == 0u);
  BOOST_TEST(seen == 21 * 10'000u);
}

// A parity error inside a data transfer: detected, and that character is dropped.
BOOST_AUTO_TEST_CASE(ds_parity_error_in_data) {
  probe top("top", ds_params(fidelity::bit));
  top.link->inject_parity_error(0, 10);  // NULL halves 0,1 (t = 0..8T), then data from 8T
  std::vector<std::uint8_t> out(20, 0x5a), in(20, 0);
  sc_core::sc_spawn([&] { top.link->end(0).send(out.data(), out.size()); });
  sc_core::sc_spawn([&] { top.link->end(1).receive(in.data(), in.size()); });
  sc_core::sc_start(ps(10'000'000));
  BOOST_TEST(top.link->stats(0).parity_errors == 1u);
  BOOST_TEST(top.link->stats(0).bytes == 19u);  // one character lost, receive() still waits
}

// The transmitter of wire 0 stops at 1 us: its last transition was the bit at 990 ns, so
// the receiver flags a disconnect 850 ns later.
BOOST_AUTO_TEST_CASE(ds_disconnect_detected) {
  probe top("top", ds_params(fidelity::bit));
  top.link->cut_wire(0, ps(1'000'000));
  std::uint64_t seen = 0;
  sc_core::sc_spawn([&] {
    sc_core::wait(top.link->error_event(0));
    seen = sc_core::sc_time_stamp().value();
  });
  sc_core::sc_start(ps(20'000'000));
  BOOST_TEST(top.link->stats(0).disconnects == 1u);
  BOOST_TEST(top.link->stats(1).disconnects == 0u);  // NULLs keep wire 1 alive
  BOOST_TEST(seen == 990'000u + 850'000u);
}

// An idle DS-link (NULLs only) never looks disconnected.
BOOST_AUTO_TEST_CASE(ds_idle_no_disconnect) {
  probe top("top", ds_params(fidelity::bit));
  sc_core::sc_start(ps(20'000'000));
  BOOST_TEST(top.link->stats(0).disconnects == 0u);
  BOOST_TEST(top.link->stats(0).nulls == 250u);  // one NULL per 8 bit times (80 ns)
  BOOST_TEST(top.link->stats(0).parity_errors == 0u);
}

// OS packets carry no parity: a corrupted stop bit is a framing error.
BOOST_AUTO_TEST_CASE(os_framing_error_detected) {
  link_params p;
  p.proto = protocol::os;
  p.rate_bps = 20'000'000;
  p.level = fidelity::bit;
  sc_core::sc_report_handler::set_actions(sc_core::SC_WARNING, sc_core::SC_DO_NOTHING);
  probe top("top", p);
  top.link->inject_parity_error(0, 2);
  std::vector<std::uint8_t> out(5, 0x0f), in(5, 0);
  sc_core::sc_spawn([&] { top.link->end(0).send(out.data(), out.size()); });
  sc_core::sc_spawn([&] { top.link->end(1).receive(in.data(), in.size()); });
  sc_core::sc_start(ps(10'000'000));
  BOOST_TEST(top.link->stats(0).parity_errors == 1u);
  BOOST_TEST(top.link->stats(1).parity_errors == 0u);
}

// Fault injection needs wires.
BOOST_AUTO_TEST_CASE(fault_injection_needs_bit_level) {
  probe top("top", ds_params(fidelity::message));
  BOOST_CHECK_THROW(top.link->inject_parity_error(0, 1), std::logic_error);
  BOOST_CHECK_THROW(top.link->cut_wire(0, ps(1)), std::logic_error);
}

namespace {
// A byte sent while nobody receives: data_arrived_event fires when it arrives and
// available() counts it (for ALT guards on link channels); then receive() takes it.
void arrival_notice(protocol pr, fidelity f, std::uint64_t expect_ps) {
  link_params p;
  p.proto = pr;
  p.rate_bps = pr == protocol::os ? 20'000'000 : 100'000'000;
  p.level = f;
  sc_core::sc_report_handler::set_actions(sc_core::SC_INFO, sc_core::SC_DO_NOTHING);
  probe top("top", p);
  std::uint64_t seen = 0;
  std::size_t avail_before = 9, avail_at = 0;
  std::uint8_t b = 0xa5, got = 0;
  sc_core::sc_spawn([&] { top.link->end(0).send(&b, 1); });
  sc_core::sc_spawn([&] {
    avail_before = top.link->end(1).available();
    sc_core::wait(top.link->end(1).data_arrived_event());
    seen = sc_core::sc_time_stamp().value();
    avail_at = top.link->end(1).available();
    top.link->end(1).receive(&got, 1);
    sc_core::sc_stop();
  });
  sc_core::sc_start(ps(100'000'000));
  BOOST_TEST(avail_before == 0u);
  BOOST_TEST(seen == expect_ps);
  BOOST_TEST(avail_at == 1u);
  BOOST_TEST(got == 0xa5);
}
// OS: end of the stop bit, 11 bit times of 50 ns; DS: 8 T (first NULL) + 9 T of 10 ns
constexpr std::uint64_t os_arrival = 11 * 50'000, ds_arrival = 17 * 10'000;
}  // namespace

BOOST_AUTO_TEST_CASE(os_arrival_notice_message) { arrival_notice(protocol::os, fidelity::message, os_arrival); }
BOOST_AUTO_TEST_CASE(os_arrival_notice_character) { arrival_notice(protocol::os, fidelity::character, os_arrival); }
BOOST_AUTO_TEST_CASE(os_arrival_notice_bit) { arrival_notice(protocol::os, fidelity::bit, os_arrival); }
BOOST_AUTO_TEST_CASE(ds_arrival_notice_message) { arrival_notice(protocol::ds, fidelity::message, ds_arrival); }
BOOST_AUTO_TEST_CASE(ds_arrival_notice_character) { arrival_notice(protocol::ds, fidelity::character, ds_arrival); }
BOOST_AUTO_TEST_CASE(ds_arrival_notice_bit) { arrival_notice(protocol::ds, fidelity::bit, ds_arrival); }

// link_if allows several processes to use one end over time: two threads sending one
// after the other on end 0 (the second starts after the first returns) must both be
// delivered, with no SystemC multiple-driver error on the busy signals.
static void two_senders_one_end(protocol proto, fidelity f) {
  sc_core::sc_report_handler::set_actions(sc_core::SC_INFO, sc_core::SC_DO_NOTHING);
  link_params p = proto == protocol::ds ? ds_params(f) : link_params{};
  p.level = f;
  probe top("top", p);
  std::vector<std::uint8_t> a(5, 0xA5), b(3, 0x5B), got(8, 0);
  bool first_done = false, second_done = false;
  sc_core::sc_spawn([&] {
    top.link->end(0).send(a.data(), a.size());
    first_done = true;
  });
  sc_core::sc_spawn([&] {
    while (!first_done) sc_core::wait(ps(1'000'000));
    top.link->end(0).send(b.data(), b.size());
    second_done = true;
  });
  sc_core::sc_spawn([&] {
    top.link->end(1).receive(got.data(), got.size());
    sc_core::wait(ps(10'000'000));
    sc_core::sc_stop();
  });
  sc_core::sc_start(ps(1'000'000'000));
  BOOST_TEST(first_done);
  BOOST_TEST(second_done);
  std::vector<std::uint8_t> want(a);
  want.insert(want.end(), b.begin(), b.end());
  BOOST_TEST(got == want);
}

BOOST_AUTO_TEST_CASE(os_two_senders_one_end_message) { two_senders_one_end(protocol::os, fidelity::message); }
BOOST_AUTO_TEST_CASE(ds_two_senders_one_end_character) { two_senders_one_end(protocol::ds, fidelity::character); }
