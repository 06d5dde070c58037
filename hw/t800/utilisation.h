#pragma once
// Time binned over simulated time.  BinnedTime: for each bin of `bin_ps`, how many ps of
// it an activity was on (a link engine's transfer in progress, say).  At most max_bins
// bins: an interval that goes past them doubles the bin width (pairs merged, still
// exact), so memory stays bounded whatever the frame's length.
//
// UtilisationTimeline: a CPU's busy time by priority, two BinnedTimes kept at one width.
// The CPU records each run segment at the local times it spans once its place on the
// timeline is final (docs/t800.md 5: work a rewind moved behind a high process is
// recorded where it resumes), so the bins add up to the busy times of the CPU's
// statistics and no bin holds more than bin_ps.
#include <cstdint>
#include <vector>

#include "runtime/runtime.h"

namespace transray::hw::t800 {

class BinnedTime {
 public:
  static constexpr std::size_t max_bins = 4096;
  explicit BinnedTime(std::uint64_t bin_ps);

  void add(std::uint64_t from_ps, std::uint64_t to_ps) { spread(from_ps, to_ps, true); }
  // Take back [from, to) added before.
  void remove(std::uint64_t from_ps, std::uint64_t to_ps) { spread(from_ps, to_ps, false); }

  std::uint64_t bin_ps() const { return bin_ps_; }
  std::size_t bins() const { return v_.size(); }
  std::uint64_t busy_ps(std::size_t bin) const { return bin < v_.size() ? v_[bin] : 0; }
  std::uint64_t total_ps() const;
  // Merge bins until they are `bin_ps` wide (a power-of-two multiple of this one's), so
  // series that coarsened apart can be tabled side by side.
  void coarsen_to(std::uint64_t bin_ps);

 private:
  void spread(std::uint64_t from_ps, std::uint64_t to_ps, bool add);
  void double_width();
  std::uint64_t bin_ps_;
  std::vector<std::uint64_t> v_;
};

class UtilisationTimeline {
 public:
  static constexpr std::size_t max_bins = BinnedTime::max_bins;
  explicit UtilisationTimeline(std::uint64_t bin_ps) : high_(bin_ps), low_(bin_ps) {}

  void add(std::uint64_t from_ps, std::uint64_t to_ps, runtime::Priority p) {
    series(p).add(from_ps, to_ps);
    same_width();
  }
  // Take back [from, to) recorded before (a rewind's cut into work already recorded).
  void remove(std::uint64_t from_ps, std::uint64_t to_ps, runtime::Priority p) {
    series(p).remove(from_ps, to_ps);
    same_width();
  }

  std::uint64_t bin_ps() const { return high_.bin_ps(); }
  std::size_t bins() const { return high_.bins() > low_.bins() ? high_.bins() : low_.bins(); }
  std::uint64_t busy_ps(std::size_t bin, runtime::Priority p) const { return series(p).busy_ps(bin); }
  std::uint64_t total_ps(runtime::Priority p) const { return series(p).total_ps(); }
  void coarsen_to(std::uint64_t bin_ps) {
    high_.coarsen_to(bin_ps);
    low_.coarsen_to(bin_ps);
  }

 private:
  BinnedTime& series(runtime::Priority p) { return p == runtime::Priority::high ? high_ : low_; }
  const BinnedTime& series(runtime::Priority p) const { return p == runtime::Priority::high ? high_ : low_; }
  void same_width() {
    if (high_.bin_ps() != low_.bin_ps()) coarsen_to(high_.bin_ps() > low_.bin_ps() ? high_.bin_ps() : low_.bin_ps());
  }
  BinnedTime high_, low_;
};

}  // namespace transray::hw::t800
