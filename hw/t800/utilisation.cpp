#include "t800/utilisation.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace transray::hw::t800 {

UtilisationTimeline::UtilisationTimeline(std::uint64_t bin_ps) : bin_ps_(bin_ps) {
  if (bin_ps == 0) throw std::invalid_argument("utilisation timeline: bin width must be > 0");
}

void UtilisationTimeline::spread(std::uint64_t from_ps, std::uint64_t to_ps, runtime::Priority p, bool add) {
  if (to_ps <= from_ps) return;
  while ((to_ps - 1) / bin_ps_ >= max_bins) double_width();
  const std::size_t last = static_cast<std::size_t>((to_ps - 1) / bin_ps_);
  if (last >= high_.size()) {
    high_.resize(last + 1, 0);
    low_.resize(last + 1, 0);
  }
  std::vector<std::uint64_t>& v = p == runtime::Priority::high ? high_ : low_;
  for (std::size_t b = static_cast<std::size_t>(from_ps / bin_ps_); b <= last; ++b) {
    const std::uint64_t lo = std::max<std::uint64_t>(from_ps, b * bin_ps_);
    const std::uint64_t hi = std::min<std::uint64_t>(to_ps, (b + 1) * bin_ps_);
    if (add)
      v[b] += hi - lo;
    else
      v[b] -= hi - lo;
  }
}

void UtilisationTimeline::double_width() {
  for (std::vector<std::uint64_t>* v : {&high_, &low_}) {
    const std::size_t n = (v->size() + 1) / 2;
    for (std::size_t i = 0; i < n; ++i) (*v)[i] = (*v)[2 * i] + (2 * i + 1 < v->size() ? (*v)[2 * i + 1] : 0);
    v->resize(n);
  }
  bin_ps_ *= 2;
}

void UtilisationTimeline::coarsen_to(std::uint64_t bin_ps) {
  if (bin_ps < bin_ps_ || bin_ps % bin_ps_ != 0 || ((bin_ps / bin_ps_) & (bin_ps / bin_ps_ - 1)) != 0)
    throw std::invalid_argument("utilisation timeline: cannot coarsen bins of " + std::to_string(bin_ps_) + " ps to " +
                                std::to_string(bin_ps) + " ps");
  while (bin_ps_ < bin_ps) double_width();
}

std::uint64_t UtilisationTimeline::busy_ps(std::size_t bin, runtime::Priority p) const {
  const auto& v = p == runtime::Priority::high ? high_ : low_;
  return bin < v.size() ? v[bin] : 0;
}

std::uint64_t UtilisationTimeline::total_ps(runtime::Priority p) const {
  std::uint64_t t = 0;
  for (std::size_t b = 0; b < bins(); ++b) t += busy_ps(b, p);
  return t;
}

}  // namespace transray::hw::t800
