#pragma once
// Register map of a worker's control-bus target and the command set the master (the
// load-balancing unit) writes into COMMAND.  The seed describes only the function ("each
// working transputer is periodically tested on its actual load"; the master connects an
// over- and an underloaded pair; "the overloaded transputer sends a copy of its database
// to the underloaded worker and the former submits part of its job to the later"); the
// layout and encodings below are this model's own (hardware-facts: status U).
#include <cstdint>
#include <string>

namespace transray::hw::ctrlbus {

// Byte offsets inside one worker's window; every register is 32 bits wide, accessed
// whole (4-byte, aligned, no byte enables).
inline constexpr std::uint32_t reg_load = 0x00;     // R : current load (e.g. queued rays), set by firmware
inline constexpr std::uint32_t reg_command = 0x04;  // W : command word, queued for the firmware
inline constexpr std::uint32_t reg_status = 0x08;   // R : commands queued and not yet taken
inline constexpr std::uint32_t reg_id = 0x0C;       // R : worker number
inline constexpr std::uint32_t reg_count = 4;

// COMMAND word: bits 7..0 opcode, 15..8 link number, 31..16 argument.
enum class opcode : std::uint8_t {
  nop = 0,
  send_database = 1,     // send a copy of your region database on `link`
  receive_database = 2,  // accept a region database arriving on `link`
  send_work = 3,         // submit `argument` queued rays (0 = firmware's choice) on `link`
  receive_work = 4,      // accept rays arriving on `link`
  release_link = 5,      // the connection on `link` is about to be removed: stop using it
};
inline constexpr std::uint8_t opcode_limit = 6;  // opcodes >= this are refused

struct command {
  opcode op = opcode::nop;
  std::uint8_t link = 0;
  std::uint16_t argument = 0;

  std::uint32_t encode() const {
    return static_cast<std::uint32_t>(op) | (static_cast<std::uint32_t>(link) << 8) |
           (static_cast<std::uint32_t>(argument) << 16);
  }
  static command decode(std::uint32_t w) {
    return {static_cast<opcode>(w & 0xFF), static_cast<std::uint8_t>((w >> 8) & 0xFF),
            static_cast<std::uint16_t>(w >> 16)};
  }
  bool operator==(const command& o) const {
    return op == o.op && link == o.link && argument == o.argument;
  }
};

const char* to_string(opcode op);

}  // namespace transray::hw::ctrlbus
