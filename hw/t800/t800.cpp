#include "t800/t800.h"

#include <stdexcept>

#include "t800/cpu.h"
#include "t800/link_engine.h"

namespace transray::hw::t800 {

T800::T800(sc_core::sc_module_name name, const Params& params) : sc_module(name), params_(params) {
  validate(params_);
  cpu_ = std::make_unique<Cpu>("cpu", std::string(this->name()), params_, nullptr);
  for (int i = 0; i < runtime::link_count; ++i) {
    engines_[i] = std::make_unique<LinkEngine>(("link" + std::to_string(i)).c_str(), i, *cpu_);
    cpu_->link_socket[i].bind(engines_[i]->in);
    cpu_->engines_[i] = engines_[i].get();
  }
}

T800::~T800() = default;

void T800::bind_link(int i, link::link_end_if& end) {
  if (i < 0 || i >= runtime::link_count)
    throw std::invalid_argument(std::string(name()) + ": link " + std::to_string(i) +
                                " does not exist (a transputer has links 0..3)");
  if (engines_[i]->bound())
    throw std::invalid_argument(std::string(name()) + ": link " + std::to_string(i) + " is bound twice");
  engines_[i]->bind(end);
}

bool T800::link_bound(int i) const { return i >= 0 && i < runtime::link_count && engines_[i]->bound(); }
runtime::Processor& T800::processor() { return cpu_->processor(); }
const Params& T800::params() const { return params_; }
std::uint64_t T800::cycle_ps() const { return t800::cycle_ps(params_); }
runtime::ProcessorStats T800::stats() const { return cpu_->stats(); }
std::uint64_t T800::local_time_ps() const { return cpu_->local_time_ps(); }
std::exception_ptr T800::failure() const { return cpu_->failure(); }
void T800::rethrow_failure() const {
  if (auto e = cpu_->failure()) std::rethrow_exception(e);
}
std::vector<std::string> T800::unfinished() const { return cpu_->unfinished(); }
std::vector<ProcessTime> T800::process_times() const { return cpu_->process_times(); }
void T800::record_utilisation(std::uint64_t bin_ps) {
  cpu_->record_utilisation(bin_ps);
  for (auto& e : engines_) e->record_engagement(bin_ps);
}
UtilisationTimeline T800::utilisation() const { return cpu_->utilisation(); }
BinnedTime T800::link_engagement(int link, bool out) const {
  if (link < 0 || link >= runtime::link_count)
    throw std::invalid_argument(std::string(name()) + ": link " + std::to_string(link) + " does not exist");
  const BinnedTime* b = engines_[link]->engagement(out);
  if (!b) throw std::logic_error(std::string(name()) + ": link engagement not recorded (record_utilisation before sc_start)");
  return *b;
}

}  // namespace transray::hw::t800
