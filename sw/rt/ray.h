#pragma once
#include "rt/vec.h"

namespace transray::rt {

// A ray o + t d, t > 0.  d need not be unit length (shadow rays use d = light - p so
// that t = 1 is the light).
template <class R>
struct Ray {
  Vec3<R> origin;
  Vec3<R> direction;
};

}  // namespace transray::rt
