// `transray version`: what was built, and against which SystemC.
#include <iostream>

#include <systemc>

#include "command.h"
#include "render/build_info.h"

namespace {
int run_version(int, char**) {
  std::cout << "transray " << transray::render::build_version() << " (commit " << transray::render::build_commit()
            << ", SystemC " << sc_core::sc_release() << ", C++" << __cplusplus << ")\n";
  return 0;
}
const transray::app::RegisterCommand reg{"version", "print version and build information",
                                         &run_version};
}  // namespace
