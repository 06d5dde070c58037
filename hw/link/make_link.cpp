// The factory: protocol x fidelity -> one of four implementations of link_if.
#include "link/ds_bit_link.h"
#include "link/engine_link.h"
#include "link/os_bit_link.h"
#include "trace/trace.h"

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

bool trace_names_wires(const std::string& full_name, protocol proto) {
  const trace::trace_service& ts = trace::trace_service::instance();
  if (!ts.is_open()) return false;
  static const char* const os_wires[] = {".os.data0", ".os.data1", ".os.data0_far", ".os.data1_far"};
  static const char* const ds_wires[] = {".ds.d0", ".ds.s0", ".ds.d1", ".ds.s1",
                                         ".ds.d0_far", ".ds.s0_far", ".ds.d1_far", ".ds.s1_far"};
  const std::string busy = full_name + ".busy0";
  if (proto == protocol::os) {
    for (const char* w : os_wires)
      if (ts.selects_apart(full_name + w, busy)) return true;
  } else {
    for (const char* w : ds_wires)
      if (ts.selects_apart(full_name + w, busy)) return true;
  }
  return false;
}

}  // namespace transray::hw::link
