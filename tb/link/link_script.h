#pragma once
// A scripted use of one link, the way the T800's link engines use it: each end has a
// sender and a receiver, each issuing its calls one after another (the non-blocking path
// where the end has one, as the DMA engines do, else the blocking call from a thread),
// and a watcher on the end's data-arrived notice that behaves like the T800's ALT guard:
// it notes the first notice after each receive completion (and from the start), and
// ignores notices while a receive is in progress.  What is reported is everything such a
// user can see: every completion time, whether a call that completes at the instant it is
// made does so in the caller's own delta cycle, bytes available at each receive's
// completion (1 ps after it), and each noted notice.  Shared by the link testbenches.
#define SC_INCLUDE_DYNAMIC_PROCESSES
#include <cstdint>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <systemc>

#include "link/link_if.h"

namespace transray::tb {

struct script_op {
  std::uint64_t delay_ps = 0;  // after the previous call of this script finished
  bool absolute = false;       // delay_ps is the time of the call instead
  std::uint64_t n = 1;
};

struct link_script {
  hw::link::link_params p;
  std::vector<script_op> send[2], recv[2];  // [end]
  std::uint64_t tail_ps = 50'000'000;  // run on this long after the last call (late notices)
};

// "S0 d:n @t:n ... R1 d:n ..." : S<end>/R<end> starts that end's sender / receiver script;
// d:n waits d ps then makes a call of n bytes, @t:n makes it at time t.
inline bool parse_script_ops(const std::string& text, link_script& s) {
  std::istringstream in(text);
  std::string w;
  std::vector<script_op>* cur = nullptr;
  while (in >> w) {
    if (w.size() == 2 && (w[0] == 'S' || w[0] == 'R') && (w[1] == '0' || w[1] == '1')) {
      cur = w[0] == 'S' ? &s.send[w[1] - '0'] : &s.recv[w[1] - '0'];
      continue;
    }
    const auto colon = w.find(':');
    if (!cur || colon == std::string::npos) return false;
    script_op op;
    op.absolute = w[0] == '@';
    op.delay_ps = std::stoull(w.substr(op.absolute ? 1 : 0, colon - (op.absolute ? 1 : 0)));
    op.n = std::stoull(w.substr(colon + 1));
    cur->push_back(op);
  }
  return true;
}

class script_top : public sc_core::sc_module {
 public:
  script_top(const sc_core::sc_module_name& nm, const link_script& s) : sc_core::sc_module(nm), s_(s) {
    link = hw::link::make_link("link0", s.p);
    for (unsigned e = 0; e < 2; ++e) {
      for (auto& op : s_.send[e]) send_total_[e] += op.n;
      out_[e].assign(send_total_[e], 0);
      std::uint32_t x = 0xBEEFu * (e + 1);
      for (auto& b : out_[e]) {
        x = x * 1664525u + 1013904223u;
        b = static_cast<std::uint8_t>(x >> 24);
      }
      for (auto& op : s_.recv[e]) recv_total_[e] += op.n;
      in_[e].assign(recv_total_[e], 0);
      sc_core::sc_spawn([this, e] { run(e, true); }, sc_core::sc_gen_unique_name("sender"));
      sc_core::sc_spawn([this, e] { run(e, false); }, sc_core::sc_gen_unique_name("receiver"));
      sc_core::sc_spawn_options o;
      o.spawn_method();
      o.dont_initialize();
      o.set_sensitivity(&link->end(e).data_arrived_event());
      sc_core::sc_spawn([this, e] { watch(e); }, sc_core::sc_gen_unique_name("watch"), &o);
      sc_core::sc_spawn_options po;
      po.spawn_method();
      po.dont_initialize();
      po.set_sensitivity(&probe_ev_[e]);
      sc_core::sc_spawn([this, e] { avail_[e] += ' ' + std::to_string(link->end(e).available()); },
                        sc_core::sc_gen_unique_name("probe"), &po);
      armed_[e] = true;
    }
  }
  std::unique_ptr<hw::link::link_if> link;

  std::string report() {
    std::ostringstream o;
    for (unsigned e = 0; e < 2; ++e) {
      o << "S" << e << ":" << lines_[e][0] << " R" << e << ":" << lines_[e][1] << " A" << e << ":"
        << avail_[e] << " N" << e << ":" << notices_[e] << ' ';
    }
    bool ok = true;
    for (unsigned e = 0; e < 2; ++e) {
      const auto& sent = out_[1 - e];
      const std::size_t k = std::min(sent.size(), in_[e].size());
      ok = ok && std::equal(in_[e].begin(), in_[e].begin() + static_cast<std::ptrdiff_t>(k), sent.begin());
    }
    o << (ok ? "ok" : "CORRUPT");
    return o.str();
  }

 private:
  struct done_cb : hw::link::link_callback {
    sc_core::sc_event ev;
    bool done = false;
    std::uint64_t delta = 0;
    void link_complete() override {
      done = true;
      delta = sc_core::sc_delta_count();
      ev.notify();
    }
  };

  void run(unsigned e, bool is_send) {
    auto& ops = is_send ? s_.send[e] : s_.recv[e];
    auto& end = link->end(e);
    std::uint64_t off = 0;
    std::string& line = lines_[e][is_send ? 0 : 1];
    for (const auto& op : ops) {
      const std::uint64_t now = sc_core::sc_time_stamp().value();
      const std::uint64_t at = op.absolute ? op.delay_ps : now + op.delay_ps;
      if (at > now) sc_core::wait(sc_core::sc_time::from_value(at - now));
      const std::uint64_t t0 = sc_core::sc_time_stamp().value(), d0 = sc_core::sc_delta_count();
      if (!is_send) {
        busy_[e] = true;
        armed_[e] = false;
      }
      std::uint64_t d1 = 0;
      std::uint8_t* buf = is_send ? out_[e].data() + off : in_[e].data() + off;
      done_cb cb;
      const bool nb = is_send ? end.start_send(buf, op.n, cb) : end.start_receive(buf, op.n, cb);
      if (nb) {
        while (!cb.done) sc_core::wait(cb.ev);
        d1 = cb.delta;
      } else {
        if (is_send)
          end.send(buf, op.n);
        else
          end.receive(buf, op.n);
        d1 = sc_core::sc_delta_count();
      }
      off += op.n;
      const std::uint64_t t1 = sc_core::sc_time_stamp().value();
      line += ' ' + std::to_string(t1);
      // completed at once: in the caller's delta cycle, or (the bug this catches) later
      if (t1 == t0) line += d1 == d0 ? "=" : "+" + std::to_string(d1 - d0);
      if (!is_send) {
        // bytes left waiting, 1 ps on: at the instant itself a byte arriving then is
        // counted by the engines (their instant's order) but at bit level only once its
        // receiver has run, a delta cycle or two later
        probe_ev_[e].notify(sc_core::sc_time::from_value(1));
        busy_[e] = false;
        armed_[e] = true;
      }
    }
    if (++finished_ == 4) {
      sc_core::wait(sc_core::sc_time::from_value(s_.tail_ps));
      sc_core::sc_stop();
    }
  }

  void watch(unsigned e) {
    if (busy_[e] || !armed_[e]) return;
    armed_[e] = false;
    notices_[e] += ' ' + std::to_string(sc_core::sc_time_stamp().value());
  }

  link_script s_;
  std::vector<std::uint8_t> out_[2], in_[2];
  std::uint64_t send_total_[2] = {0, 0}, recv_total_[2] = {0, 0};
  std::string lines_[2][2], notices_[2], avail_[2];
  sc_core::sc_event probe_ev_[2];
  bool busy_[2] = {false, false}, armed_[2] = {true, true};
  int finished_ = 0;
};

// Elaborate, run to the end of the scripts and tail_ps more, return the report.
inline std::string run_link_script(const link_script& s) {
  sc_core::sc_report_handler::set_actions(sc_core::SC_INFO, sc_core::SC_DO_NOTHING);
  auto top = std::make_unique<script_top>("top", s);
  sc_core::sc_start();
  return top->report();
}

}  // namespace transray::tb
