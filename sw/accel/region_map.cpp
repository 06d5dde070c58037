#include "accel/region_map.h"

#include <algorithm>
#include <cstdlib>
#include <functional>
#include <iterator>
#include <tuple>
#include <stdexcept>
#include <string>

namespace transray::accel {

int32_t ProcessorGrid::distance(int32_t p, int32_t q) const {
  const int32_t dr = std::abs(row(p) - row(q)), dc = std::abs(col(p) - col(q));
  if (!torus) return dr + dc;
  return std::min(dr, rows - dr) + std::min(dc, cols - dc);
}

namespace {

std::vector<uint32_t> merge_sorted(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b) {
  std::vector<uint32_t> out;
  out.reserve(a.size() + b.size());
  std::set_union(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
  return out;
}

// Mirrors x into [0, n): 0 1 .. n-1 n-1 .. 1 0 0 1 ..
int32_t fold(int32_t x, int32_t n) {
  const int32_t m = x % (2 * n);
  return m < n ? m : 2 * n - 1 - m;
}

// The grid line (column or row, of `dim`) the allocation gives lattice key `key` of
// `keys`, when keys >= dim.
int32_t line_of_key(Allocation a, int32_t key, int32_t keys, int32_t dim) {
  switch (a) {
    case Allocation::wrapped: return key % dim;
    case Allocation::folded: return fold(key, dim);
    case Allocation::blocked: return static_cast<int32_t>(int64_t{key} * dim / keys);
  }
  return 0;
}

// The key grid line `line` holds when keys < dim (every line holds one, keys replicate).
int32_t key_of_line(Allocation a, int32_t line, int32_t keys, int32_t dim) {
  switch (a) {
    case Allocation::wrapped: return line % keys;
    case Allocation::folded: return fold(line, keys);
    case Allocation::blocked: return static_cast<int32_t>(int64_t{line} * keys / dim);
  }
  return 0;
}

// Grid lines along one dimension holding lattice key `key` of `keys`, ascending (the
// first is the key's home line).
std::vector<int32_t> lines_for(Allocation a, int32_t key, int32_t keys, int32_t dim) {
  std::vector<int32_t> out;
  if (keys >= dim) {
    out.push_back(line_of_key(a, key, keys, dim));
  } else {
    for (int32_t c = 0; c < dim; ++c)
      if (key_of_line(a, c, keys, dim) == key) out.push_back(c);  // replicas
  }
  return out;
}

struct Mapping {
  std::array<int32_t, 3> axes;  // columns, rows, added into the columns
  std::vector<int32_t> home;    // per unit
  std::vector<std::vector<int32_t>> owners;  // per unit, ascending
  int64_t max_held = 0, total_held = 0;
};

Mapping map_units(const std::array<int32_t, 3>& nu, const ProcessorGrid& t, Allocation alloc,
                  const std::array<int32_t, 3>& axes) {
  Mapping m;
  m.axes = axes;
  const int32_t A = axes[0], B = axes[1], C = axes[2];
  const int32_t keys_c = nu[A] + nu[C] - 1, keys_r = nu[B];
  const int32_t units = nu[0] * nu[1] * nu[2];
  m.home.resize(units);
  m.owners.resize(units);
  std::vector<int64_t> held(t.size(), 0);
  for (int32_t z = 0; z < nu[2]; ++z)
    for (int32_t y = 0; y < nu[1]; ++y)
      for (int32_t x = 0; x < nu[0]; ++x) {
        const int32_t u[3] = {x, y, z};
        const int32_t id = x + nu[0] * (y + nu[1] * z);
        const int32_t kc = u[A] + u[C], kr = u[B];
        const std::vector<int32_t> cs = lines_for(alloc, kc, keys_c, t.cols), rs = lines_for(alloc, kr, keys_r, t.rows);
        m.home[id] = t.id(rs[0], cs[0]);
        for (int32_t r : rs)
          for (int32_t c : cs) m.owners[id].push_back(t.id(r, c));
        std::sort(m.owners[id].begin(), m.owners[id].end());
        for (int32_t p : m.owners[id]) ++held[p];
        m.total_held += static_cast<int64_t>(m.owners[id].size());
      }
  m.max_held = *std::max_element(held.begin(), held.end());
  return m;
}

}  // namespace

RegionMap::RegionMap(const CellTable& cells, const ProcessorGrid& grid, const RegionOptions& options)
    : grid_(grid) {
  if (grid.rows < 1 || grid.cols < 1)
    throw std::invalid_argument("RegionMap: processor grid must be at least 1x1, got " + std::to_string(grid.rows) +
                                "x" + std::to_string(grid.cols));
  const int32_t procs = grid.size();
  const int32_t S = cells.subregion_count();
  std::array<int32_t, 3> blk;
  for (int a = 0; a < 3; ++a) {
    if (options.block[a] < 1)
      throw std::invalid_argument("RegionMap: block[" + std::to_string(a) + "] must be >= 1");
    blk[a] = std::min(options.block[a], cells.sub[a]);
    units_[a] = (cells.sub[a] + blk[a] - 1) / blk[a];
  }

  // Axis choice: the permutation whose mapping holds the fewest units on the
  // busiest processor, then the fewest replicas; ties keep the first in this list.
  static const std::array<std::array<int32_t, 3>, 6> perms{{{0, 1, 2}, {1, 0, 2}, {0, 2, 1},
                                                             {2, 0, 1}, {1, 2, 0}, {2, 1, 0}}};
  Mapping best = map_units(units_, grid, options.allocation, perms[0]);
  for (std::size_t i = 1; i < perms.size(); ++i) {
    Mapping m = map_units(units_, grid, options.allocation, perms[i]);
    if (m.max_held < best.max_held || (m.max_held == best.max_held && m.total_held < best.total_held))
      best = std::move(m);
  }
  axes_ = best.axes;

  auto unit_of_sub = [&](int32_t s) {
    const std::array<int32_t, 3> sc = cells.subregion_coords(s);
    return sc[0] / blk[0] + units_[0] * (sc[1] / blk[1] + units_[1] * (sc[2] / blk[2]));
  };
  home_.resize(S);
  for (int32_t s = 0; s < S; ++s) home_[s] = best.home[unit_of_sub(s)];

  std::vector<std::vector<uint32_t>> sub_prims(S);
  for (int32_t s = 0; s < S; ++s) sub_prims[s] = cells.primitives_of_subregion(s);
  auto unit_prims = [&](const std::array<int32_t, 3>& u) {
    std::vector<uint32_t> out;
    for (int32_t z = u[2] * blk[2]; z < std::min((u[2] + 1) * blk[2], cells.sub[2]); ++z)
      for (int32_t y = u[1] * blk[1]; y < std::min((u[1] + 1) * blk[1], cells.sub[1]); ++y)
        for (int32_t x = u[0] * blk[0]; x < std::min((u[0] + 1) * blk[0], cells.sub[0]); ++x)
          out = merge_sorted(out, sub_prims[cells.subregion_id(x, y, z)]);
    return out;
  };

  // Regions as boxes in unit coordinates, with their primitive lists.
  struct Box {
    std::array<int32_t, 3> lo, hi;
    std::vector<uint32_t> prims;
  };
  std::vector<Box> boxes;
  if (options.mode == RegionMode::uniform) {
    for (int32_t z = 0; z < units_[2]; ++z)
      for (int32_t y = 0; y < units_[1]; ++y)
        for (int32_t x = 0; x < units_[0]; ++x)
          boxes.push_back({{x, y, z}, {x + 1, y + 1, z + 1}, unit_prims({x, y, z})});
  } else {
    // Octree merging over the unit lattice: a cube of 2x2x2 children (clipped at the
    // edge) becomes one region when every child is a single region and their union
    // holds at most adaptive_max_primitives primitives.
    struct Node {
      bool single = false, empty = true;
      std::vector<uint32_t> prims;
    };
    const uint32_t limit = options.adaptive_max_primitives;
    std::function<Node(std::array<int32_t, 3>, int32_t)> build = [&](std::array<int32_t, 3> lo, int32_t size) {
      Node n;
      std::array<int32_t, 3> hi;
      for (int a = 0; a < 3; ++a) {
        hi[a] = std::min(lo[a] + size, units_[a]);
        if (lo[a] >= hi[a]) return n;
      }
      n.empty = false;
      if (size == 1) {
        n.single = true;
        n.prims = unit_prims(lo);
        return n;
      }
      const int32_t h = size / 2;
      std::vector<std::pair<std::array<int32_t, 3>, Node>> kids;
      bool all_single = true;
      for (int32_t dz = 0; dz < 2; ++dz)
        for (int32_t dy = 0; dy < 2; ++dy)
          for (int32_t dx = 0; dx < 2; ++dx) {
            const std::array<int32_t, 3> clo{lo[0] + dx * h, lo[1] + dy * h, lo[2] + dz * h};
            Node k = build(clo, h);
            if (k.empty) continue;
            all_single = all_single && k.single;
            kids.emplace_back(clo, std::move(k));
          }
      if (all_single) {
        std::vector<uint32_t> u;
        for (auto& k : kids) u = merge_sorted(u, k.second.prims);
        if (u.size() <= limit) {
          n.single = true;
          n.prims = std::move(u);
          return n;
        }
      }
      for (auto& k : kids)
        if (k.second.single) {
          std::array<int32_t, 3> khi;
          for (int a = 0; a < 3; ++a) khi[a] = std::min(k.first[a] + h, units_[a]);
          boxes.push_back({k.first, khi, std::move(k.second.prims)});
        }
      return n;  // not single: its children are already emitted
    };
    int32_t size = 1;
    while (size < std::max({units_[0], units_[1], units_[2]})) size *= 2;
    Node root = build({0, 0, 0}, size);
    if (root.single) boxes.push_back({{0, 0, 0}, units_, std::move(root.prims)});
    std::sort(boxes.begin(), boxes.end(), [](const Box& a, const Box& b) {
      return std::make_tuple(a.lo[2], a.lo[1], a.lo[0]) < std::make_tuple(b.lo[2], b.lo[1], b.lo[0]);
    });
  }

  // Regions: sub-region boxes, owners = every owner of every unit inside.
  region_of_.assign(S, -1);
  proc_regions_.assign(procs, {});
  proc_subs_.assign(procs, {});
  proc_prims_.assign(procs, {});
  proc_index_bytes_.assign(procs, 0);
  proc_sub_bits_.assign(procs, std::vector<uint64_t>((S + 63) / 64, 0));
  for (const Box& b : boxes) {
    Region r;
    std::vector<int32_t> own;
    for (int32_t z = b.lo[2]; z < b.hi[2]; ++z)
      for (int32_t y = b.lo[1]; y < b.hi[1]; ++y)
        for (int32_t x = b.lo[0]; x < b.hi[0]; ++x) {
          const std::vector<int32_t>& o = best.owners[x + units_[0] * (y + units_[1] * z)];
          own.insert(own.end(), o.begin(), o.end());
        }
    std::sort(own.begin(), own.end());
    own.erase(std::unique(own.begin(), own.end()), own.end());
    for (int a = 0; a < 3; ++a) {
      r.lo[a] = b.lo[a] * blk[a];
      r.hi[a] = std::min(b.hi[a] * blk[a], cells.sub[a]);
    }
    r.owners = std::move(own);
    r.primitives = static_cast<uint32_t>(b.prims.size());
    const int32_t rid = static_cast<int32_t>(regions_.size());
    std::vector<int32_t> subs;
    uint64_t bytes = 0;
    for (int32_t z = r.lo[2]; z < r.hi[2]; ++z)
      for (int32_t y = r.lo[1]; y < r.hi[1]; ++y)
        for (int32_t x = r.lo[0]; x < r.hi[0]; ++x) {
          const int32_t s = cells.subregion_id(x, y, z);
          region_of_[s] = rid;
          subs.push_back(s);
          // Each cell of the sub-region: an offset word plus its item words.
          for (int32_t cz = z * cells.block[2]; cz < (z + 1) * cells.block[2]; ++cz)
            for (int32_t cy = y * cells.block[1]; cy < (y + 1) * cells.block[1]; ++cy)
              for (int32_t cx = x * cells.block[0]; cx < (x + 1) * cells.block[0]; ++cx) {
                const int32_t c = cells.linear(cx, cy, cz);
                bytes += 4u * (1u + (cells.offsets[c + 1] - cells.offsets[c]));
              }
        }
    for (int32_t p : r.owners) {
      proc_regions_[p].push_back(rid);
      proc_subs_[p].insert(proc_subs_[p].end(), subs.begin(), subs.end());
      proc_prims_[p].insert(proc_prims_[p].end(), b.prims.begin(), b.prims.end());
      proc_index_bytes_[p] += bytes;
      for (int32_t s : subs) proc_sub_bits_[p][s >> 6] |= uint64_t{1} << (s & 63);
    }
    regions_.push_back(std::move(r));
  }
  for (int32_t s = 0; s < S; ++s)
    if (region_of_[s] < 0) throw std::logic_error("RegionMap: sub-region " + std::to_string(s) + " has no region");
  for (auto& v : proc_subs_) std::sort(v.begin(), v.end());
  for (auto& v : proc_prims_) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }
}

bool RegionMap::owns(int32_t processor, int32_t subregion) const {
  return (proc_sub_bits_[processor][subregion >> 6] >> (subregion & 63)) & 1u;
}

int32_t RegionMap::nearest_owner(int32_t subregion, int32_t from) const {
  if (owns(from, subregion)) return from;
  int32_t best = -1, best_d = 0;
  for (int32_t p : owners(subregion)) {
    const int32_t d = grid_.distance(from, p);
    if (best < 0 || d < best_d) { best = p; best_d = d; }
  }
  return best;
}

uint64_t RegionMap::index_bytes(int32_t processor) const { return proc_index_bytes_[processor]; }

uint64_t RegionMap::db_bytes(int32_t processor, const std::function<uint64_t(uint32_t)>& bytes_per_primitive) const {
  uint64_t total = proc_index_bytes_[processor];
  for (uint32_t prim : proc_prims_[processor]) total += bytes_per_primitive(prim);
  return total;
}

}  // namespace transray::accel
