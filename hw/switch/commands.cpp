#include "switch/commands.h"

namespace transray::hw::xbar {

unsigned command_length(std::uint8_t op) {
  switch (op) {
    case cmd_connect: case cmd_link_pair: case cmd_disconnect_pair: return 3;
    case cmd_enquire: case cmd_disconnect_output: return 2;
    case cmd_reset: return 1;
    default: return 0;
  }
}

const char* command_name(std::uint8_t op) {
  switch (op) {
    case cmd_connect: return "connect";
    case cmd_link_pair: return "link_pair";
    case cmd_enquire: return "enquire";
    case cmd_reset: return "reset";
    case cmd_disconnect_output: return "disconnect_output";
    case cmd_disconnect_pair: return "disconnect_pair";
    default: return "unknown";
  }
}

std::vector<std::uint8_t> encode(const command& c) {
  std::vector<std::uint8_t> v{c.op};
  const unsigned n = command_length(c.op);
  if (n >= 2) v.push_back(static_cast<std::uint8_t>(c.a));
  if (n >= 3) v.push_back(static_cast<std::uint8_t>(c.b));
  return v;
}

std::string check(const command& c, int ports) {
  const unsigned n = command_length(c.op);
  if (n == 0) return "unknown command byte " + std::to_string(c.op);
  const auto bad = [&](const char* what, int p) -> std::string {
    if (p >= 0 && p < ports) return "";
    return std::string(command_name(c.op)) + ": " + what + " " + std::to_string(p) +
           " out of range 0.." + std::to_string(ports - 1);
  };
  std::string e;
  switch (c.op) {
    case cmd_connect:
      e = bad("input", c.a);
      if (e.empty()) e = bad("output", c.b);
      break;
    case cmd_link_pair: case cmd_disconnect_pair:
      e = bad("link", c.a);
      if (e.empty()) e = bad("link", c.b);
      break;
    case cmd_enquire: case cmd_disconnect_output: e = bad("output", c.a); break;
    default: break;
  }
  return e;
}

bool decode(const std::vector<std::uint8_t>& bytes, int ports, std::vector<command>& out,
            std::string& error) {
  out.clear();
  std::size_t i = 0;
  while (i < bytes.size()) {
    command c;
    c.op = bytes[i];
    const unsigned n = command_length(c.op);
    if (n == 0) {
      error = "byte " + std::to_string(i) + ": unknown command byte " + std::to_string(c.op) +
              " (known: 0 connect, 1 link_pair, 2 enquire, 4 reset, 5 disconnect_output, "
              "6 disconnect_pair)";
      return false;
    }
    if (i + n > bytes.size()) {
      error = "byte " + std::to_string(i) + ": " + command_name(c.op) + " needs " +
              std::to_string(n) + " bytes, only " + std::to_string(bytes.size() - i) + " given";
      return false;
    }
    if (n >= 2) c.a = bytes[i + 1];
    if (n >= 3) c.b = bytes[i + 2];
    const std::string e = check(c, ports);
    if (!e.empty()) {
      error = "byte " + std::to_string(i) + ": " + e;
      return false;
    }
    out.push_back(c);
    i += n;
  }
  return true;
}

}  // namespace transray::hw::xbar
