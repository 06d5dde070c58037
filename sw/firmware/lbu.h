#pragma once
// The load-balancing unit's worker side (docs/machine.md "Dynamic load balancing"): what
// travels on a worker's LBU link while the master has it joined to a partner through the
// crossbar, the byte form of a sub-region's restricted database, and the taker's cache
// of borrowed sub-regions.
//
// One transfer, giver G to taker T (both commanded by the master, link already joined):
//   G -> T  offer   the sub-regions of the work G gives, with each block's byte size
//   T -> G  need    per offered sub-region: 0 held already, 1 send it, 2 refused (memory)
//   G -> T  block   one per "send it": the sub-region's primitives and cell lists
//   G -> T  rays    the queued rays given (RayBody: message, owner, credit)
//   G -> T  eyes    the eye rays given, not yet launched (slot, sample, owner)
// Work of a refused sub-region stays with G.  Every message is a Header then `bytes`
// bytes of body (two link outputs; no body output when bytes == 0), so each side knows
// every size before it inputs.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "firmware/poison.h"
#include "firmware/protocol.h"
#include "render/database.h"
#include "runtime/runtime.h"

namespace transray::fw::lbu {

enum class Msg : std::uint32_t { offer = 1, need = 2, block = 3, rays = 4, eyes = 5 };

struct Header {
  Msg type = Msg::offer;
  std::uint32_t count = 0;  // entries in the body
  std::uint32_t bytes = 0;  // body bytes that follow
  std::uint32_t pad = 0;
};
static_assert(sizeof(Header) == 16, "16-byte LBU header");

struct OfferEntry {
  std::int32_t sub = -1;
  std::uint32_t bytes = 0;  // the block's size
};
enum Need : std::uint8_t { need_held = 0, need_send = 1, need_refused = 2 };

// An eye ray not launched yet: the taker launches it for its slot's owner.
struct EyeItem {
  std::uint32_t slot = 0, sample = 0;
  std::uint16_t owner = 0;
  std::uint16_t pad = 0;
};

// ---- a sub-region's database as bytes ----------------------------------------------------
// BlockHead, then `prims` x (PrimHead + the primitive's bytes: Sphere, Triangle,
// Triangle + PatchNormals, or Cone by its index range), then `cells` x CellHead, then
// `items` x u32 primitive indices (the cells' lists, in CellHead order).  Only the
// sub-region's non-empty cells are sent; primitive numbers are global.
struct BlockHead {
  std::int32_t sub = -1;
  std::uint32_t prims = 0, cells = 0, items = 0;
};
struct PrimHead {
  std::uint32_t index = 0, material = 0;
};
struct CellHead {
  std::int32_t linear = 0;
  std::uint32_t count = 0;
};

template <class R>
std::size_t prim_bytes(const render::Database<R>& db, std::uint32_t p) {
  if (p < db.sphere_end) return sizeof(rt::Sphere<R>);
  if (p < db.flat_end) return sizeof(rt::Triangle<R>);
  if (p < db.triangle_end) return sizeof(rt::Triangle<R>) + sizeof(render::PatchNormals<R>);
  return sizeof(rt::Cone<R>);
}

// Linear indices of the cells of sub-region `sub`, z-major as CellTable::linear.
inline std::vector<std::int32_t> cells_of(const accel::CellTable& ct, std::int32_t sub) {
  const std::array<std::int32_t, 3> sc = ct.subregion_coords(sub);
  std::vector<std::int32_t> out;
  for (std::int32_t z = sc[2] * ct.block[2]; z < (sc[2] + 1) * ct.block[2]; ++z)
    for (std::int32_t y = sc[1] * ct.block[1]; y < (sc[1] + 1) * ct.block[1]; ++y)
      for (std::int32_t x = sc[0] * ct.block[0]; x < (sc[0] + 1) * ct.block[0]; ++x)
        out.push_back(ct.linear(x, y, z));
  return out;
}

namespace detail {
inline void put(std::vector<std::uint8_t>& b, const void* p, std::size_t n) {
  const auto* c = static_cast<const std::uint8_t*>(p);
  b.insert(b.end(), c, c + n);
}
}  // namespace detail

// The giver's bytes for one of its own sub-regions (from its restricted database, which
// holds the sub-region's primitives and cell lists exactly as the native grid has them).
template <class R>
std::vector<std::uint8_t> serialise_subregion(const render::Database<R>& db, std::int32_t sub) {
  const accel::CellTable& ct = db.grid.cells;
  std::vector<std::int32_t> cells;
  std::vector<std::uint32_t> prims;
  std::uint32_t items = 0;
  for (std::int32_t lin : cells_of(ct, sub)) {
    if (ct.cell_begin(lin) == ct.cell_end(lin)) continue;
    cells.push_back(lin);
    for (const std::uint32_t* it = ct.cell_begin(lin); it != ct.cell_end(lin); ++it) prims.push_back(*it);
    items += static_cast<std::uint32_t>(ct.cell_end(lin) - ct.cell_begin(lin));
  }
  std::sort(prims.begin(), prims.end());
  prims.erase(std::unique(prims.begin(), prims.end()), prims.end());
  std::vector<std::uint8_t> b;
  const BlockHead h{sub, static_cast<std::uint32_t>(prims.size()), static_cast<std::uint32_t>(cells.size()), items};
  detail::put(b, &h, sizeof h);
  for (std::uint32_t p : prims) {
    const PrimHead ph{p, db.material[p]};
    detail::put(b, &ph, sizeof ph);
    if (p < db.sphere_end) {
      detail::put(b, &db.spheres[p], sizeof(rt::Sphere<R>));
    } else if (p < db.triangle_end) {
      detail::put(b, &db.triangles[p - db.sphere_end], sizeof(rt::Triangle<R>));
      if (p >= db.flat_end) detail::put(b, &db.patch_normals[p - db.flat_end], sizeof(render::PatchNormals<R>));
    } else {
      detail::put(b, &db.cones[p - db.triangle_end], sizeof(rt::Cone<R>));
    }
  }
  for (std::int32_t lin : cells) {
    const CellHead c{lin, static_cast<std::uint32_t>(ct.cell_end(lin) - ct.cell_begin(lin))};
    detail::put(b, &c, sizeof c);
  }
  for (std::int32_t lin : cells) detail::put(b, ct.cell_begin(lin), 4 * static_cast<std::size_t>(ct.cell_end(lin) - ct.cell_begin(lin)));
  return b;
}

// ---- the taker's borrowed sub-regions ------------------------------------------------------
// A working copy of the worker's restricted database into which received blocks are
// installed (primitives written into their global slots, cell lists into the cell
// index); eviction puts the poison back on primitives no other held block and not the
// worker's own region needs.  The raw block bytes live in the worker's modelled external
// memory (Context::allocate), so the cache is bounded by that memory.
template <class R>
class BorrowCache {
 public:
  BorrowCache(const render::Database<R>& own, std::vector<char> own_prims, std::int32_t subregions)
      : db(own), own_(&own), own_prim_(std::move(own_prims)), hold_(own.prim_count, 0),
        cell_block_(static_cast<std::size_t>(own.grid.cells.cell_count()), -1),
        cell_entry_(static_cast<std::size_t>(own.grid.cells.cell_count()), 0),
        block_of_(static_cast<std::size_t>(subregions), -1) {}

  render::Database<R> db;  // what the kernel runs on once anything is borrowed

  bool held(std::int32_t sub) const { return block_of_[static_cast<std::size_t>(sub)] >= 0; }
  std::size_t blocks() const {
    std::size_t n = 0;
    for (const Block& b : blocks_) n += b.mem != nullptr;
    return n;
  }
  std::uint64_t bytes() const { return bytes_; }
  void touch(std::int32_t sub, std::uint64_t now) {
    const int b = block_of_[static_cast<std::size_t>(sub)];
    if (b >= 0) blocks_[static_cast<std::size_t>(b)].last_use = now;
  }

  // Least recently used held block not in `keep` whose sub-region no queued work uses
  // (refs[sub] == 0); -1 if none.
  std::int32_t victim(const std::vector<int>& refs, const std::vector<std::int32_t>& keep) const {
    std::int32_t best = -1;
    std::uint64_t t = std::numeric_limits<std::uint64_t>::max();
    for (const Block& b : blocks_) {
      if (!b.mem || refs[static_cast<std::size_t>(b.sub)] != 0) continue;
      if (std::find(keep.begin(), keep.end(), b.sub) != keep.end()) continue;
      if (b.last_use < t) t = b.last_use, best = b.sub;
    }
    return best;
  }

  // Parses the block in `mem` (allocated by the caller with ctx.allocate, `n` bytes; the
  // cache owns it from here) and installs it.  Throws RuntimeError on malformed bytes.
  // The cell index is rebuilt by commit().
  void install(void* mem, std::size_t n, std::uint64_t now, const std::string& who) {
    const auto* p = static_cast<const std::uint8_t*>(mem);
    std::size_t at = 0;
    auto take = [&](void* dst, std::size_t k) {
      if (at + k > n) throw runtime::RuntimeError(who + ": LBU block truncated");
      std::memcpy(dst, p + at, k);
      at += k;
    };
    BlockHead h;
    take(&h, sizeof h);
    if (h.sub < 0 || static_cast<std::size_t>(h.sub) >= block_of_.size() || held(h.sub))
      throw runtime::RuntimeError(who + ": LBU block for a bad or held sub-region " + std::to_string(h.sub));
    Block b;
    b.sub = h.sub;
    b.mem = mem;
    b.bytes = n;
    b.last_use = now;
    for (std::uint32_t i = 0; i < h.prims; ++i) {
      PrimHead ph;
      take(&ph, sizeof ph);
      const std::uint32_t q = ph.index;
      if (q >= db.prim_count || ph.material >= db.materials.size())
        throw runtime::RuntimeError(who + ": LBU block names primitive " + std::to_string(q));
      if (q < db.sphere_end) {
        take(&db.spheres[q], sizeof(rt::Sphere<R>));
      } else if (q < db.triangle_end) {
        take(&db.triangles[q - db.sphere_end], sizeof(rt::Triangle<R>));
        if (q >= db.flat_end) take(&db.patch_normals[q - db.flat_end], sizeof(render::PatchNormals<R>));
      } else {
        take(&db.cones[q - db.triangle_end], sizeof(rt::Cone<R>));
      }
      db.material[q] = ph.material;
      ++hold_[q];
      if (!b.prims.empty() && q <= b.prims.back())
        throw runtime::RuntimeError(who + ": LBU block primitives not ascending");
      b.prims.push_back(q);
    }
    std::vector<CellHead> cells(h.cells);
    for (auto& c : cells) take(&c, sizeof c);
    std::vector<std::int32_t> mine = cells_of(db.grid.cells, h.sub);
    std::sort(mine.begin(), mine.end());
    b.offsets.push_back(0);
    for (const CellHead& c : cells) {
      if (!std::binary_search(mine.begin(), mine.end(), c.linear))
        throw runtime::RuntimeError(who + ": LBU block cell outside its sub-region");
      const std::size_t first = b.items.size();
      b.items.resize(first + c.count);
      take(b.items.data() + first, 4 * static_cast<std::size_t>(c.count));
      for (std::size_t k = first; k < b.items.size(); ++k)
        if (!std::binary_search(b.prims.begin(), b.prims.end(), b.items[k]))
          throw runtime::RuntimeError(who + ": LBU block cell lists a primitive it does not carry");
      b.cells.push_back(c.linear);
      b.offsets.push_back(static_cast<std::uint32_t>(b.items.size()));
    }
    if (at != n) throw runtime::RuntimeError(who + ": LBU block has trailing bytes");
    const int id = slot_for_block();
    for (std::size_t k = 0; k < b.cells.size(); ++k) {
      cell_block_[static_cast<std::size_t>(b.cells[k])] = id;
      cell_entry_[static_cast<std::size_t>(b.cells[k])] = static_cast<std::uint32_t>(k);
    }
    block_of_[static_cast<std::size_t>(b.sub)] = id;
    bytes_ += n;
    blocks_[static_cast<std::size_t>(id)] = std::move(b);
    dirty_ = true;
  }

  // Removes a held block; returns its memory for the caller to deallocate.
  void* evict(std::int32_t sub) {
    const int id = block_of_[static_cast<std::size_t>(sub)];
    Block& b = blocks_[static_cast<std::size_t>(id)];
    for (std::uint32_t q : b.prims)
      if (--hold_[q] == 0 && !own_prim_[q]) poison_primitive(db, q);
    for (std::int32_t lin : b.cells) cell_block_[static_cast<std::size_t>(lin)] = -1;
    block_of_[static_cast<std::size_t>(sub)] = -1;
    bytes_ -= b.bytes;
    void* mem = b.mem;
    b = Block{};
    dirty_ = true;
    return mem;
  }

  // Rebuilds the cell index (own cells from the restricted database, held cells from
  // their blocks) after installs and evictions.  Returns the cells written.
  std::size_t commit() {
    if (!dirty_) return 0;
    dirty_ = false;
    const accel::CellTable& oc = own_->grid.cells;
    accel::CellTable& c = db.grid.cells;
    const std::int32_t n = oc.cell_count();
    c.items.clear();
    c.offsets.resize(static_cast<std::size_t>(n) + 1);
    c.offsets[0] = 0;
    // Runs of own cells are copied whole and their offsets shifted by one constant (a
    // cell at a time cost a vector insert per cell, for every cell of the grid, on every
    // take); the held cells, found from the blocks (a few, sorted here), come from their
    // blocks.  The same table either way.
    held_.clear();
    for (std::size_t b = 0; b < blocks_.size(); ++b)
      if (blocks_[b].mem)
        for (std::size_t k = 0; k < blocks_[b].cells.size(); ++k)
          held_.push_back({blocks_[b].cells[k]});
    std::sort(held_.begin(), held_.end(), [](const HeldCell& a, const HeldCell& b) { return a.lin < b.lin; });
    const std::uint32_t* oo = oc.offsets.data();
    auto own_run = [&](std::int32_t from, std::int32_t to) {  // cells [from, to) from the own table
      if (from >= to) return;
      const std::uint32_t delta = static_cast<std::uint32_t>(c.items.size()) - oo[from];  // mod 2^32
      c.items.insert(c.items.end(), oc.items.data() + oo[from], oc.items.data() + oo[to]);
      std::uint32_t* no = c.offsets.data();
      for (std::int32_t k = from; k < to; ++k) no[k + 1] = oo[k + 1] + delta;
    };
    std::int32_t lin = 0;
    for (const HeldCell& h : held_) {
      const std::size_t l = static_cast<std::size_t>(h.lin);
      // listed twice, or not in force: the index says what the cell holds
      if (h.lin < lin || cell_block_[l] < 0) continue;
      own_run(lin, h.lin);
      const Block& blk = blocks_[static_cast<std::size_t>(cell_block_[l])];
      const std::uint32_t e = cell_entry_[l];
      c.items.insert(c.items.end(), blk.items.begin() + blk.offsets[e], blk.items.begin() + blk.offsets[e + 1]);
      c.offsets[static_cast<std::size_t>(h.lin) + 1] = static_cast<std::uint32_t>(c.items.size());
      lin = h.lin + 1;
    }
    own_run(lin, n);
    return static_cast<std::size_t>(n);
  }

 private:
  struct Block {
    std::int32_t sub = -1;
    void* mem = nullptr;
    std::size_t bytes = 0;
    std::uint64_t last_use = 0;
    std::vector<std::uint32_t> prims;
    std::vector<std::int32_t> cells;
    std::vector<std::uint32_t> offsets, items;
  };
  int slot_for_block() {
    for (std::size_t i = 0; i < blocks_.size(); ++i)
      if (!blocks_[i].mem) return static_cast<int>(i);
    blocks_.emplace_back();
    return static_cast<int>(blocks_.size() - 1);
  }
  struct HeldCell {
    std::int32_t lin;
  };
  std::vector<HeldCell> held_;  // commit()'s list of held cells (storage reused)
  const render::Database<R>* own_;
  std::vector<char> own_prim_;
  std::vector<std::uint32_t> hold_;
  std::vector<int> cell_block_;
  std::vector<std::uint32_t> cell_entry_;
  std::vector<int> block_of_;
  std::vector<Block> blocks_;
  std::uint64_t bytes_ = 0;
  bool dirty_ = false;
};

}  // namespace transray::fw::lbu
