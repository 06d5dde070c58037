// The `transray` executable.  Debian's libsystemc owns main() and calls sc_main(), so the
// dispatcher lives here; a subcommand that never elaborates a SystemC model (the native
// renderer) simply never calls sc_start.
#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>

#include <systemc>  // declares sc_main with the linkage libsystemc expects

#include "command.h"

namespace transray::app {
std::vector<Command>& command_registry() {
  static std::vector<Command> registry;
  return registry;
}
}  // namespace transray::app

namespace {
// libsystemc prints its banner on stdout before sc_main unless told not to; stdout
// belongs to the subcommands (JSON, tables).  Static initialisers run before main().
const int quiet_banner = setenv("SC_COPYRIGHT_MESSAGE", "DISABLE", 0);

void usage(std::ostream& os) {
  auto cmds = transray::app::command_registry();
  std::sort(cmds.begin(), cmds.end(), [](auto& a, auto& b) { return a.name < b.name; });
  os << "usage: transray <command> [options]    (transray <command> --help for details)\n\n"
        "commands:\n";
  for (auto& c : cmds) os << "  " << c.name << std::string(14 - std::min<size_t>(13, c.name.size()), ' ')
                          << c.summary << "\n";
}
}  // namespace

int sc_main(int argc, char* argv[]) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    usage(argc < 2 ? std::cerr : std::cout);
    return argc < 2 ? 2 : 0;
  }
  for (auto& c : transray::app::command_registry()) {
    if (c.name == argv[1]) {
      std::string prog = std::string("transray ") + argv[1];
      argv[1] = prog.data();
      return c.run(argc - 1, argv + 1);
    }
  }
  std::cerr << "transray: unknown command '" << argv[1] << "'\n";
  usage(std::cerr);
  return 2;
}
