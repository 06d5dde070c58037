#include "t800/utilisation.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace transray::hw::t800 {

BinnedTime::BinnedTime(std::uint64_t bin_ps) : bin_ps_(bin_ps) {
  if (bin_ps == 0) throw std::invalid_argument("binned time: bin width must be > 0");
}

void BinnedTime::spread(std::uint64_t from_ps, std::uint64_t to_ps, bool add) {
  if (to_ps <= from_ps) return;
  while ((to_ps - 1) / bin_ps_ >= max_bins) double_width();
  const std::size_t last = static_cast<std::size_t>((to_ps - 1) / bin_ps_);
  if (last >= v_.size()) v_.resize(last + 1, 0);
  for (std::size_t b = static_cast<std::size_t>(from_ps / bin_ps_); b <= last; ++b) {
    const std::uint64_t lo = std::max<std::uint64_t>(from_ps, b * bin_ps_);
    const std::uint64_t hi = std::min<std::uint64_t>(to_ps, (b + 1) * bin_ps_);
    if (add)
      v_[b] += hi - lo;
    else
      v_[b] -= hi - lo;
  }
}

void BinnedTime::double_width() {
  const std::size_t n = (v_.size() + 1) / 2;
  for (std::size_t i = 0; i < n; ++i) v_[i] = v_[2 * i] + (2 * i + 1 < v_.size() ? v_[2 * i + 1] : 0);
  v_.resize(n);
  bin_ps_ *= 2;
}

void BinnedTime::coarsen_to(std::uint64_t bin_ps) {
  if (bin_ps < bin_ps_ || bin_ps % bin_ps_ != 0 || ((bin_ps / bin_ps_) & (bin_ps / bin_ps_ - 1)) != 0)
    throw std::invalid_argument("binned time: cannot coarsen bins of " + std::to_string(bin_ps_) + " ps to " +
                                std::to_string(bin_ps) + " ps");
  while (bin_ps_ < bin_ps) double_width();
}

std::uint64_t BinnedTime::total_ps() const {
  std::uint64_t t = 0;
  for (std::uint64_t b : v_) t += b;
  return t;
}

}  // namespace transray::hw::t800
