#include "display/display_switch.h"

#include <stdexcept>

namespace transray::hw::display {

xbar::crossbar_params display_switch::sized(xbar::crossbar_params p, int needed,
                                            const char* name) {
  if (p.ports < needed)
    throw std::invalid_argument(std::string(name) + ": a " + std::to_string(p.ports) +
                                "-port switch cannot hold the display links and workers (" +
                                std::to_string(needed) + " ports needed)");
  return p;
}

static int checked_workers(int workers, int display_links, const char* name) {
  if (workers < 1 || display_links < 1)
    throw std::invalid_argument(std::string(name) + ": needs at least one worker and one "
                                "display link (got " + std::to_string(workers) + " and " +
                                std::to_string(display_links) + ")");
  return workers;
}

display_switch::display_switch(sc_core::sc_module_name name, int workers,
                               display_switch_params params)
    : sc_core::sc_module(name),
      workers_(checked_workers(workers, params.display_links, this->name())),
      params_(params),
      xbar_("xbar", sized(params_.xbar, params_.display_links + workers, this->name())),
      // One routed link per display link: only display<->worker paths are ever made.
      fabric_("fabric", {&xbar_}, {params_.link, {static_cast<unsigned>(params_.display_links)}}),
      selected_(params_.display_links, -1) {
  for (int k = 0; k < params_.display_links; ++k)
    display_ends_.push_back(&fabric_.attach(xbar_, k, std::string(this->name()) + ".display" +
                                                          std::to_string(k)));
  for (int w = 0; w < workers; ++w)
    worker_ends_.push_back(&fabric_.attach(xbar_, worker_port(params_.display_links, w),
                                           std::string(this->name()) + ".worker" +
                                               std::to_string(w)));
}

link::link_end_if& display_switch::display_end(int k) {
  if (k < 0 || k >= params_.display_links)
    throw std::out_of_range(std::string(name()) + ": display link " + std::to_string(k) +
                            " out of range 0.." + std::to_string(params_.display_links - 1));
  return *display_ends_[k];
}

link::link_end_if& display_switch::worker_end(int w) {
  if (w < 0 || w >= workers_)
    throw std::out_of_range(std::string(name()) + ": worker " + std::to_string(w) +
                            " out of range 0.." + std::to_string(workers_ - 1));
  return *worker_ends_[w];
}

void display_switch::select(int k, int w, int requester) {
  display_end(k);  // range checks
  worker_end(w);
  const int port = worker_port(params_.display_links, w);
  std::vector<std::uint8_t> bytes;
  const int old = selected_[k];
  if (old == w) return;
  if (old >= 0) {
    const auto d = xbar::encode({xbar::cmd_disconnect_pair, k, worker_port(params_.display_links, old)});
    bytes.insert(bytes.end(), d.begin(), d.end());
  }
  // A worker is on one display link at a time: take it from the other link first.
  for (int j = 0; j < params_.display_links; ++j)
    if (j != k && selected_[j] == w) {
      const auto d = xbar::encode({xbar::cmd_disconnect_pair, j, port});
      bytes.insert(bytes.end(), d.begin(), d.end());
      selected_[j] = -1;
    }
  const auto c = xbar::encode({xbar::cmd_link_pair, k, port});
  bytes.insert(bytes.end(), c.begin(), c.end());
  selected_[k] = w;
  xbar_.configure(requester, bytes);
}

}  // namespace transray::hw::display
