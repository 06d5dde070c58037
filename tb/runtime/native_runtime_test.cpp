#define BOOST_TEST_MODULE runtime_native
#include <boost/test/unit_test.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstring>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include "runtime/native_coroutine.h"
#include "runtime/native_machine.h"

using namespace transray::runtime;
using transray::rt::Op;
using transray::rt::OpCounts;

BOOST_AUTO_TEST_CASE(rendezvous_moves_bytes_and_synchronises) {
  NativeMachine m;
  Processor& p = m.add_processor("p");
  Channel& c = p.make_channel("c");
  std::vector<std::string> log;
  int got = 0;
  p.spawn(Priority::low, "writer", [&](Context& ctx) {
    log.push_back("w:before");
    ctx.out(c, 42);
    log.push_back("w:after");
  });
  p.spawn(Priority::low, "reader", [&](Context& ctx) {
    log.push_back("r:before");
    ctx.in(c, got);
    log.push_back("r:after");
  });
  NativeRunResult r = m.run();
  BOOST_TEST(r.finished);
  BOOST_TEST(got == 42);
  // The writer blocks until the reader arrives: it cannot finish before r:before.
  BOOST_TEST(log.size() == 4u);
  BOOST_TEST(log[0] == "w:before");
  BOOST_TEST(log[1] == "r:before");
  auto pos = [&](const std::string& s) { return std::find(log.begin(), log.end(), s) - log.begin(); };
  BOOST_TEST(pos("w:after") > pos("r:before"));
  BOOST_TEST(p.stats().soft_messages == 1u);
  BOOST_TEST(p.stats().soft_bytes == sizeof(int));
}

BOOST_AUTO_TEST_CASE(reader_first_also_works) {
  NativeMachine m;
  Processor& p = m.add_processor("p");
  Channel& c = p.make_channel("c");
  char buf[6] = {};
  p.spawn(Priority::low, "reader", [&](Context& ctx) { ctx.in(c, buf, 5); });
  p.spawn(Priority::low, "writer", [&](Context& ctx) { ctx.out(c, "hello", 5); });
  BOOST_TEST(m.run().finished);
  BOOST_TEST(std::string(buf) == "hello");
}

BOOST_AUTO_TEST_CASE(size_mismatch_is_an_error) {
  NativeMachine m;
  Processor& p = m.add_processor("p");
  Channel& c = p.make_channel("c");
  p.spawn(Priority::low, "writer", [&](Context& ctx) { ctx.out(c, 1); });
  p.spawn(Priority::low, "reader", [&](Context& ctx) { char b; ctx.in(c, &b, 1); });
  BOOST_CHECK_THROW(m.run(), RuntimeError);
}

BOOST_AUTO_TEST_CASE(deadlock_is_reported_not_hung) {
  NativeMachine m;
  Processor& p = m.add_processor("p");
  Channel& c = p.make_channel("c");
  p.spawn(Priority::low, "lonely", [&](Context& ctx) { int v; ctx.in(c, v); });
  NativeRunResult r = m.run();
  BOOST_TEST(!r.finished);
  BOOST_REQUIRE(r.blocked.size() == 1u);
  BOOST_TEST(r.blocked[0] == "p.lonely: in on 'p.c'");
}

// A process that polls forever never blocks for good, so only the time limit stops it:
// at the last deadline within the limit, with the poller named as still waiting.
BOOST_AUTO_TEST_CASE(time_limit_stops_a_poller) {
  NativeOptions o;
  o.time_limit_us = 10'000;
  NativeMachine m(o);
  Processor& p = m.add_processor("p");
  std::uint64_t polls = 0;
  p.spawn(Priority::high, "poller", [&](Context& ctx) {
    for (;;) {
      ++polls;
      ctx.wait_until(ctx.timer() + 300);
    }
  });
  NativeRunResult r = m.run();
  BOOST_TEST(!r.finished);
  BOOST_TEST(r.timed_out);
  BOOST_TEST(r.high_ticks == 9'900u);  // the 33rd wake-up; the 34th would be at 10 200
  BOOST_TEST(polls == 34u);
  BOOST_REQUIRE(r.blocked.size() == 1u);
  BOOST_TEST(r.blocked[0].rfind("p.poller", 0) == 0u, r.blocked[0]);
}

BOOST_AUTO_TEST_CASE(timers_advance_logical_time) {
  NativeMachine m;
  Processor& p = m.add_processor("p");
  Ticks t_hi = 0, t_lo = 0;
  p.spawn(Priority::high, "h", [&](Context& ctx) {
    ctx.wait_until(ctx.timer() + 1500);
    t_hi = ctx.timer();
  });
  p.spawn(Priority::low, "l", [&](Context& ctx) {
    ctx.wait_until(10);  // 10 low ticks = 640 us
    t_lo = ctx.timer();
    BOOST_TEST(ctx.now_ps() == 640'000'000u);
  });
  BOOST_TEST(m.run().finished);
  BOOST_TEST(t_hi == 1500u);
  BOOST_TEST(t_lo == 10u);
  BOOST_TEST(m.high_ticks() == 1500u);
}

BOOST_AUTO_TEST_CASE(alt_picks_lowest_ready_index_and_times_out) {
  NativeMachine m;
  Processor& p = m.add_processor("p");
  Channel& a = p.make_channel("a");
  Channel& b = p.make_channel("b");
  std::vector<int> order;
  p.spawn(Priority::low, "wa", [&](Context& ctx) { ctx.out(a, 1); });
  p.spawn(Priority::low, "wb", [&](Context& ctx) { ctx.out(b, 2); });
  p.spawn(Priority::low, "alter", [&](Context& ctx) {
    ctx.wait_until(1);  // both writers are waiting by now
    for (;;) {
      std::size_t i = ctx.alt({Guard::input(b, false), Guard::input(a), Guard::input(b),
                               Guard::timeout(ctx.timer() + 5)});
      if (i == 3) {
        order.push_back(-1);
        break;
      }
      int v;
      ctx.in(i == 1 ? a : b, v);
      order.push_back(v);
    }
  });
  BOOST_TEST(m.run().finished);
  // b's disabled guard never wins; a (index 1) beats b (index 2); then the timeout.
  BOOST_TEST(order == (std::vector<int>{1, 2, -1}));
}

BOOST_AUTO_TEST_CASE(alt_wakes_on_late_partner) {
  NativeMachine m;
  Processor& p = m.add_processor("p");
  Channel& a = p.make_channel("a");
  std::size_t chosen = 99;
  int v = 0;
  Ticks when = 0;
  p.spawn(Priority::low, "alter", [&](Context& ctx) {
    chosen = ctx.alt({Guard::input(a), Guard::timeout(1000)});
    when = ctx.timer();
    if (chosen == 0) ctx.in(a, v);
  });
  p.spawn(Priority::high, "late", [&](Context& ctx) {
    ctx.wait_until(300);
    ctx.out(a, 7);
  });
  BOOST_TEST(m.run().finished);
  BOOST_TEST(chosen == 0u);
  BOOST_TEST(v == 7);
  BOOST_TEST(when == 300u / 64u);  // low clock
  // The stale timeout entry does not keep the run alive beyond the input.
  BOOST_TEST(m.high_ticks() == 300u);
}

BOOST_AUTO_TEST_CASE(alt_with_nothing_enabled_is_an_error) {
  NativeMachine m;
  Processor& p = m.add_processor("p");
  Channel& a = p.make_channel("a");
  p.spawn(Priority::low, "x", [&](Context& ctx) { ctx.alt({Guard::input(a, false)}); });
  BOOST_CHECK_THROW(m.run(), RuntimeError);
}

BOOST_AUTO_TEST_CASE(many_processes_fan_in) {
  constexpr int n = 2000;
  NativeMachine m(NativeOptions{64 * 1024});
  Processor& p = m.add_processor("p");
  std::vector<Channel*> chans;
  for (int i = 0; i < n; ++i) chans.push_back(&p.make_channel("c" + std::to_string(i)));
  long sum = 0;
  for (int i = 0; i < n; ++i)
    p.spawn(i % 2 ? Priority::high : Priority::low, "w" + std::to_string(i),
            [&, i](Context& ctx) { ctx.out(*chans[i], i); });
  p.spawn(Priority::low, "sink", [&](Context& ctx) {
    std::vector<Guard> g;
    for (auto* c : chans) g.push_back(Guard::input(*c));
    std::vector<bool> done(n, false);
    for (int k = 0; k < n; ++k) {
      for (int i = 0; i < n; ++i) g[i].enabled = !done[i];
      std::size_t i = ctx.alt(g.data(), g.size());
      int v;
      ctx.in(*chans[i], v);
      done[i] = true;
      sum += v;
    }
  });
  BOOST_TEST(m.run().finished);
  BOOST_TEST(sum == static_cast<long>(n) * (n - 1) / 2);
  BOOST_TEST(p.stats().processes_finished == static_cast<std::uint64_t>(n + 1));
}

BOOST_AUTO_TEST_CASE(pipeline_across_linked_processors) {
  // source -> stage on p0 -> link -> stage on p1 -> link -> sink on p2; values squared
  // on the way; order preserved.
  NativeMachine m;
  Processor& p0 = m.add_processor("p0");
  Processor& p1 = m.add_processor("p1");
  Processor& p2 = m.add_processor("p2");
  m.connect(p0, 1, p1, 3);
  m.connect(p1, 0, p2, 2);
  constexpr int n = 500;
  Channel& local = p0.make_channel("local");
  std::vector<long> seen;
  p0.spawn(Priority::low, "source", [&](Context& ctx) {
    for (long i = 0; i < n; ++i) ctx.out(local, i);
    ctx.out(local, -1L);
  });
  p0.spawn(Priority::high, "tx", [&](Context& ctx) {
    for (;;) {
      long v;
      ctx.in(local, v);
      ctx.out(ctx.link_out(1), v);
      if (v < 0) break;
    }
  });
  p1.spawn(Priority::low, "square", [&](Context& ctx) {
    for (;;) {
      long v;
      ctx.in(ctx.link_in(3), v);
      OpCounts ops;
      ops[Op::int_mul] = 1;
      ctx.charge(ops);
      ctx.out(ctx.link_out(0), v < 0 ? v : v * v);
      if (v < 0) break;
    }
  });
  p2.spawn(Priority::low, "sink", [&](Context& ctx) {
    for (;;) {
      long v;
      ctx.in(ctx.link_in(2), v);
      if (v < 0) break;
      seen.push_back(v);
    }
  });
  BOOST_TEST(m.run().finished);
  BOOST_REQUIRE(seen.size() == static_cast<std::size_t>(n));
  for (long i = 0; i < n; ++i) BOOST_TEST(seen[i] == i * i);
  BOOST_TEST(p1.stats().ops[Op::int_mul] == static_cast<std::uint64_t>(n + 1));
  BOOST_TEST(p0.stats().link_messages_out[1] == static_cast<std::uint64_t>(n + 1));
  BOOST_TEST(p1.stats().link_bytes_in[3] == (n + 1) * sizeof(long));
  BOOST_TEST(p2.stats().link_messages_in[2] == static_cast<std::uint64_t>(n + 1));
}

// A hard channel is a byte stream, as a link is: one output may be taken by several
// inputs and one input may take the bytes of several outputs (the firmware outputs a
// frame's header and body at once and inputs them separately).  ALT sees the bytes an
// output still offers.  Every call is one link message of its end.
BOOST_AUTO_TEST_CASE(hard_channel_is_a_byte_stream) {
  for (bool reader_first : {false, true}) {
    NativeMachine m;
    Processor& p0 = m.add_processor("p0");
    Processor& p1 = m.add_processor("p1");
    m.connect(p0, 2, p1, 1);
    std::vector<std::uint8_t> src(17);
    std::iota(src.begin(), src.end(), std::uint8_t{1});
    std::vector<std::uint8_t> got(17, 0);
    std::size_t alt_choice = 99;
    auto tx = [&](Context& ctx) {
      ctx.out(ctx.link_out(2), src.data(), 12);
      ctx.out(ctx.link_out(2), src.data() + 12, 5);
    };
    auto rx = [&](Context& ctx) {
      ctx.in(ctx.link_in(1), got.data(), 4);
      // 8 bytes of the first output are still offered: the input guard is ready.
      const Guard g[] = {Guard::input(ctx.link_in(1)), Guard::timeout(ctx.timer() + 1000)};
      alt_choice = ctx.alt(g, 2);
      ctx.in(ctx.link_in(1), got.data() + 4, 10);  // the rest of one output, part of the next
      ctx.in(ctx.link_in(1), got.data() + 14, 3);
    };
    if (reader_first) {
      p1.spawn(Priority::low, "rx", rx);
      p0.spawn(Priority::low, "tx", tx);
    } else {
      p0.spawn(Priority::low, "tx", tx);
      p1.spawn(Priority::low, "rx", rx);
    }
    BOOST_TEST(m.run().finished);
    BOOST_TEST(got == src);
    BOOST_TEST(alt_choice == 0u);
    BOOST_TEST(p0.stats().link_messages_out[2] == 2u);
    BOOST_TEST(p0.stats().link_bytes_out[2] == 17u);
    BOOST_TEST(p1.stats().link_messages_in[1] == 3u);
    BOOST_TEST(p1.stats().link_bytes_in[1] == 17u);
  }
}

// A zero-byte call on a link moves nothing and returns at once, with no partner (the
// T800's link engine finishes it on the spot); on a soft channel it synchronises.
BOOST_AUTO_TEST_CASE(zero_bytes_on_a_link_return_at_once) {
  NativeMachine m;
  Processor& p0 = m.add_processor("p0");
  Processor& p1 = m.add_processor("p1");
  m.connect(p0, 0, p1, 0);
  m.connect(p0, 1, p1, 1);
  int done = 0;
  // Nobody inputs from p1's link 0 or outputs to p0's link 1.
  p0.spawn(Priority::low, "tx", [&](Context& ctx) {
    ctx.out(ctx.link_out(0), nullptr, 0);
    ++done;
  });
  p1.spawn(Priority::low, "rx", [&](Context& ctx) {
    ctx.in(ctx.link_in(1), nullptr, 0);
    ++done;
  });
  Channel& soft = p1.make_channel("soft");
  p1.spawn(Priority::low, "lonely", [&](Context& ctx) { ctx.out(soft, nullptr, 0); });
  const NativeRunResult r = m.run();
  BOOST_TEST(!r.finished);  // only the soft output waits for a partner
  BOOST_TEST(r.blocked.size() == 1u);
  BOOST_TEST(done == 2);
  BOOST_TEST(p0.stats().link_messages_out[0] == 1u);
  BOOST_TEST(p1.stats().link_messages_in[1] == 1u);
}

BOOST_AUTO_TEST_CASE(link_misuse_is_reported) {
  NativeMachine m;
  Processor& p0 = m.add_processor("p0");
  Processor& p1 = m.add_processor("p1");
  BOOST_CHECK_THROW(p0.link_out(4), RuntimeError);
  m.connect(p0, 0, p1, 0);
  BOOST_CHECK_THROW(m.connect(p0, 0, p1, 1), RuntimeError);
  p0.spawn(Priority::low, "x", [&](Context& ctx) { int v = 0; ctx.out(ctx.link_out(2), v); });
  BOOST_CHECK_THROW(m.run(), RuntimeError);  // link 2 unconnected
}

BOOST_AUTO_TEST_CASE(foreign_soft_channel_is_an_error) {
  NativeMachine m;
  Processor& p0 = m.add_processor("p0");
  Processor& p1 = m.add_processor("p1");
  Channel& c = p0.make_channel("c");
  p1.spawn(Priority::low, "x", [&](Context& ctx) { ctx.out(c, 1); });
  BOOST_CHECK_THROW(m.run(), RuntimeError);
}

BOOST_AUTO_TEST_CASE(memory_is_finite) {
  NativeMachine m;
  Processor& p = m.add_processor("w7", NativeProcessorConfig{4096, 10000});
  std::string what;
  p.spawn(Priority::low, "db", [&](Context& ctx) {
    void* a = ctx.allocate(6000);
    std::memset(a, 1, 6000);
    try {
      ctx.allocate(5000);
    } catch (const OutOfMemory& e) {
      what = e.what();
    }
    ctx.deallocate(a);
    void* b = ctx.allocate(9000);  // fits again after the release
    ctx.deallocate(b);
    // On-chip: the reserved bytes below MemStart and this process's workspace are in use.
    ctx.allocate(4096 - default_reserved_on_chip_bytes - default_workspace_bytes, Memory::on_chip);
  });
  BOOST_TEST(m.run().finished);
  BOOST_TEST(what == "w7: external memory exhausted: asked for 5000 bytes with 6000 of 10000 in use");
  BOOST_TEST(p.memory(Memory::external).peak == 9000u);
  BOOST_TEST(p.memory(Memory::on_chip).peak == 4096u);
  BOOST_TEST(p.memory(Memory::on_chip).used == 4096u - default_workspace_bytes);  // the workspace went with it
}

// Workspaces go on-chip in spawn order while they fit, then to external memory; a
// finished process's workspace is free again; no room anywhere is an error naming it.
BOOST_AUTO_TEST_CASE(workspaces_are_placed_on_chip_while_they_fit) {
  NativeMachine m;
  Processor& p = m.add_processor("w1", NativeProcessorConfig{1024, 2000});
  BOOST_TEST(p.memory(Memory::on_chip).used == default_reserved_on_chip_bytes);
  p.spawn(Priority::high, "a", [](Context&) {}, 600);  // 112 + 600 = 712
  p.spawn(Priority::high, "b", [](Context&) {}, 400);  // 1112 > 1024: external
  p.spawn(Priority::high, "c", [](Context&) {}, 300);  // 1012: on-chip again
  BOOST_TEST(p.memory(Memory::on_chip).used == 1012u);
  BOOST_TEST(p.memory(Memory::external).used == 400u);
  BOOST_TEST(p.stats().external_workspaces == 1u);
  BOOST_TEST(m.run().finished);
  BOOST_TEST(p.memory(Memory::on_chip).used == default_reserved_on_chip_bytes);
  BOOST_TEST(p.memory(Memory::external).used == 0u);
  BOOST_CHECK_EXCEPTION(p.spawn(Priority::high, "huge", [](Context&) {}, 5000), OutOfMemory, [](const OutOfMemory& e) {
    return std::string(e.what()) ==
           "w1.huge: no room for a workspace of 5000 bytes: on-chip 112 of 1024 and external 0 of 2000 bytes in use";
  });
  // No on-chip RAM at all (DisableIntRAM): nothing reserved there, every workspace external.
  Processor& q = m.add_processor("w2", NativeProcessorConfig{0, 2000});
  q.spawn(Priority::high, "a", [](Context&) {});
  BOOST_TEST(q.memory(Memory::on_chip).used == 0u);
  BOOST_TEST(q.memory(Memory::external).used == default_workspace_bytes);
}

struct Tracked {
  int* live;
  explicit Tracked(int* l) : live(l) { ++*live; }
  ~Tracked() { --*live; }
};

BOOST_AUTO_TEST_CASE(blocked_processes_unwind_on_destruction) {
  int live = 0;
  {
    NativeMachine m;
    Processor& p = m.add_processor("p");
    Channel& c = p.make_channel("c");
    p.spawn(Priority::low, "server", [&](Context& ctx) {
      Tracked t(&live);
      for (;;) { int v; ctx.in(c, v); }
    });
    BOOST_TEST(!m.run().finished);
    BOOST_TEST(live == 1);
  }
  BOOST_TEST(live == 0);
}

BOOST_AUTO_TEST_CASE(process_exception_propagates) {
  NativeMachine m;
  Processor& p = m.add_processor("p");
  p.spawn(Priority::low, "bad", [&](Context&) { throw std::runtime_error("firmware bug"); });
  BOOST_CHECK_EXCEPTION(m.run(), std::runtime_error,
                        [](const std::runtime_error& e) { return std::string(e.what()) == "firmware bug"; });
}

BOOST_AUTO_TEST_CASE(high_priority_runs_first) {
  NativeMachine m;
  Processor& p = m.add_processor("p");
  std::vector<std::string> log;
  p.spawn(Priority::low, "l", [&](Context&) { log.push_back("low"); });
  p.spawn(Priority::high, "h", [&](Context& ctx) {
    log.push_back("high");
    ctx.spawn(Priority::high, "h2", [&](Context&) { log.push_back("high2"); });
  });
  BOOST_TEST(m.run().finished);
  BOOST_TEST(log == (std::vector<std::string>{"high", "high2", "low"}));
}

// Coroutine stacks come from shared arenas and are reused: many coroutines in turn (more
// than an arena holds), each using a few pages of stack, all run to the right result.
namespace {
// Recursion with a 512-byte frame that stays live across the call (no tail call).
int deep(int n, volatile char* prev = nullptr) {
  volatile char pad[512];
  pad[0] = static_cast<char>(n + (prev ? prev[0] : 0));
  if (n == 0) return pad[0];
  const int r = deep(n - 1, pad);
  return r + pad[0] % 7;
}
}  // namespace

BOOST_AUTO_TEST_CASE(coroutine_stacks_are_reused) {
  const int expect = deep(60);
  for (int round = 0; round < 3; ++round) {
    std::vector<std::unique_ptr<NativeCoroutine>> cs;
    std::vector<int> got(100, -1);
    for (int i = 0; i < 100; ++i)
      cs.push_back(std::make_unique<NativeCoroutine>(64 * 1024, [&got, i] { got[static_cast<std::size_t>(i)] = deep(60) + i; }));
    for (auto& c : cs) c->resume();
    for (int i = 0; i < 100; ++i) {
      BOOST_TEST(cs[static_cast<std::size_t>(i)]->finished());
      BOOST_TEST(got[static_cast<std::size_t>(i)] == expect + i);
    }
  }
}

// The guard page below a pooled stack still stops an overflow (in a child process: the
// fault ends it with SIGSEGV; without the guard it would run into the neighbouring stack).
BOOST_AUTO_TEST_CASE(coroutine_stack_overflow_faults) {
  std::vector<std::unique_ptr<NativeCoroutine>> neighbours;  // the arena around the child's stack is in use
  for (int i = 0; i < 3; ++i) neighbours.push_back(std::make_unique<NativeCoroutine>(64 * 1024, [] {}));
  const pid_t child = fork();
  BOOST_REQUIRE(child >= 0);
  if (child == 0) {
    std::signal(SIGSEGV, SIG_DFL);  // not Boost.Test's handler: die of the fault
    std::signal(SIGBUS, SIG_DFL);
    // 200 frames of 512+ bytes: some 40 KB beyond the 64 KB stack, into the guard page
    // (or, without it, into a neighbouring stack of the same arena).
    NativeCoroutine c(64 * 1024, [] { deep(200); });
    c.resume();
    _exit(0);  // only without a guard page
  }
  int status = 0;
  BOOST_REQUIRE(waitpid(child, &status, 0) == child);
  BOOST_TEST(WIFSIGNALED(status));
  if (WIFSIGNALED(status)) BOOST_TEST((WTERMSIG(status) == SIGSEGV || WTERMSIG(status) == SIGBUS));
}
