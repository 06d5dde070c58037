// Control bus: register access and its timing, arbitration order and queueing delay,
// TLM error responses.  Each case is its own process (see cmake/transray_test.cmake).
#define SC_INCLUDE_DYNAMIC_PROCESSES
#include <boost/test/unit_test.hpp>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include <systemc>

#include "common/read_text.h"
#include "ctrlbus/bus_master.h"
#include "ctrlbus/control_bus.h"
#include "ctrlbus/register_payload.h"
#include "ctrlbus/worker_target.h"
#include "trace/trace.h"
#include <tlm_utils/simple_initiator_socket.h>

using namespace transray::hw::ctrlbus;
using sc_core::sc_time;
using sc_core::SC_NS;

namespace {

// A bus with `masters` initiators and `workers` targets, default timing unless given.
struct bench {
  control_bus bus;
  std::vector<std::unique_ptr<bus_master>> masters;
  std::vector<std::unique_ptr<worker_target>> workers;

  bench(int n_masters, int n_workers, bus_params p = {}) : bus("bus", with_masters(p, n_masters)) {
    for (int m = 0; m < n_masters; ++m) {
      masters.push_back(std::make_unique<bus_master>(("master" + std::to_string(m)).c_str(), p.window));
      masters.back()->out.bind(bus.in);
    }
    for (int w = 0; w < n_workers; ++w) {
      workers.push_back(std::make_unique<worker_target>(("worker" + std::to_string(w)).c_str(), w));
      bus.out.bind(workers.back()->in);
    }
  }
  static bus_params with_masters(bus_params p, int m) {
    p.masters = m;
    return p;
  }
};

template <class F>
void spawn(F f) {
  sc_core::sc_spawn(f);
}

sc_time us(double v) { return sc_time(v, sc_core::SC_US); }

}  // namespace

// Default timing: (2 overhead + 4 data) cycles of 200 ns = 1.2 us a 32-bit access; the
// target is accessed after the 0.4 us address phase.
BOOST_AUTO_TEST_CASE(read_write_timing) {
  bench b(1, 3);
  BOOST_CHECK(b.bus.transfer_time(4) == us(1.2));
  bool done = false;
  spawn([&] { b.workers[1]->publish_load(17); });
  spawn([&] {
    bus_master& m = *b.masters[0];
    BOOST_CHECK_EQUAL(m.read_load(1), 17u);
    BOOST_CHECK(sc_core::sc_time_stamp() == us(1.2));
    BOOST_CHECK_EQUAL(m.read_id(2), 2u);
    BOOST_CHECK(sc_core::sc_time_stamp() == us(2.4));
    m.send_command(2, {opcode::send_database, 3, 0});
    BOOST_CHECK(sc_core::sc_time_stamp() == us(3.6));
    BOOST_CHECK_EQUAL(m.read_status(2), 1u);  // queued, firmware not yet ready
    m.send_command(2, {opcode::send_work, 3, 250});
    done = true;
  });
  spawn([&] {
    sc_core::wait(us(5));
    worker_target& w = *b.workers[2];
    const command c1 = w.take_command();
    BOOST_CHECK(c1 == (command{opcode::send_database, 3, 0}));
    const command c2 = w.take_command();  // written at 4.8 + the 0.4 us address phase
    BOOST_CHECK(sc_core::sc_time_stamp() == us(5.2));
    BOOST_CHECK(c2 == (command{opcode::send_work, 3, 250}));
    command none;
    BOOST_CHECK(!w.try_take_command(none));
  });
  sc_core::sc_start();
  BOOST_CHECK(done);
  BOOST_CHECK_EQUAL(b.bus.stats().transactions, 5u);
  BOOST_CHECK_EQUAL(b.workers[2]->stats().commands, 2u);
}

// A wider, faster bus: 32 bits at 10 MHz, 1 overhead cycle, 50 ns grant:
// 50 + (1 + 1) * 100 ns; the worker is accessed after the grant and the address phase.
BOOST_AUTO_TEST_CASE(timing_parameters) {
  bus_params p;
  p.cycle = sc_time(100, SC_NS);
  p.width_bits = 32;
  p.overhead_cycles = 1;
  p.arbitration = sc_time(50, SC_NS);
  bench b(1, 1, p);
  BOOST_CHECK(b.bus.transfer_time(4) == sc_time(250, SC_NS));
  sc_time seen;
  spawn([&] {
    b.masters[0]->send_command(0, {opcode::receive_work, 1, 0});
    BOOST_CHECK(sc_core::sc_time_stamp() == sc_time(250, SC_NS));
    b.masters[0]->read_load(0);
    BOOST_CHECK(sc_core::sc_time_stamp() == sc_time(500, SC_NS));
  });
  spawn([&] {
    b.workers[0]->take_command();
    seen = sc_core::sc_time_stamp();
  });
  sc_core::sc_start();
  BOOST_CHECK(seen == sc_time(150, SC_NS));
}

// Three masters at once, FIFO: simultaneous requests by master number, later arrivals in
// arrival order.  Master 2 first (t=0), then master 1 (0.5 us) and master 0 (0.6 us).
static void arbitration_case(transray::hw::xbar::arbitration policy,
                             const std::vector<int>& expected_order) {
  bus_params p;
  p.policy = policy;
  bench b(3, 1, p);
  std::vector<int> order;
  const double start[3] = {0.6, 0.5, 0.0};
  for (int m = 0; m < 3; ++m)
    spawn([&, m] {
      sc_core::wait(us(start[m]));
      b.masters[m]->read_load(0);
      order.push_back(m);
    });
  sc_core::sc_start();
  BOOST_CHECK(order == expected_order);
  const auto& s = b.bus.arbitration_stats();
  BOOST_CHECK_EQUAL(s.requests, 3u);
  BOOST_CHECK_EQUAL(s.queued, 2u);
  BOOST_CHECK(sc_core::sc_time_stamp() == us(3.6));
  // First in line waits 1.2 - its arrival, the second 2.4 - its arrival.
  const double first = expected_order[1] == 1 ? 0.5 : 0.6;
  const double second = expected_order[2] == 1 ? 0.5 : 0.6;
  BOOST_CHECK(s.total_wait == us(1.2 - first) + us(2.4 - second));
  BOOST_CHECK(s.max_wait == us(2.4 - second));
}

BOOST_AUTO_TEST_CASE(arbitration_fifo) {
  arbitration_case(transray::hw::xbar::arbitration::fifo, {2, 1, 0});
}

BOOST_AUTO_TEST_CASE(arbitration_fixed_priority) {
  arbitration_case(transray::hw::xbar::arbitration::fixed_priority, {2, 0, 1});
}

// All three at t = 0: both policies serve 0, 1, 2, each 1.2 us apart.
BOOST_AUTO_TEST_CASE(arbitration_simultaneous) {
  bench b(3, 1);
  std::vector<sc_time> done(3);
  for (int m = 0; m < 3; ++m)
    spawn([&, m] {
      b.masters[m]->read_load(0);
      done[m] = sc_core::sc_time_stamp();
    });
  sc_core::sc_start();
  BOOST_CHECK(done[0] == us(1.2));
  BOOST_CHECK(done[1] == us(2.4));
  BOOST_CHECK(done[2] == us(3.6));
  BOOST_CHECK_EQUAL(b.bus.arbitration_stats().max_pending, 3u);
}

BOOST_AUTO_TEST_CASE(bad_addresses) {
  bench b(1, 2);
  spawn([&] {
    bus_master& m = *b.masters[0];
    std::uint32_t v = 0;
    // Beyond the last worker: refused by the bus after the address phase.
    BOOST_CHECK_EQUAL(m.read(2 * 0x100, v), tlm::TLM_ADDRESS_ERROR_RESPONSE);
    BOOST_CHECK(sc_core::sc_time_stamp() == us(0.4));
    // A hole in a worker's window, a misaligned register.
    BOOST_CHECK_EQUAL(m.read(0x100 + 0x10, v), tlm::TLM_ADDRESS_ERROR_RESPONSE);
    BOOST_CHECK_EQUAL(m.read(0x100 + 0x2, v), tlm::TLM_ADDRESS_ERROR_RESPONSE);
    // Read-only LOAD written, write-only COMMAND read.
    BOOST_CHECK_EQUAL(m.write(m.address_of(1, reg_load), 5), tlm::TLM_COMMAND_ERROR_RESPONSE);
    BOOST_CHECK_EQUAL(m.read(m.address_of(1, reg_command), v), tlm::TLM_COMMAND_ERROR_RESPONSE);
    // Unknown opcode.
    BOOST_CHECK_EQUAL(m.write(m.address_of(1, reg_command), 0x99), tlm::TLM_GENERIC_ERROR_RESPONSE);
    // FIFO overflow: depth 4, the fifth is refused.
    for (int i = 0; i < 4; ++i)
      BOOST_CHECK_EQUAL(m.write(m.address_of(0, reg_command), 0), tlm::TLM_OK_RESPONSE);
    BOOST_CHECK_EQUAL(m.write(m.address_of(0, reg_command), 0), tlm::TLM_GENERIC_ERROR_RESPONSE);
    BOOST_CHECK_EQUAL(b.workers[0]->queued_commands(), 4u);
    // The convenience calls report through SC_REPORT_ERROR (an exception by default).
    bool reported = false;
    try {
      m.read_load(7);
    } catch (const sc_core::sc_report& r) {
      reported = std::string(r.get_msg()).find("worker 7") != std::string::npos;
    }
    BOOST_CHECK(reported);
  });
  sc_core::sc_start();
  BOOST_CHECK_EQUAL(b.bus.stats().address_errors, 2u);
  BOOST_CHECK_EQUAL(b.workers[1]->stats().errors, 5u);
  BOOST_CHECK_EQUAL(b.workers[0]->stats().errors, 1u);
}

// A 2-byte access is a burst error (registers are whole 32-bit words).
BOOST_AUTO_TEST_CASE(bad_length) {
  bench b(1, 1);
  spawn([&] {
    std::uint16_t v = 0;
    tlm::tlm_generic_payload gp;
    gp.set_command(tlm::TLM_READ_COMMAND);
    gp.set_address(reg_load);
    gp.set_data_ptr(reinterpret_cast<unsigned char*>(&v));
    gp.set_data_length(2);
    gp.set_streaming_width(2);
    sc_time d = sc_core::SC_ZERO_TIME;
    b.masters[0]->out->b_transport(gp, d);
    BOOST_CHECK_EQUAL(gp.get_response_status(), tlm::TLM_BURST_ERROR_RESPONSE);
  });
  sc_core::sc_start();
}

// A register latches: what one side writes in an evaluation phase the other sees from the
// next phase on, whichever of the two processes SystemC runs first in that phase (which
// SystemC leaves open, and which changes with unrelated timed events).  Writer first
// here: a thread writes COMMAND (straight into the target's socket) and LOAD, then wakes
// a method by immediate notification, which runs in the same phase; a phase later
// everything is seen.  `same_phase_reader_first` makes the other order.
namespace {
struct direct_initiator : sc_core::sc_module {
  tlm_utils::simple_initiator_socket<direct_initiator> out{"out"};
  explicit direct_initiator(sc_core::sc_module_name n) : sc_core::sc_module(n) {}
  tlm::tlm_response_status write_command(std::uint32_t word) {
    tlm::tlm_generic_payload gp;
    gp.set_command(tlm::TLM_WRITE_COMMAND);
    gp.set_address(reg_command);
    gp.set_data_ptr(reinterpret_cast<unsigned char*>(&word));
    gp.set_data_length(4);
    gp.set_streaming_width(4);
    sc_time delay = sc_core::SC_ZERO_TIME;
    out->b_transport(gp, delay);
    return gp.get_response_status();
  }
};
}  // namespace

BOOST_AUTO_TEST_CASE(same_phase_order_independent) {
  worker_target w("w", 0);
  direct_initiator init("init");
  init.out.bind(w.in);
  std::vector<std::string> seen;
  const auto look = [&](const char* who) {
    command c;
    const bool took = w.try_take_command(c);
    seen.push_back(std::string(who) + (took ? " took" : " none") + " load " + std::to_string(w.published_load()) +
                   " status " + std::to_string(w.queued_commands()));
  };
  w.publish_load(3);
  sc_core::sc_event go;
  sc_core::sc_spawn_options o;
  o.spawn_method();
  o.dont_initialize();
  o.set_sensitivity(&go);
  sc_core::sc_spawn([&] { look("same"); }, "reader", &o);
  spawn([&] {
    sc_core::wait(us(1));
    w.publish_load(5);
    BOOST_CHECK_EQUAL(init.write_command(command{opcode::send_work, 1, 7}.encode()), tlm::TLM_OK_RESPONSE);
    go.notify();  // immediate: the method runs in this phase, after the writes
    sc_core::wait(sc_core::SC_ZERO_TIME);
    look("next");
  });
  sc_core::sc_start(us(2));
  BOOST_REQUIRE_EQUAL(seen.size(), 2u);
  BOOST_CHECK_EQUAL(seen[0], "same none load 3 status 1");
  // STATUS still counts the command taken in this phase: a bus read in it must not
  // depend on whether the take ran first.
  BOOST_CHECK_EQUAL(seen[1], "next took load 5 status 1");
}

// The reader first, then the writer, in one phase: the reader sees what it would have
// seen had the writer run first (the case above).
BOOST_AUTO_TEST_CASE(same_phase_reader_first) {
  bench b(1, 1);
  worker_target& w = *b.workers[0];
  w.publish_load(3);
  std::vector<std::string> seen;
  sc_core::sc_event go;
  spawn([&] {
    sc_core::wait(us(1));
    command c;
    const bool took = w.try_take_command(c);
    seen.push_back(std::string(took ? "took" : "none") + " load " + std::to_string(w.published_load()));
    go.notify();  // immediate: the writer runs in this phase, after the reader
  });
  spawn([&] {
    sc_core::wait(go);
    w.publish_load(9);
    seen.push_back("writer same load " + std::to_string(w.published_load()));
    sc_core::wait(sc_core::SC_ZERO_TIME);
    seen.push_back("writer next load " + std::to_string(w.published_load()));
  });
  sc_core::sc_start(us(2));
  BOOST_REQUIRE_EQUAL(seen.size(), 3u);
  BOOST_CHECK_EQUAL(seen[0], "none load 3");
  BOOST_CHECK_EQUAL(seen[1], "writer same load 3");
  BOOST_CHECK_EQUAL(seen[2], "writer next load 9");
}

// --vcd/--trace: `bus.master` is the master holding the bus from its grant to its
// release, `bus.worker` the worker addressed from the end of the address phase; both
// -1 otherwise.  Two masters read worker 1 at once (FIFO: master 0 first): master 0
// holds the bus over [0, 1.2) us and addresses worker 1 from 0.4 us; master 1 over
// [1.2, 2.4) us, worker 1 from 1.6 us.
BOOST_AUTO_TEST_CASE(trace_vcd) {
  const std::string file = "/tmp/transray_ctrlbus_trace_" + std::to_string(::getpid()) + ".vcd";
  {
    transray::hw::trace::vcd_session vcd(file, "bus.*");
    bench b(2, 2);
    spawn([&] { b.masters[0]->read_load(1); });
    spawn([&] { b.masters[1]->read_load(1); });
    sc_core::sc_start(us(3));  // a VCD shows a change once time has moved past it
    BOOST_CHECK_EQUAL(transray::hw::trace::trace_service::instance().traced_names().size(), 2u);
  }
  const std::string text = transray::tb::read_text(file);
  BOOST_REQUIRE(!text.empty());
  std::remove(file.c_str());
  // The identifiers of the two signals, from their $var lines.
  auto id_of = [&](const std::string& name) {
    const auto at = text.find(" " + name + " ");
    BOOST_REQUIRE(at != std::string::npos);
    const auto line = text.rfind("$var", at);
    char kind[16], ident[16];
    int width = 0;
    BOOST_REQUIRE(std::sscanf(text.c_str() + line, "$var %15s %d %15s", kind, &width, ident) == 3);
    return std::string(ident);
  };
  const std::string m = id_of("master"), w = id_of("worker");
  // The value a signal has after time t (ps), from the VCD's changes in order.
  auto value_after = [&](const std::string& id, long long t) {
    long long now = 0;
    std::string v = "?";
    std::size_t pos = text.find("$enddefinitions");
    for (;;) {
      const std::size_t eol = text.find('\n', pos);
      if (eol == std::string::npos) break;
      const std::string line = text.substr(pos, eol - pos);
      pos = eol + 1;
      if (!line.empty() && line[0] == '#') {
        now = std::stoll(line.substr(1));
        if (now > t) break;
      } else if (!line.empty() && line[0] == 'b') {
        const auto sp = line.find(' ');
        if (sp != std::string::npos && line.substr(sp + 1) == id) v = line.substr(1, sp - 1);
      }
    }
    return v;
  };
  auto as_int = [](const std::string& bits) {
    long long v = 0;
    for (char c : bits) v = v * 2 + (c == '1');
    if (bits.size() == 32 && bits[0] == '1') v -= 1LL << 32;  // two's complement
    return static_cast<int>(v);
  };
  BOOST_CHECK_EQUAL(as_int(value_after(m, 100'000)), 0);         // master 0 granted at 0
  BOOST_CHECK_EQUAL(as_int(value_after(w, 300'000)), -1);        // still in its address phase
  BOOST_CHECK_EQUAL(as_int(value_after(w, 500'000)), 1);         // worker 1 from 0.4 us
  BOOST_CHECK_EQUAL(as_int(value_after(m, 1'300'000)), 1);       // master 1 from 1.2 us
  BOOST_CHECK_EQUAL(as_int(value_after(w, 1'300'000)), -1);      // its address phase
  BOOST_CHECK_EQUAL(as_int(value_after(w, 1'700'000)), 1);
  BOOST_CHECK_EQUAL(as_int(value_after(m, 2'500'000)), -1);      // free after 2.4 us
  BOOST_CHECK_EQUAL(as_int(value_after(w, 2'500'000)), -1);
}

// The timed path (begin_timed / timed_access, the caller keeping the time, as the
// machine's master CPU does) against b_transport on a twin bus: the same transactions
// at the same times give the same waveforms, change for change, the same register
// accesses at the same instants, and the same statistics.  Both buses are traced; an
// address error is among the transactions.
BOOST_AUTO_TEST_CASE(timed_path_matches_b_transport) {
  const std::string file = "/tmp/transray_ctrlbus_timed_" + std::to_string(::getpid()) + ".vcd";
  transray::hw::trace::vcd_session vcd(file, "*bus.*");
  bench b(1, 3);  // "bus", driven by b_transport through master0
  control_bus xbus("xbus", bus_params{});
  bus_master xmaster("xmaster");  // bound, never used: the timed path needs no initiator
  xmaster.out.bind(xbus.in);
  std::vector<std::unique_ptr<worker_target>> xworkers;
  for (int w = 0; w < 3; ++w) {
    xworkers.push_back(std::make_unique<worker_target>(("xworker" + std::to_string(w)).c_str(), w));
    xbus.out.bind(xworkers.back()->in);
  }
  // Every change of both buses' waveforms, as (time, value), by signal.
  using changes = std::vector<std::pair<sc_time, int>>;
  changes seen[4];
  const char* names[4] = {"bus.master", "bus.worker", "xbus.master", "xbus.worker"};
  for (int i = 0; i < 4; ++i) {
    auto* sig = dynamic_cast<sc_core::sc_signal<int, sc_core::SC_MANY_WRITERS>*>(sc_core::sc_find_object(names[i]));
    BOOST_REQUIRE(sig);
    sc_core::sc_spawn_options o;
    o.spawn_method();
    o.set_sensitivity(&sig->value_changed_event());
    o.dont_initialize();
    sc_core::sc_spawn([&seen, i, sig] { seen[i].push_back({sc_core::sc_time_stamp(), sig->read()}); }, nullptr, &o);
  }
  // The schedule: a read, then a command, back to back; a pause; an address error; a read.
  struct access {
    double at_us;
    tlm::tlm_command cmd;
    std::uint64_t address;
  };
  const std::uint64_t win = bus_params{}.window;
  const std::vector<access> schedule = {{0.0, tlm::TLM_READ_COMMAND, 1 * win + reg_load},
                                        {1.2, tlm::TLM_WRITE_COMMAND, 2 * win + reg_command},
                                        {5.0, tlm::TLM_READ_COMMAND, 7 * win + reg_load},
                                        {7.0, tlm::TLM_READ_COMMAND, 0 * win + reg_id}};
  const std::uint32_t word = command{opcode::send_work, 1, 9}.encode();
  std::vector<tlm::tlm_response_status> status[2];
  spawn([&] {  // b_transport, from a thread
    for (const access& a : schedule) {
      sc_core::wait(us(a.at_us) - sc_core::sc_time_stamp());
      std::uint32_t v = word;
      tlm::tlm_generic_payload gp;
      set_register_access(gp, a.cmd, a.address, v);
      sc_time d = sc_core::SC_ZERO_TIME;
      b.bus.in.get_base_export()->b_transport(gp, d);  // as bus_master's socket does
      status[0].push_back(gp.get_response_status());
    }
  });
  spawn([&] {  // the timed path: the caller waits out the phases itself
    for (const access& a : schedule) {
      sc_core::wait(us(a.at_us) - sc_core::sc_time_stamp());
      std::uint32_t v = word;
      tlm::tlm_generic_payload gp;
      set_register_access(gp, a.cmd, a.address, v);
      xbus.begin_timed(sc_core::sc_time_stamp());
      sc_core::wait(xbus.address_phase());
      sc_core::wait(xbus.timed_access(gp));
      status[1].push_back(gp.get_response_status());
    }
  });
  sc_time taken[2];
  spawn([&] { b.workers[2]->take_command(); taken[0] = sc_core::sc_time_stamp(); });
  spawn([&] { xworkers[2]->take_command(); taken[1] = sc_core::sc_time_stamp(); });
  b.workers[1]->publish_load(5);
  xworkers[1]->publish_load(5);
  sc_core::sc_start(us(20));
  BOOST_TEST((status[0] == status[1]));
  BOOST_REQUIRE_EQUAL(status[1].size(), 4u);
  BOOST_TEST(status[1][2] == tlm::TLM_ADDRESS_ERROR_RESPONSE);
  BOOST_TEST((seen[0] == seen[2]), "the master waveforms differ");
  BOOST_TEST((seen[1] == seen[3]), "the worker waveforms differ");
  BOOST_TEST(seen[0].size() >= 4u);
  BOOST_TEST(seen[1].size() >= 6u);
  // The command reached worker 2 after the address phase of the transaction at 1.2 us.
  BOOST_TEST((taken[0] == us(1.6)));
  BOOST_TEST((taken[1] == taken[0]));
  BOOST_TEST(b.bus.stats().transactions == xbus.stats().transactions);
  BOOST_TEST(b.bus.stats().address_errors == xbus.stats().address_errors);
  BOOST_TEST(xbus.stats().address_errors == 1u);
  std::remove(file.c_str());
}
