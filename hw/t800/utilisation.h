#pragma once
// A CPU's busy time binned over simulated time: for each bin of `bin_ps`, how many ps of
// it a high- and a low-priority process held the CPU.  At most max_bins bins: a run that
// goes past them doubles the bin width (pairs merged, still exact), so memory stays
// bounded whatever the frame's length.  The CPU records each run segment
// at the local times it spans once its place on the timeline is final (docs/t800.md 5:
// work a rewind moved behind a high process is recorded where it resumes), so the bins
// add up to the busy times of the CPU's statistics and no bin holds more than bin_ps.
#include <cstdint>
#include <vector>

#include "runtime/runtime.h"

namespace transray::hw::t800 {

class UtilisationTimeline {
 public:
  static constexpr std::size_t max_bins = 4096;
  explicit UtilisationTimeline(std::uint64_t bin_ps);

  void add(std::uint64_t from_ps, std::uint64_t to_ps, runtime::Priority p) { spread(from_ps, to_ps, p, true); }
  // Take back [from, to) recorded before (a rewind's cut into work already recorded).
  void remove(std::uint64_t from_ps, std::uint64_t to_ps, runtime::Priority p) { spread(from_ps, to_ps, p, false); }

  std::uint64_t bin_ps() const { return bin_ps_; }
  std::size_t bins() const { return high_.size(); }
  std::uint64_t busy_ps(std::size_t bin, runtime::Priority p) const;
  std::uint64_t total_ps(runtime::Priority p) const;
  // Merge bins until they are `bin_ps` wide (a power-of-two multiple of this one's), so
  // timelines that coarsened apart can be tabled side by side.
  void coarsen_to(std::uint64_t bin_ps);

 private:
  void spread(std::uint64_t from_ps, std::uint64_t to_ps, runtime::Priority p, bool add);
  void double_width();
  std::uint64_t bin_ps_;
  std::vector<std::uint64_t> high_, low_;
};

}  // namespace transray::hw::t800
