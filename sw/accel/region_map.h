#pragma once
// Regions and their allocation to a rows x cols processor torus (docs/accel.md, the seed
// paper's "Allocation Strategy" and figure 3).
//
// Sub-regions (CellTable::sub) are fixed by the grid and never depend on the machine.
// A region is an axis-aligned block of sub-regions:
//   uniform  - every region is one "unit": a sub-region, or a fixed block of them;
//   adaptive - neighbouring units whose union holds few primitives are merged, octree
//              fashion, into larger regions, which are replicated on every processor
//              that is home to one of their units (as the paper allows).
// Units are mapped to processors by the wrapped (modular) mapping: along the column
// axis A and row axis B of the unit lattice, consecutive units go to consecutive
// processors, wrapping round the torus; the third axis C is folded into the columns:
//     col = (u[A] + u[C]) mod cols,   row = u[B] mod rows.
// Face-adjacent units therefore have homes at torus distance <= 1, and any scene load
// concentrated in a block of cols x rows units is spread over every processor.
// When a lattice axis has fewer keys than the torus dimension, units are replicated on
// every processor whose column (row) equals the key modulo the number of keys.
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "accel/grid.h"

namespace transray::accel {

struct Torus {
  int32_t rows = 1, cols = 1;
  int32_t size() const { return rows * cols; }
  int32_t id(int32_t r, int32_t c) const { return r * cols + c; }
  int32_t row(int32_t p) const { return p / cols; }
  int32_t col(int32_t p) const { return p % cols; }
  // Hops on the torus (wrap-around in both dimensions).
  int32_t distance(int32_t p, int32_t q) const;
};

enum class RegionMode { uniform, adaptive };

struct RegionOptions {
  RegionMode mode = RegionMode::uniform;
  // Sub-regions per unit (uniform regions of a fixed block); clipped at the grid edge.
  std::array<int32_t, 3> block{1, 1, 1};
  // Adaptive: merge a 2x2x2 group of regions while their union holds at most this many
  // distinct primitives.
  uint32_t adaptive_max_primitives = 16;
};

struct Region {
  std::array<int32_t, 3> lo, hi;  // sub-region coordinates, half-open
  std::vector<int32_t> owners;    // processors holding this region, ascending
  uint32_t primitives = 0;        // distinct primitives in the region
};

class RegionMap {
 public:
  RegionMap(const CellTable& cells, const Torus& torus, const RegionOptions& options = {});

  const Torus& torus() const { return torus_; }
  int32_t subregion_count() const { return static_cast<int32_t>(region_of_.size()); }
  int32_t region_count() const { return static_cast<int32_t>(regions_.size()); }
  int32_t region_of(int32_t subregion) const { return region_of_[subregion]; }
  const Region& region(int32_t r) const { return regions_[r]; }

  // The processor the mapping assigns the sub-region's unit to (unique).
  int32_t home(int32_t subregion) const { return home_[subregion]; }
  // Every processor holding the sub-region's region (ascending, includes home).
  const std::vector<int32_t>& owners(int32_t subregion) const { return regions_[region_of_[subregion]].owners; }
  bool owns(int32_t processor, int32_t subregion) const;
  // `from` if it owns the sub-region, else the owner nearest on the torus (ties: lowest id).
  int32_t nearest_owner(int32_t subregion, int32_t from) const;

  const std::vector<int32_t>& regions_of(int32_t processor) const { return proc_regions_[processor]; }
  const std::vector<int32_t>& subregions_of(int32_t processor) const { return proc_subs_[processor]; }
  // The restricted database: ascending primitive indices of every cell in the
  // processor's regions.
  const std::vector<uint32_t>& primitives_of(int32_t processor) const { return proc_prims_[processor]; }
  // Cell index held by the processor: offsets of its cells and their item lists (4 bytes each).
  uint64_t index_bytes(int32_t processor) const;
  // Restricted database size: sum of bytes_per_primitive over primitives_of + index_bytes.
  uint64_t db_bytes(int32_t processor, const std::function<uint64_t(uint32_t)>& bytes_per_primitive) const;

  // Which sub-region axis maps to columns, rows, and is folded into columns.
  const std::array<int32_t, 3>& axes() const { return axes_; }
  const std::array<int32_t, 3>& unit_lattice() const { return units_; }

 private:
  Torus torus_;
  std::array<int32_t, 3> axes_{0, 1, 2};
  std::array<int32_t, 3> units_{1, 1, 1};
  std::vector<int32_t> region_of_, home_;
  std::vector<Region> regions_;
  std::vector<std::vector<int32_t>> proc_regions_, proc_subs_;
  std::vector<std::vector<uint32_t>> proc_prims_;
  std::vector<uint64_t> proc_index_bytes_;
  std::vector<std::vector<uint64_t>> proc_sub_bits_;
};

}  // namespace transray::accel
