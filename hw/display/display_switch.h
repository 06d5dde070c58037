#pragma once
// The display switch (seed: "a dedicated display transputer drives a second switch to
// which two of its four links are connected.  The free link of each worker transputer in
// a basic module is connected to this switch as well").  A crossbar instance with the
// display transputer's two links on ports 0 and 1 and worker w's free link on port 2 + w,
// plus the fabric that joins a display link to the selected worker through it (one hop).
// Ports beyond display_links + workers stay unused.
// The display transputer programs it through the crossbar's configuration link, which
// the C++ helper select() drives (arbitrated; requester 0 is the display transputer).
#include <memory>
#include <string>
#include <vector>

#include <systemc>

#include "link/link_if.h"
#include "switch/crossbar.h"
#include "switch/fabric.h"

namespace transray::hw::display {

struct display_switch_params {
  int display_links = 2;        // seed: two of the display transputer's four links
  xbar::crossbar_params xbar;   // ports (default 72) must be >= display_links + workers
  link::link_params link;       // the data links (display <-> worker), hops set by the fabric
};

class display_switch : public sc_core::sc_module {
 public:
  display_switch(sc_core::sc_module_name name, int workers, display_switch_params params = {});

  int workers() const { return workers_; }
  int display_links() const { return params_.display_links; }
  static int worker_port(int display_links, int w) { return display_links + w; }

  // Ends for binding: the display transputer's link k, worker w's free link.
  link::link_end_if& display_end(int k);
  link::link_end_if& worker_end(int w);

  // From an SC_THREAD: join display link k to worker w (breaking whatever k was joined
  // to), in one arbitrated configuration request; returns when the path is usable.
  void select(int k, int w, int requester = 0);
  // The worker display link k is joined to, -1 if none.
  int selected(int k) const { return selected_.at(k); }

  xbar::crossbar& crossbar() { return xbar_; }
  xbar::fabric& fabric() { return fabric_; }

 private:
  static xbar::crossbar_params sized(xbar::crossbar_params p, int needed, const char* name);

  int workers_;
  display_switch_params params_;
  xbar::crossbar xbar_;
  xbar::fabric fabric_;
  std::vector<link::link_end_if*> display_ends_, worker_ends_;
  std::vector<int> selected_;
};

}  // namespace transray::hw::display
