#include "firmware/deploy.h"

#include <string>

#include "firmware/wiring.h"

namespace transray::fw {

template <class R>
void deploy(const SceneSetup<R>& setup, const MachineParams& p, Deployment& d, MachineRun& run) {
  const std::vector<TransputerPorts> ports = node_ports(p.rows, p.cols, p.routers, p.attach);
  const int nodes = p.rows * p.cols;
  run.workers.assign(static_cast<std::size_t>(nodes), WorkerStats{});
  run.switches.assign(static_cast<std::size_t>(nodes),
                      std::vector<SwitchStats>(std::max<std::size_t>(1, ports.size() - 1)));
  for (int n = 0; n < nodes; ++n) {
    const std::vector<runtime::Processor*>& procs = d.node[static_cast<std::size_t>(n)];
    const NodeAddress at{p.rows, p.cols, n / p.cols, n % p.cols, p.torus};
    WorkerSpec ws;
    ws.name = "w" + std::to_string(n);
    ws.id = n;
    ws.at = at;
    ws.routers = p.routers;
    runtime::Processor& wp = *procs[0];
    for (std::size_t l = 0; l < ports[0].links.size(); ++l) {
      const Port k = ports[0].links[l];
      if (k == Port::lbu_switch) {
        if (d.lbu_config_link >= 0 && d.master) {
          ws.lbu_in = &wp.link_in(static_cast<int>(l));
          ws.lbu_out = &wp.link_out(static_cast<int>(l));
          ws.lbu_cache_bytes = p.lbu_cache_bytes;
        }
        continue;
      }
      if (k == Port::display_switch) {
        if (d.display) {
          ws.display_in = &wp.link_in(static_cast<int>(l));
          ws.display_out = &wp.link_out(static_cast<int>(l));
        }
        continue;
      }
      if (cabled(k, p.rows, p.cols, p.torus, at.row, at.col))
        ws.net.push_back({k, &wp.link_out(static_cast<int>(l)), &wp.link_in(static_cast<int>(l))});
    }
    ws.control = d.registers.empty() ? nullptr : d.registers[static_cast<std::size_t>(n)];
    ws.eye_threshold = p.eye_threshold;
    ws.poll_seconds = p.worker_poll_seconds;
    ws.buffers_per_class = p.buffers_per_class;
    ws.chunk_slots = p.chunk_slots;
    ws.display_reply = p.display_reply;
    ws.switched = p.attach.rays_by_switch && ws.lbu_in != nullptr;
    ws.workers = nodes;
    ws.switched_request = p.switched_request;
    start_worker<R>(wp, ws, setup, &run.workers[static_cast<std::size_t>(n)],
                    p.routers == 0 ? &run.switches[static_cast<std::size_t>(n)][0] : nullptr);
    for (std::size_t t = 1; t < ports.size(); ++t) {
      SwitchSpec ss;
      ss.name = std::string(role_name(ports[t].role)) == "row router" ? "rx" : (ports[t].role == Role::column_router ? "ry" : "r");
      ss.role = ports[t].role;
      ss.at = at;
      ss.buffers_per_class = p.buffers_per_class;
      runtime::Processor& rp = *procs[t];
      for (std::size_t l = 0; l < ports[t].links.size(); ++l)
        if (cabled(ports[t].links[l], p.rows, p.cols, p.torus, at.row, at.col))
          ss.ports.push_back({ports[t].links[l], &rp.link_out(static_cast<int>(l)), &rp.link_in(static_cast<int>(l))});
      start_router(rp, ss, &run.switches[static_cast<std::size_t>(n)][t - 1]);
    }
  }
  if (d.master && d.bus) {
    MasterSpec ms;
    ms.bus = d.bus;
    ms.strategy = setup.strategy;
    ms.poll_seconds = p.master_poll_seconds;
    ms.slot_count = setup.layout.slot_count();
    ms.chunk_slots = p.chunk_slots;
    ms.chunks_ahead = p.chunks_ahead;
    if (d.lbu_config_link >= 0 && setup.strategy == Strategy::distributed) {
      ms.lbu_config = &d.master->link_out(d.lbu_config_link);
      ms.lbu_port = d.worker_lbu_port;
      ms.lbu_link = link_of(ports[0], Port::lbu_switch);
      ms.lbu_disparity = p.lbu_disparity;
      ms.lbu_min_load = p.lbu_min_load;
      ms.lbu_max_transfer_rays = p.lbu_max_transfer_rays;
      ms.lbu_settle_seconds = p.lbu_settle_seconds;
      ms.lbu_pairing = p.lbu_pairing;
      ms.grid = accel::ProcessorGrid{p.rows, p.cols, p.torus};
      ms.switched = p.attach.rays_by_switch;
      ms.switched_both_ways = p.switched_both_ways;
    }
    start_master(*d.master, ms, &run.master);
  }
  if (d.display) {
    DisplaySpec ds;
    ds.config_out = &d.display->link_out(d.display_config_link);
    for (std::size_t k = 0; k < d.display_data_links.size(); ++k)
      ds.data.push_back({&d.display->link_out(d.display_data_links[k]), &d.display->link_in(d.display_data_links[k]),
                         d.display_ports[k]});
    ds.worker_port = d.worker_display_port;
    ds.layout = setup.layout;
    ds.frame_store = d.frame_store;
    ds.poll_seconds = p.display_poll_seconds;
    ds.reply = p.display_reply;
    ds.max_per_poll = p.display_max_per_poll;
    start_display(*d.display, ds, &run.display);
  }
}

render::Film collect_film(const render::FilmLayout& layout, const MachineRun& run) {
  render::Film film(layout);
  for (const WorkerStats& w : run.workers)
    for (const SlotValue& v : w.finished) film.add(v.slot, v.rgb);
  return film;
}

render::RayStats total_rays(const MachineRun& run) {
  render::RayStats t;
  for (const WorkerStats& w : run.workers) t += w.rays;
  return t;
}

template <class R>
NativeRunOutput run_native(const SceneSetup<R>& setup, const MachineParams& params) {
  NativeRunOutput out;
  runtime::NativeOptions no;
  no.time_limit_us = static_cast<runtime::Ticks>(params.native_time_limit_seconds * runtime::high_ticks_per_second);
  runtime::NativeMachine m(no);
  const int nodes = params.rows * params.cols;
  MachineParams p = params;
  p.attach.rays_by_switch = p.attach.rays_by_switch && setup.strategy == Strategy::distributed && nodes >= 2;
  p.attach.lbu_switch = (p.native_lbu || p.attach.rays_by_switch) && setup.strategy == Strategy::distributed && nodes >= 2;
  p.attach.display_switch = false;  // no display natively
  const std::vector<TransputerPorts> ports = node_ports(p.rows, p.cols, p.routers, p.attach);
  runtime::NativeProcessorConfig pc;
  pc.external_bytes = p.external_bytes;
  Deployment d;
  d.node.resize(static_cast<std::size_t>(nodes));
  for (int n = 0; n < nodes; ++n)
    for (std::size_t t = 0; t < ports.size(); ++t)
      d.node[static_cast<std::size_t>(n)].push_back(
          &m.add_processor((t == 0 ? "w" : t == 1 ? "rx" : "ry") + std::to_string(n), pc));
  for (const GridLink& g : grid_links(p.rows, p.cols, p.torus, p.routers, p.attach))
    m.connect(*d.node[static_cast<std::size_t>(g.node_a)][static_cast<std::size_t>(g.t_a)], g.link_a,
              *d.node[static_cast<std::size_t>(g.node_b)][static_cast<std::size_t>(g.t_b)], g.link_b);
  d.master = &m.add_processor("master", pc);
  if (p.attach.lbu_switch) {
    // The runtime-level C004: link-pair [1, a, b] joins port a's and port b's links,
    // disconnect-pair [6, a, b] parts them (the master only does either while both are idle).
    runtime::Processor& xb = m.add_processor("lbu_xbar", pc);
    m.connect(*d.master, 0, xb, 0);
    d.lbu_config_link = 0;
    const int ll = link_of(ports[0], Port::lbu_switch);
    std::vector<runtime::Processor*> wk;
    for (int n = 0; n < nodes; ++n) {
      wk.push_back(d.node[static_cast<std::size_t>(n)][0]);
      d.worker_lbu_port.push_back(n);
    }
    xb.spawn(runtime::Priority::high, "c004", [&m, wk, ll](runtime::Context& ctx) {
      for (;;) {
        std::uint8_t c[3];
        ctx.in(ctx.link_in(0), c, 3);
        if (c[1] >= wk.size() || c[2] >= wk.size())
          throw runtime::RuntimeError("lbu_xbar: port out of range");
        if (c[0] == 1) m.connect(*wk[c[1]], ll, *wk[c[2]], ll);
        else if (c[0] == 6) m.disconnect(*wk[c[1]], ll);
        else throw runtime::RuntimeError("lbu_xbar: command " + std::to_string(c[0]) + " not modelled natively");
      }
    });
  }
  NativeControl ctl(nodes);
  d.bus = &ctl;
  for (int n = 0; n < nodes; ++n) d.registers.push_back(&ctl.worker(n));
  deploy(setup, p, d, out.run);
  out.result = m.run();
  out.film = collect_film(setup.layout, out.run);
  return out;
}

template void deploy(const SceneSetup<float>&, const MachineParams&, Deployment&, MachineRun&);
template void deploy(const SceneSetup<double>&, const MachineParams&, Deployment&, MachineRun&);
template NativeRunOutput run_native(const SceneSetup<float>&, const MachineParams&);
template NativeRunOutput run_native(const SceneSetup<double>&, const MachineParams&);

}  // namespace transray::fw
