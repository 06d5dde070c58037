#pragma once
// Types shared by the protocol engines (os_engine, ds_engine): plain C++ discrete-event
// models of a link's exact timing, integer ps, no SystemC.  The message and character
// fidelities drive an engine; the bit fidelity re-implements the same rules on wires.
#include <cstdint>
#include <deque>
#include <limits>
#include <vector>

#include "link/link_if.h"

namespace transray::hw::link {

constexpr std::uint64_t never = std::numeric_limits<std::uint64_t>::max();

// A send() or receive() call: it ends when the stream position reaches end_pos.
struct request {
  std::uint64_t id;
  std::uint64_t end_pos;  // cumulative bytes (OS, DS receive) or characters (DS send)
  std::uint64_t t_issue;
};

struct completion {
  std::uint64_t id;
  std::uint64_t t;
};

// What one engine step produced (all at the step's time unless stated).
struct step_output {
  std::vector<completion> done;        // send()/receive() calls that finished
  std::vector<unsigned> buffered;      // ends at which a byte arrived with no receive() waiting
  std::vector<unsigned> wire_started;  // wires on which a (non-NULL) character started
};

}  // namespace transray::hw::link
