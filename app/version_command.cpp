// `transray version`: what was built, and against which SystemC.
#include <iostream>

#include <systemc>

#include "command.h"

namespace {
int run_version(int, char**) {
  std::cout << "transray 0.1 (" << sc_core::sc_release() << ", C++" << __cplusplus << ")\n";
  return 0;
}
const transray::app::RegisterCommand reg{"version", "print version and build information",
                                         &run_version};
}  // namespace
