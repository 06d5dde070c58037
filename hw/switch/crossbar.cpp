#include "switch/crossbar.h"

#include <stdexcept>

#include "sched/schedule_perturbation.h"
#include "trace/trace.h"

namespace transray::hw::xbar {

static const char* const msg_type = "transray/switch/crossbar";

static const crossbar_params& checked(const crossbar_params& p, const std::string& n) {
  if (p.ports < 1 || p.ports > max_ports)
    throw std::invalid_argument(n + ": ports = " + std::to_string(p.ports) +
                                ", expected 1.." + std::to_string(max_ports) +
                                " (a port number is one command byte; 255 is the enquire "
                                "'unconnected' reply)");
  if (!(p.hop_delay_bits >= 0))
    throw std::invalid_argument(n + ": hop_delay_bits must be >= 0");
  if (p.settle < sc_core::SC_ZERO_TIME) throw std::invalid_argument(n + ": settle must be >= 0");
  if (p.requesters < 1) throw std::invalid_argument(n + ": requesters must be >= 1");
  return p;
}

crossbar::crossbar(sc_core::sc_module_name name, crossbar_params params)
    : sc_core::sc_module(name),
      params_(checked(params, this->name())),
      driver_(params_.ports, -1),
      config_link_(link::make_link("config_link", params_.config_link)),
      arbiter_("arbiter", params_.policy, params_.requesters) {
  out_sig_.reserve(params_.ports);
  for (int o = 0; o < params_.ports; ++o) {
    const std::string n = "out" + std::to_string(o);
    out_sig_.push_back(std::make_unique<sc_core::sc_signal<int>>(n.c_str(), -1));
    trace::trace_service::instance().add(*out_sig_.back());
  }
  SC_HAS_PROCESS(crossbar);
  SC_THREAD(server);
  SC_THREAD(driver);
}

crossbar::~crossbar() = default;

int crossbar::driver_of(int out) const {
  if (out < 0 || out >= params_.ports)
    throw std::out_of_range(std::string(name()) + ": output " + std::to_string(out) +
                            " out of range 0.." + std::to_string(params_.ports - 1));
  return driver_[out];
}

const sc_core::sc_signal<int>& crossbar::output_signal(int out) const {
  driver_of(out);  // range check
  return *out_sig_[out];
}

void crossbar::apply(const command& c) {
  switch (c.op) {
    case cmd_connect: driver_[c.b] = c.a; break;
    case cmd_link_pair: driver_[c.b] = c.a; driver_[c.a] = c.b; break;
    case cmd_reset: std::fill(driver_.begin(), driver_.end(), -1); break;
    case cmd_disconnect_output: driver_[c.a] = -1; break;
    case cmd_disconnect_pair: driver_[c.a] = -1; driver_[c.b] = -1; break;
    default: return;  // enquire changes nothing
  }
  // Written only by the server thread, or during elaboration (preset), so each signal
  // keeps a single driver.
  for (int o = 0; o < params_.ports; ++o)
    if (out_sig_[o]->read() != driver_[o]) out_sig_[o]->write(driver_[o]);
  if (sc_core::sc_is_running()) changed_.notify(sc_core::SC_ZERO_TIME);
  for (auto& l : listeners_) l();
}

void crossbar::refuse(const std::string& why) {
  ++stats_.refused;
  stats_.last_error = std::string(name()) + ": configuration link: " + why;
  SC_REPORT_WARNING(msg_type, stats_.last_error.c_str());
}

// The switch's side of the configuration link: take one command's bytes, let the setting
// settle, apply it (reply to an enquire), repeat.
void crossbar::server() {
  link::link_end_if& end = config_link_->end(1);
  for (;;) {
    std::uint8_t bytes[3] = {0, 0, 0};
    end.receive(bytes, 1);
    const unsigned n = command_length(bytes[0]);
    if (n == 0) {
      refuse("unknown command byte " + std::to_string(bytes[0]) + " skipped");
      ++processed_;
      processed_ev_.notify(sc_core::SC_ZERO_TIME);
      continue;
    }
    if (n > 1) end.receive(bytes + 1, n - 1);
    command c;
    c.op = bytes[0];
    if (n >= 2) c.a = bytes[1];
    if (n >= 3) c.b = bytes[2];
    sched::wait(params_.settle);
    const std::string e = check(c, params_.ports);
    if (!e.empty()) {
      refuse(e + " (command ignored)");
    } else {
      apply(c);
      ++stats_.commands;
    }
    if (c.op == cmd_enquire) {
      const std::uint8_t reply = (e.empty() && driver_[c.a] >= 0)
                                     ? static_cast<std::uint8_t>(driver_[c.a])
                                     : enquire_unconnected;
      end.send(&reply, 1);
    }
    ++processed_;
    processed_ev_.notify(sc_core::SC_ZERO_TIME);
  }
}

std::vector<std::uint8_t> crossbar::configure(int requester,
                                              const std::vector<std::uint8_t>& bytes) {
  std::vector<command> cmds;
  std::string error;
  if (!decode(bytes, params_.ports, cmds, error))
    throw std::invalid_argument(std::string(name()) + ": " + error);
  arbiter_.acquire(requester);
  const sc_core::sc_time granted = sc_core::sc_time_stamp();
  ++stats_.configure_calls;
  job_ = &cmds;
  job_replies_.clear();
  job_ev_.notify();
  while (job_) sc_core::wait(job_done_ev_);
  std::vector<std::uint8_t> replies = std::move(job_replies_);
  stats_.total_service += sc_core::sc_time_stamp() - granted;
  arbiter_.release();
  return replies;
}

// The controller's end of the configuration link is driven by this one thread (whoever
// holds the grant hands it the commands), so the link sees a single sender.  Commands go
// one at a time: an enquire's reply is read before the next command is sent.
void crossbar::driver() {
  link::link_end_if& end = config_link_->end(0);
  for (;;) {
    while (!job_) sc_core::wait(job_ev_);
    const std::uint64_t target = processed_ + job_->size();
    for (const command& c : *job_) {
      const std::vector<std::uint8_t> b = encode(c);
      end.send(b.data(), b.size());
      if (c.op == cmd_enquire) {
        std::uint8_t r = 0;
        end.receive(&r, 1);
        job_replies_.push_back(r);
      }
    }
    while (processed_ < target) sc_core::wait(processed_ev_);
    job_ = nullptr;
    job_done_ev_.notify();
  }
}

// Port numbers are checked as ints, before they are narrowed to command bytes.
std::vector<std::uint8_t> crossbar::checked_encode(const command& c) const {
  const std::string e = check(c, params_.ports);
  if (!e.empty()) throw std::out_of_range(std::string(name()) + ": " + e);
  return encode(c);
}

void crossbar::connect(int requester, int in, int out) {
  configure(requester, checked_encode({cmd_connect, in, out}));
}
void crossbar::link_pair(int requester, int a, int b) {
  configure(requester, checked_encode({cmd_link_pair, a, b}));
}
int crossbar::enquire(int requester, int out) {
  const std::uint8_t r = configure(requester, checked_encode({cmd_enquire, out, -1})).at(0);
  return r == enquire_unconnected ? -1 : r;
}
void crossbar::reset(int requester) { configure(requester, checked_encode({cmd_reset, -1, -1})); }
void crossbar::disconnect_output(int requester, int out) {
  configure(requester, checked_encode({cmd_disconnect_output, out, -1}));
}
void crossbar::disconnect_pair(int requester, int a, int b) {
  configure(requester, checked_encode({cmd_disconnect_pair, a, b}));
}

void crossbar::preset(const std::vector<std::uint8_t>& bytes) {
  if (sc_core::sc_is_running())
    throw std::logic_error(std::string(name()) + ": preset() is for elaboration; use configure()");
  std::vector<command> cmds;
  std::string error;
  if (!decode(bytes, params_.ports, cmds, error))
    throw std::invalid_argument(std::string(name()) + ": preset: " + error);
  for (const command& c : cmds) {
    apply(c);
    ++stats_.presets;
  }
}

}  // namespace transray::hw::xbar
