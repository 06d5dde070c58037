#define BOOST_TEST_MODULE firmware_lbu
#include <boost/test/unit_test.hpp>

#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "common/source_dir.h"
#include "firmware/control.h"
#include "firmware/lbu.h"
#include "firmware/lbu_master.h"
#include "firmware/setup.h"
#include "runtime/native_machine.h"
#include "render/native_renderer.h"
#include "scene/nff_reader.h"

// The LBU's pieces without a machine: a sub-region's database as bytes, installed on a
// worker that does not own it, gives exactly the native grid's cells and primitives for
// that sub-region; eviction takes them away again; LOAD and command words round-trip;
// the master's pairing rule.

using namespace transray;

namespace {

template <class T>
bool same_bytes(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

struct Fixture {
  scene::Scene scene;
  render::RenderSettings settings;
  fw::SceneSetup<float> setup;
  Fixture() {
    scene = scene::read_nff_file(tb::spd_dir() + "/balls-s1.nff");
    settings.width = settings.height = 8;
    settings.resolution_given = true;
    render::resolve(settings, scene);
    setup = fw::make_setup<float>(scene, settings, fw::Strategy::distributed, 2, 2);
  }
};

bool holds_like_full(const render::Database<float>& db, const render::Database<float>& full, std::int32_t sub) {
  const accel::CellTable& c = db.grid.cells;
  const accel::CellTable& f = full.grid.cells;
  for (std::int32_t lin : f.cells_of_subregion(sub)) {
    if (c.cell_end(lin) - c.cell_begin(lin) != f.cell_end(lin) - f.cell_begin(lin)) return false;
    if (!std::equal(f.cell_begin(lin), f.cell_end(lin), c.cell_begin(lin))) return false;
    for (const std::uint32_t* it = f.cell_begin(lin); it != f.cell_end(lin); ++it) {
      const std::uint32_t p = *it;
      if (p < full.sphere_end && !same_bytes(db.spheres[p], full.spheres[p])) return false;
      if (db.material[p] != full.material[p]) return false;
    }
  }
  return true;
}

// The whole cell table of a worker holding `held` beside its own: those sub-regions'
// cells as in the full grid, every other cell as in its own restricted database.
bool table_is(const render::Database<float>& db, const render::Database<float>& own,
              const render::Database<float>& full, const std::vector<std::int32_t>& held) {
  const accel::CellTable& c = db.grid.cells;
  const std::int32_t n = own.grid.cells.cell_count();
  if (c.offsets.size() != static_cast<std::size_t>(n) + 1 || c.offsets[0] != 0 ||
      c.offsets.back() != c.items.size())
    return false;
  std::vector<char> from_full(static_cast<std::size_t>(n), 0);
  for (std::int32_t s : held)
    for (std::int32_t lin : full.grid.cells.cells_of_subregion(s)) from_full[static_cast<std::size_t>(lin)] = 1;
  for (std::int32_t lin = 0; lin < n; ++lin) {
    const accel::CellTable& e = from_full[static_cast<std::size_t>(lin)] ? full.grid.cells : own.grid.cells;
    if (c.cell_end(lin) - c.cell_begin(lin) != e.cell_end(lin) - e.cell_begin(lin)) return false;
    if (!std::equal(e.cell_begin(lin), e.cell_end(lin), c.cell_begin(lin))) return false;
  }
  return true;
}

}  // namespace

BOOST_FIXTURE_TEST_CASE(cell_table_after_installs_and_evictions, Fixture) {
  const render::Database<float>& full = *setup.full;
  const accel::RegionMap& map = *setup.regions;
  // Two non-empty sub-regions of worker 0 that worker 1 does not hold: runs of own cells
  // before, between and after the held ones.
  std::vector<std::int32_t> subs;
  for (std::int32_t s : map.subregions_of(0))
    if (!map.owns(1, s) && !full.grid.cells.primitives_of_subregion(s).empty() && subs.size() < 2)
      subs.push_back(s);
  BOOST_REQUIRE(subs.size() == 2u);
  const render::Database<float>& own = setup.slices[1];
  std::vector<char> mine(own.prim_count, 0);
  for (std::uint32_t p : map.primitives_of(1)) mine[p] = 1;
  for (std::uint32_t g : own.globals) mine[g] = 1;
  fw::lbu::BorrowCache<float> cache(fw::restrict_database(full, map, 1, setup.slice_images), mine,
                                    full.grid.cells.subregion_count());
  for (std::size_t k = 0; k < subs.size(); ++k) {
    const std::vector<std::uint8_t> bytes = fw::lbu::serialise_subregion(setup.slices[0], subs[k]);
    void* mem = std::malloc(bytes.size());
    std::memcpy(mem, bytes.data(), bytes.size());
    cache.install(mem, bytes.size(), k + 1, "w1");
  }
  BOOST_TEST(cache.commit() == static_cast<std::size_t>(own.grid.cells.cell_count()));
  BOOST_TEST(table_is(cache.db, own, full, subs));
  std::free(cache.evict(subs[0]));
  cache.commit();
  BOOST_TEST(table_is(cache.db, own, full, {subs[1]}));
  std::free(cache.evict(subs[1]));
  cache.commit();
  BOOST_TEST(table_is(cache.db, own, full, {}));
  BOOST_TEST((cache.db.grid.cells.offsets == own.grid.cells.offsets));
  BOOST_TEST((cache.db.grid.cells.items == own.grid.cells.items));
}

BOOST_FIXTURE_TEST_CASE(borrowed_subregion_is_the_native_one, Fixture) {
  const render::Database<float>& full = *setup.full;
  const accel::RegionMap& map = *setup.regions;
  // A non-empty sub-region of worker 0 that worker 1 does not hold.
  std::int32_t sub = -1;
  for (std::int32_t s : map.subregions_of(0))
    if (!map.owns(1, s) && !full.grid.cells.primitives_of_subregion(s).empty()) {
      sub = s;
      break;
    }
  BOOST_REQUIRE(sub >= 0);
  const std::vector<std::uint8_t> bytes = fw::lbu::serialise_subregion(setup.slices[0], sub);
  BOOST_TEST(bytes.size() > sizeof(fw::lbu::BlockHead));
  const render::Database<float>& own = setup.slices[1];
  BOOST_TEST(!holds_like_full(own, full, sub));  // worker 1 has neither cells nor primitives
  // Nor can it give what it does not hold: its lists of that sub-region are poison.
  BOOST_CHECK_THROW(fw::lbu::serialise_subregion(own, sub), std::logic_error);
  std::vector<char> mine(own.prim_count, 0);
  for (std::uint32_t p : map.primitives_of(1)) mine[p] = 1;
  for (std::uint32_t g : own.globals) mine[g] = 1;
  fw::lbu::BorrowCache<float> cache(fw::restrict_database(full, map, 1, setup.slice_images), mine,
                                    full.grid.cells.subregion_count());
  void* mem = std::malloc(bytes.size());
  std::memcpy(mem, bytes.data(), bytes.size());
  cache.install(mem, bytes.size(), 1, "w1");
  cache.commit();
  BOOST_TEST(cache.held(sub));
  BOOST_TEST(cache.bytes() == bytes.size());
  BOOST_TEST(holds_like_full(cache.db, full, sub));
  // Worker 1's own cells are untouched.
  for (std::int32_t s : map.subregions_of(1))
    for (std::int32_t lin : full.grid.cells.cells_of_subregion(s))
      BOOST_TEST((std::equal(own.grid.cells.cell_begin(lin), own.grid.cells.cell_end(lin),
                             cache.db.grid.cells.cell_begin(lin))));
  // A held block cannot be installed twice; a truncated one is refused.
  void* again = std::malloc(bytes.size());
  std::memcpy(again, bytes.data(), bytes.size());
  BOOST_CHECK_THROW(cache.install(again, bytes.size(), 2, "w1"), runtime::RuntimeError);
  std::free(again);
  // Evicting: no queued work in it, so it is the victim; cells and primitives go away.
  std::vector<int> refs(static_cast<std::size_t>(full.grid.cells.subregion_count()), 0);
  refs[static_cast<std::size_t>(sub)] = 1;
  BOOST_TEST(cache.victim(refs, {}) == -1);  // work still queued in it
  refs[static_cast<std::size_t>(sub)] = 0;
  BOOST_TEST(cache.victim(refs, {sub}) == -1);  // being offered again
  BOOST_TEST(cache.victim(refs, {}) == sub);
  std::free(cache.evict(sub));
  cache.commit();
  BOOST_TEST(!cache.held(sub));
  BOOST_TEST(cache.bytes() == 0u);
  BOOST_TEST(!holds_like_full(cache.db, full, sub));
  for (std::uint32_t p : full.grid.cells.primitives_of_subregion(sub))
    if (!mine[p] && p < full.sphere_end) BOOST_TEST(std::isnan(cache.db.spheres[p].radius));  // poisoned again
  // Truncated bytes are refused.
  void* cut = std::malloc(bytes.size() - 3);
  std::memcpy(cut, bytes.data(), bytes.size() - 3);
  BOOST_CHECK_THROW(cache.install(cut, bytes.size() - 3, 3, "w1"), runtime::RuntimeError);
  std::free(cut);
}

BOOST_AUTO_TEST_CASE(load_and_command_words) {
  const std::uint32_t w = fw::load::distributed(true, 123456, 13, true);
  BOOST_TEST(fw::load::complete(w));
  BOOST_TEST(fw::load::queued(w) == 123456u);
  BOOST_TEST(fw::load::lbu_done(w) == 5u);  // mod 8
  BOOST_TEST(fw::load::empty_give(w));
  const std::uint32_t v = fw::load::distributed(false, std::uint64_t{1} << 40, 0, false);
  BOOST_TEST(!fw::load::complete(v));
  BOOST_TEST(fw::load::queued(v) == fw::load::max_load);  // saturates, never spills into the flags
  BOOST_TEST(fw::load::lbu_done(v) == 0u);
  BOOST_TEST(!fw::load::empty_give(v));
  const std::uint32_t g = fw::cmd::give(2, 64), t = fw::cmd::take(2, 37);
  BOOST_TEST(fw::cmd::op(g) == fw::cmd::send_work);
  BOOST_TEST(fw::cmd::link(g) == 2u);
  BOOST_TEST(fw::cmd::arg(g) == 64u);
  BOOST_TEST(fw::cmd::op(t) == fw::cmd::receive_work);
  BOOST_TEST(fw::cmd::arg(t) == 37u);
  BOOST_TEST(!fw::cmd::is_end(g));
}

BOOST_AUTO_TEST_CASE(pairing_rule) {
  fw::MasterSpec m;
  m.lbu_disparity = 4;
  m.lbu_min_load = 8;
  BOOST_TEST(fw::lbu_unbalanced(m, 9, 0));
  BOOST_TEST(!fw::lbu_unbalanced(m, 8, 0));   // not above min_load
  BOOST_TEST(fw::lbu_unbalanced(m, 40, 10));
  BOOST_TEST(!fw::lbu_unbalanced(m, 39, 10));  // ratio below 4
  m.lbu_disparity = 1e9;
  BOOST_TEST(!fw::lbu_unbalanced(m, 1000000, 0));  // a threshold that never triggers
}

namespace {
// The master's side of the control bus, scripted: loads set by the test, commands recorded.
struct ScriptedBus : fw::ControlBus {
  std::vector<std::uint32_t> loads;
  std::vector<std::vector<std::uint32_t>> commands;
  explicit ScriptedBus(int n) : loads(static_cast<std::size_t>(n), 0), commands(static_cast<std::size_t>(n)) {}
  int workers() const override { return static_cast<int>(loads.size()); }
  std::uint32_t read_load(runtime::Context&, int w) override { return loads[static_cast<std::size_t>(w)]; }
  void write_command(runtime::Context&, int w, std::uint32_t word) override {
    commands[static_cast<std::size_t>(w)].push_back(word);
  }
};

// The LBU master on a native machine with `workers` scripted workers on crossbar ports 10,
// 11, ...: its C004 bytes go to a recorder on its link 0.
struct MasterBench {
  runtime::NativeMachine m;
  runtime::Processor& master = m.add_processor("master");
  runtime::Processor& xb = m.add_processor("xb");
  std::vector<std::array<std::uint8_t, 3>> c004;
  ScriptedBus bus;
  fw::MasterSpec spec;
  fw::MasterStats stats;
  explicit MasterBench(int workers) : bus(workers) {
    m.connect(master, 0, xb, 0);
    xb.spawn(runtime::Priority::high, "rec", [this](runtime::Context& ctx) {
      for (;;) {
        std::array<std::uint8_t, 3> b;
        ctx.in(ctx.link_in(0), b.data(), 3);
        c004.push_back(b);
      }
    });
    spec.bus = &bus;
    spec.lbu_config = &master.link_out(0);
    for (int w = 0; w < workers; ++w) spec.lbu_port.push_back(10 + w);
    spec.lbu_link = 2;
    spec.lbu_disparity = 4;
    spec.lbu_min_load = 8;
    spec.lbu_max_transfer_rays = 64;
  }
};
}  // namespace

// Pairing on a native machine: the master's C004 bytes go to a recorder on its link 0.
BOOST_AUTO_TEST_CASE(master_pairs_disjointly_and_unpairs) {
  MasterBench b(6);
  runtime::Processor& master = b.master;
  std::vector<std::array<std::uint8_t, 3>>& c004 = b.c004;
  ScriptedBus& bus = b.bus;
  const fw::MasterSpec& spec = b.spec;
  fw::MasterStats& stats = b.stats;
  runtime::NativeMachine& m = b.m;
  using fw::load::distributed;
  std::vector<std::vector<std::array<std::uint8_t, 3>>> seen;
  master.spawn(runtime::Priority::high, "lbu", [&](runtime::Context& ctx) {
    fw::LbuMasterState st(6);
    auto sweep = [&](std::vector<std::uint32_t> l) {
      bus.loads = l;
      c004.clear();
      fw::lbu_sweep(ctx, spec, l, st, &stats);
      ctx.wait_until(ctx.timer() + 10);  // let the recorder take the bytes
      seen.push_back(c004);
    };
    // 100 & 0 pair, 50 & 2 pair, 30 vs 9 is below the disparity.
    sweep({distributed(false, 100), distributed(false, 0), distributed(false, 50), distributed(false, 2),
           distributed(false, 9), distributed(false, 30)});
    // Transfers not finished: nothing changes.
    sweep({distributed(false, 100), distributed(false, 0), distributed(false, 50), distributed(false, 2),
           distributed(false, 9), distributed(false, 30)});
    // Both finished: 40 vs 30 is balanced -> apart; 20 vs 2 still not -> again.  Then the
    // free 40 pairs with the free 9.
    sweep({distributed(false, 40, 1), distributed(false, 30, 1), distributed(false, 20, 1), distributed(false, 2, 1),
           distributed(false, 9), distributed(false, 30)});
    // 2's give moved nothing: apart, and 2 rests though still loaded.
    sweep({distributed(false, 40, 1), distributed(false, 30, 1), distributed(false, 20, 2, true),
           distributed(false, 2, 2), distributed(false, 9), distributed(false, 0)});
  });
  m.run();
  BOOST_REQUIRE_EQUAL(seen.size(), 4u);
  using B = std::array<std::uint8_t, 3>;
  BOOST_TEST((seen[0] == std::vector<B>{B{1, 10, 11}, B{1, 12, 13}}));
  BOOST_TEST(seen[1].empty());
  BOOST_TEST((seen[2] == std::vector<B>{B{6, 10, 11}, B{1, 10, 14}}));
  // Sweep 4: 2 apart (futile); 0 is still busy with 4; free: 1 (30), 5 (0), 3 (2); 2 rests.
  BOOST_TEST((seen[3] == std::vector<B>{B{6, 12, 13}, B{1, 11, 15}}));
  BOOST_TEST(stats.lbu_pairings == 4u);
  BOOST_TEST(stats.lbu_disconnects == 2u);
  BOOST_TEST(stats.lbu_max_pairs == 2u);
  // Commands: take to the under one, give (half the difference, at most 64) to the over one.
  BOOST_TEST((bus.commands[1][0] == fw::cmd::take(2, 0)));
  BOOST_TEST((bus.commands[0][0] == fw::cmd::give(2, 50)));
  BOOST_TEST((bus.commands[3][0] == fw::cmd::take(2, 2)));
  BOOST_TEST((bus.commands[2][0] == fw::cmd::give(2, 24)));
  BOOST_TEST((bus.commands[2][1] == fw::cmd::give(2, 9)));   // again: (20 - 2) / 2
  BOOST_TEST((bus.commands[0][1] == fw::cmd::give(2, 15)));  // with 4: (40 - 9) / 2
  BOOST_TEST(bus.commands[2].size() == 2u);                  // resting: not paired in sweep 4
  BOOST_TEST((bus.commands[1].back() == fw::cmd::give(2, 15)));  // 1 (30) gives to 5 (0)
}

// lbu.pairing=nearest: the overloaded worker is paired with the nearest free worker the
// disparity allows (ties: the less loaded), not with the least loaded one.  2x4 mesh,
// worker 0 at 100: extremes pairs it with worker 7 (load 0, four hops away), nearest
// with worker 1 (load 5, one hop; worker 4, load 6, is one hop too).
BOOST_AUTO_TEST_CASE(nearest_pairing_takes_the_nearest_partner) {
  for (const fw::LbuPairing pairing : {fw::LbuPairing::extremes, fw::LbuPairing::nearest}) {
    MasterBench b(8);
    b.spec.lbu_pairing = pairing;
    b.spec.grid = accel::ProcessorGrid{2, 4, false};
    using fw::load::distributed;
    b.master.spawn(runtime::Priority::high, "lbu", [&](runtime::Context& ctx) {
      fw::LbuMasterState st(8);
      b.bus.loads = {distributed(false, 100), distributed(false, 5), distributed(false, 6), distributed(false, 6),
                     distributed(false, 6),   distributed(false, 6), distributed(false, 6), distributed(false, 0)};
      fw::lbu_sweep(ctx, b.spec, b.bus.loads, st, &b.stats);
      ctx.wait_until(ctx.timer() + 10);
    });
    b.m.run();
    using B = std::array<std::uint8_t, 3>;
    BOOST_TEST_CONTEXT(fw::to_string(pairing)) {
      BOOST_TEST((b.c004 == std::vector<B>{pairing == fw::LbuPairing::nearest ? B{1, 10, 11} : B{1, 10, 17}}));
      BOOST_TEST(b.stats.lbu_pairings == 1u);  // nobody else is over lbu.min_load
    }
  }
}
