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
#include <stdexcept>
#include <string>
#include <vector>

#include "firmware/poison.h"
#include "firmware/protocol.h"
#include "render/database.h"
#include "runtime/runtime.h"

namespace transray::fw::lbu {

// frames: network = switched (ray_switch.h), the network frames for the partner.
enum class Msg : std::uint32_t { offer = 1, need = 2, block = 3, rays = 4, eyes = 5, frames = 6 };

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
  for (std::int32_t lin : ct.cells_of_subregion(sub)) {
    if (ct.cell_begin(lin) == ct.cell_end(lin)) continue;
    cells.push_back(lin);
    for (const std::uint32_t* it = ct.cell_begin(lin); it != ct.cell_end(lin); ++it) {
      // Another worker's sub-region: its lists are poison here (firmware/setup.h).
      if (*it == poison_item) throw std::logic_error("serialise_subregion: sub-region not held");
      prims.push_back(*it);
    }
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
// A working copy of the worker's restricted database (a second restrict_database: same
// layout, so a block's primitives go into their global slots and its cell lists into
// their places in the grid's lists); eviction puts the poison back on the block's cell
// lists and on primitives no other held block and not the worker's own region needs.
// The raw block bytes live in the worker's modelled external memory (Context::allocate),
// so the cache is bounded by that memory.
template <class R>
class BorrowCache {
 public:
  BorrowCache(render::Database<R> working, std::vector<char> own_prims, std::int32_t subregions)
      : db(std::move(working)), own_prim_(std::move(own_prims)), hold_(db.prim_count, 0),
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
  // Rays may enter it after commit().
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
    accel::CellTable& ct = db.grid.cells;
    std::vector<std::int32_t> mine = ct.cells_of_subregion(h.sub);
    std::sort(mine.begin(), mine.end());
    std::vector<std::uint32_t> items;
    for (const CellHead& c : cells) {
      if (!std::binary_search(mine.begin(), mine.end(), c.linear))
        throw runtime::RuntimeError(who + ": LBU block cell outside its sub-region");
      const std::size_t lin = static_cast<std::size_t>(c.linear);
      if (c.count != ct.offsets[lin + 1] - ct.offsets[lin])
        throw runtime::RuntimeError(who + ": LBU block cell list is not the grid's length");
      items.resize(c.count);
      take(items.data(), 4 * static_cast<std::size_t>(c.count));
      for (std::uint32_t q : items)
        if (!std::binary_search(b.prims.begin(), b.prims.end(), q))
          throw runtime::RuntimeError(who + ": LBU block cell lists a primitive it does not carry");
      std::copy(items.begin(), items.end(), ct.items.begin() + ct.offsets[lin]);
      b.cells.push_back(c.linear);
    }
    if (at != n) throw runtime::RuntimeError(who + ": LBU block has trailing bytes");
    const int id = slot_for_block();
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
    accel::CellTable& ct = db.grid.cells;
    for (std::int32_t lin : b.cells)
      std::fill(ct.items.begin() + ct.offsets[static_cast<std::size_t>(lin)],
                ct.items.begin() + ct.offsets[static_cast<std::size_t>(lin) + 1], poison_item);
    block_of_[static_cast<std::size_t>(sub)] = -1;
    bytes_ -= b.bytes;
    void* mem = b.mem;
    b = Block{};
    dirty_ = true;
    return mem;
  }

  // Ends a take: installs and evictions since the last commit are in force (install and
  // evict wrote them in place).  Returns the cells the modelled firmware rewrites: it
  // rebuilds its whole cell index after any change (0 when nothing changed).
  std::size_t commit() {
    if (!dirty_) return 0;
    dirty_ = false;
    return static_cast<std::size_t>(db.grid.cells.cell_count());
  }

 private:
  struct Block {
    std::int32_t sub = -1;
    void* mem = nullptr;
    std::size_t bytes = 0;
    std::uint64_t last_use = 0;
    std::vector<std::uint32_t> prims;
    std::vector<std::int32_t> cells;  // those with a list
  };
  int slot_for_block() {
    for (std::size_t i = 0; i < blocks_.size(); ++i)
      if (!blocks_[i].mem) return static_cast<int>(i);
    blocks_.emplace_back();
    return static_cast<int>(blocks_.size() - 1);
  }
  std::vector<char> own_prim_;
  std::vector<std::uint32_t> hold_;
  std::vector<int> block_of_;
  std::vector<Block> blocks_;
  std::uint64_t bytes_ = 0;
  bool dirty_ = false;
};

}  // namespace transray::fw::lbu
