#pragma once
// Regions and their allocation to a rows x cols processor grid, a torus or a mesh
// (docs/accel.md, the seed paper's "Allocation Strategy" and figure 3).
//
// Sub-regions (CellTable::sub) are fixed by the grid and never depend on the machine.
// A region is an axis-aligned block of sub-regions:
//   uniform  - every region is one "unit": a sub-region, or a fixed block of them;
//   adaptive - neighbouring units whose union holds few primitives are merged, octree
//              fashion, into larger regions, which are replicated on every processor
//              that is home to one of their units (as the paper allows).
// Units are mapped to processors along the column axis A and row axis B of the unit
// lattice; the third axis C is added into the column key (key_col = u[A] + u[C],
// key_row = u[B]).  A key goes to a column (row) by the allocation:
//   wrapped - figure 3: consecutive keys on consecutive processors, wrapping round
//             (col = key mod cols).  Load concentrated in any cols x rows window of
//             units is spread over every processor, and processors at opposite edges
//             hold neighbouring units: the torus's wrap-around links.
//   folded  - the same, mirrored at the edges instead of wrapping (0 1 2 3 3 2 1 0 0 1
//             ...): the spreading without needing a wrap-around link, for a mesh.
//   blocked - contiguous runs of keys on each processor (col = key * cols / keys): the
//             seed's rejected "neighbouring regions on the same processor", least
//             communication and no spreading of load disparities.
// When a lattice axis has fewer keys than the grid dimension, units are replicated on
// every column (row) whose key the allocation says is theirs, so every processor works.
// Face-adjacent units have homes at most one hop apart on a torus with every
// allocation, and on a mesh with folded and blocked; except that blocked replicas are
// runs of lines, so with fewer keys than lines neighbouring homes are a run apart.
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "accel/grid.h"

namespace transray::accel {

// The processors, ids row * cols + col; a torus wraps round in both dimensions, a mesh
// does not.
struct ProcessorGrid {
  int32_t rows = 1, cols = 1;
  bool torus = true;
  int32_t size() const { return rows * cols; }
  int32_t id(int32_t r, int32_t c) const { return r * cols + c; }
  int32_t row(int32_t p) const { return p / cols; }
  int32_t col(int32_t p) const { return p % cols; }
  // Hops between two processors (the shorter way round on a torus).
  int32_t distance(int32_t p, int32_t q) const;
};

enum class RegionMode { uniform, adaptive };
enum class Allocation { wrapped, folded, blocked };

struct RegionOptions {
  RegionMode mode = RegionMode::uniform;
  // Sub-regions per unit (uniform regions of a fixed block); clipped at the grid edge.
  std::array<int32_t, 3> block{1, 1, 1};
  // Adaptive: merge a 2x2x2 group of regions while their union holds at most this many
  // distinct primitives.
  uint32_t adaptive_max_primitives = 16;
  Allocation allocation = Allocation::wrapped;
};

struct Region {
  std::array<int32_t, 3> lo, hi;  // sub-region coordinates, half-open
  std::vector<int32_t> owners;    // processors holding this region, ascending
  uint32_t primitives = 0;        // distinct primitives in the region
};

class RegionMap {
 public:
  RegionMap(const CellTable& cells, const ProcessorGrid& grid, const RegionOptions& options = {});

  const ProcessorGrid& processors() const { return grid_; }
  int32_t subregion_count() const { return static_cast<int32_t>(region_of_.size()); }
  int32_t region_count() const { return static_cast<int32_t>(regions_.size()); }
  int32_t region_of(int32_t subregion) const { return region_of_[subregion]; }
  const Region& region(int32_t r) const { return regions_[r]; }

  // The processor the mapping assigns the sub-region's unit to (unique).
  int32_t home(int32_t subregion) const { return home_[subregion]; }
  // Every processor holding the sub-region's region (ascending, includes home).
  const std::vector<int32_t>& owners(int32_t subregion) const { return regions_[region_of_[subregion]].owners; }
  bool owns(int32_t processor, int32_t subregion) const;
  // `from` if it owns the sub-region, else the owner fewest hops away (ties: lowest id).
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

  // Which sub-region axis maps to columns, rows, and is added into the column key.
  const std::array<int32_t, 3>& axes() const { return axes_; }
  const std::array<int32_t, 3>& unit_lattice() const { return units_; }

 private:
  ProcessorGrid grid_;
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
