#pragma once
// Mailbox: each primitive is tested at most once per ray per sub-region.  A stamp array
// sized by the primitive count (global ids natively, local ids on a worker); next() is
// O(1), so resetting at every sub-region entry costs nothing.  One mailbox per tracing
// thread, reused for every ray: no allocation per ray.  The stamps start as fresh zeroed
// pages (accel/paged_vector.h): a worker of a large machine touches only the pages of
// the primitives it tests.
#include <algorithm>
#include <cstdint>

#include "accel/paged_vector.h"

namespace transray::accel {

class Mailbox {
 public:
  explicit Mailbox(std::size_t primitive_count = 0) : stamp_(primitive_count) {}

  void resize(std::size_t primitive_count) {
    stamp_ = paged_vector<uint32_t>(primitive_count);
    current_ = 1;
  }
  std::size_t size() const { return stamp_.size(); }

  // Call when a ray starts and whenever dda_step reports a new sub-region.
  void next() {
    if (++current_ == 0) {  // wrapped after 2^32 - 1 resets: clear once, start again
      std::fill(stamp_.begin(), stamp_.end(), 0u);
      current_ = 1;
    }
  }

  // True the first time prim is seen since the last next(); marks it.
  bool first_visit(uint32_t prim) {
    uint32_t& s = stamp_[prim];
    if (s == current_) return false;
    s = current_;
    return true;
  }

 private:
  paged_vector<uint32_t> stamp_;
  uint32_t current_ = 1;
};

}  // namespace transray::accel
