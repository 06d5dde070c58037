#include "stats_keys.h"

#include <algorithm>
#include <iterator>

namespace transray::app {

bool host_measured(const std::string& key) {
  static const char* const timers[] = {"host_seconds",       "setup_seconds",        "trace_seconds",
                                       "trace_cpu_seconds",  "preprocess_seconds",   "eye_coverage_seconds",
                                       "rays_per_second"};
  const std::string top = key.substr(0, key.find('.'));
  return top == "host_memory" || top == "build" || std::find(std::begin(timers), std::end(timers), key) != std::end(timers);
}

}  // namespace transray::app
