#pragma once
// Eye-ray coverage: which sample slots' eye rays can meet a non-empty grid cell at all.
// The item buffer of Weghorst, Hooper and Greenberg (1984), reduced to one flag per slot:
// every non-empty cell's box is projected onto the image and the slots under it are
// marked.  An eye ray of an unmarked slot walks only empty cells, so it tests no primitive
// and finds no grid hit: launch() finishes it at once (background, or its global hit) and
// the image, the ray counts and the intersection tests are exactly those of the walk.
// Only the walk's own counters (cells_visited, subregion_entries, processed, prepared)
// and its charged work go, on the native renderer and on the machine alike (both launch
// through the same kernel with the same KernelParams).
//
// Why unmarked means "no non-empty cell on the walk".  A walk enters a cell only if the
// exact ray (origin 0, the R direction) passes within the DDA's rounding distance of it:
// a few ulps of t times |d|, i.e. about eps(R) times the distance from the eye.  Each box
// is therefore grown by 256 eps(R) times the scene's coordinate scale before it is
// projected, and each projected rectangle by one pixel (the double projection and the
// double-to-R rounding of the direction are far below a pixel).  A box that reaches the
// eye plane (some corner at or behind depth 0, others in front) has no bounded projection:
// then coverage is off (every slot marked) -- this includes an eye inside the grid box.
// Boxes wholly behind the eye cannot be reached by an eye ray (its depth grows with t).
// A slot's samples lie in the unit square around its spp-1 position (jitter is within
// +-0.5 pixel; an SPD corner is a point), and that square is what is tested, so the same
// table serves any sample count.
#include <cstdint>
#include <vector>

#include "accel/grid.h"
#include "render/camera.h"
#include "render/film.h"

namespace transray::render {

class EyeCoverage {
 public:
  template <class R>
  static EyeCoverage build(const accel::Grid<R>& grid, const CameraFrame& cam, const FilmLayout& layout);

  // May the eye rays of `slot` meet a non-empty cell?
  bool may_hit(std::uint32_t slot) const { return all_ || ((bits_[slot >> 6] >> (slot & 63)) & 1u) != 0; }
  bool all() const { return all_; }  // coverage off: every slot marked
  std::uint32_t slot_count() const { return slots_; }
  std::uint32_t marked_count() const;
  // The table as a T800 would hold it: a bit per slot.
  std::uint64_t modelled_bytes() const { return all_ ? 0 : (std::uint64_t{slots_} + 7) / 8; }

 private:
  bool all_ = true;
  std::uint32_t slots_ = 0;
  std::vector<std::uint64_t> bits_;  // a bit per slot
};

extern template EyeCoverage EyeCoverage::build(const accel::Grid<float>&, const CameraFrame&, const FilmLayout&);
extern template EyeCoverage EyeCoverage::build(const accel::Grid<double>&, const CameraFrame&, const FilmLayout&);

}  // namespace transray::render
