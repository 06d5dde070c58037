// The factory: protocol x fidelity -> one of four implementations of link_if.
#include "link/ds_bit_link.h"
#include "link/engine_link.h"
#include "link/os_bit_link.h"

namespace transray::hw::link {

std::unique_ptr<link_if> make_link(const std::string& name, const link_params& p) {
  const link_timing t = derive_timing(p);
  const sc_core::sc_module_name nm(name.c_str());
  if (p.level == fidelity::bit) {
    if (p.proto == protocol::os) return std::make_unique<os_bit_link>(nm, p, t);
    return std::make_unique<ds_bit_link>(nm, p, t);
  }
  if (p.proto == protocol::os) return std::make_unique<engine_link<os_engine>>(nm, p, t);
  return std::make_unique<engine_link<ds_engine>>(nm, p, t);
}

}  // namespace transray::hw::link
