#pragma once
// The two processes of one network port, a worker's or a router's: in.<port> takes
// frames off the link into buffers of the owner's pool and hands their numbers on;
// out.<port> asks for a frame, outputs it and frees the buffer (frame_pool.h).
#include <memory>
#include <string>

#include "firmware/frame_pool.h"
#include "firmware/switch.h"
#include "firmware/wiring.h"
#include "firmware/workspaces.h"
#include "runtime/runtime.h"

namespace transray::fw {

// `owner` holds the pool (`owner->pool`) and stays alive with the processes.
template <class Owner>
void spawn_port_processes(runtime::Processor& proc, const std::string& name, const SwitchPort& p,
                          runtime::Channel* to_owner, runtime::Channel* request, runtime::Channel* give,
                          const std::shared_ptr<Owner>& owner) {
  proc.spawn(runtime::Priority::high, name + ".in." + port_name(p.kind),
             [p, to_owner, owner](runtime::Context& ctx) { link_input_process(ctx, *p.in, *to_owner, owner->pool); },
             workspace::link_port);
  proc.spawn(runtime::Priority::high, name + ".out." + port_name(p.kind),
             [p, request, give, owner](runtime::Context& ctx) {
               link_output_process(ctx, *p.out, *request, *give, owner->pool);
             },
             workspace::link_port);
}

}  // namespace transray::fw
