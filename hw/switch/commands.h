#pragma once
// C004 configuration-link command bytes.  The function set is confirmed by Telmat's C004
// driver (Helios-NG network/telmat/TRAN/tkswdefs.h) and the enquire byte 2 by a real link
// probe (hessch/rpilink utils/tdetect.py), but the other byte values are recalled from the
// datasheet, which was not retrieved (hardware-facts section 4: status U).  They are kept
// here, in one place, so a confirmed table can replace them.
#include <cstdint>
#include <string>
#include <vector>

namespace transray::hw::xbar {

inline constexpr std::uint8_t cmd_connect = 0;            // [0, in, out]  in drives out      (U)
inline constexpr std::uint8_t cmd_link_pair = 1;          // [1, a, b]     a <-> b both ways  (U)
inline constexpr std::uint8_t cmd_enquire = 2;            // [2, out]      1-byte reply       (C)
inline constexpr std::uint8_t cmd_reset = 4;              // [4]           everything off     (U)
inline constexpr std::uint8_t cmd_disconnect_output = 5;  // [5, out]                         (U)
inline constexpr std::uint8_t cmd_disconnect_pair = 6;    // [6, a, b]     outputs a and b off (U)
// Enquire reply for an output no input drives (the datasheet's encoding is unknown, U);
// a connected output answers with its input's number, so ports are limited to 0..254.
inline constexpr std::uint8_t enquire_unconnected = 0xFF;
inline constexpr int max_ports = 255;

struct command {
  std::uint8_t op = 0;
  int a = -1, b = -1;  // operands as sent (in/out, a/b, out)
};

// Bytes a command occupies (opcode included); 0 for an unknown opcode.
unsigned command_length(std::uint8_t op);
const char* command_name(std::uint8_t op);
std::vector<std::uint8_t> encode(const command& c);

// Split a byte string into commands and check every port against `ports`.  On failure
// returns false and sets `error` to a message naming the byte offset, the command and the
// valid range.
bool decode(const std::vector<std::uint8_t>& bytes, int ports, std::vector<command>& out,
            std::string& error);
// Check one command's operands; "" if fine.
std::string check(const command& c, int ports);

}  // namespace transray::hw::xbar
