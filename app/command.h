#pragma once
// Subcommands of the `transray` executable register themselves here: each lives in its
// own app/<name>_command.cpp, which app/CMakeLists.txt picks up by name.
#include <string>
#include <vector>

namespace transray::app {

// run() receives argv with argv[0] = "transray <name>"; it returns the exit status:
// 0 success, 1 runtime failure, 2 bad input (scene, configuration, command line).
struct Command {
  std::string name;
  std::string summary;
  int (*run)(int argc, char** argv);
};

std::vector<Command>& command_registry();

struct RegisterCommand {
  RegisterCommand(std::string name, std::string summary, int (*run)(int, char**)) {
    command_registry().push_back({std::move(name), std::move(summary), run});
  }
};

}  // namespace transray::app
