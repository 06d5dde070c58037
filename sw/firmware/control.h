#pragma once
// The control bus as the firmware sees it (docs/machine.md "Control bus").  The master
// reads each worker's LOAD register and writes COMMAND words; a worker publishes its load
// and takes commands.  The platform implements these over hw/ctrlbus (the bus time is
// charged to the calling transputer); native runs use NativeControl (shared registers).
// Word layouts follow hw/ctrlbus/registers.h (opcode 7..0, link 15..8, argument 31..16).
#include <cstdint>
#include <deque>
#include <vector>

#include "runtime/runtime.h"

namespace transray::fw {

// COMMAND opcodes (hw/ctrlbus/registers.h) and the firmware's use of them.
namespace cmd {
constexpr std::uint8_t nop = 0;
constexpr std::uint8_t send_database = 1;
constexpr std::uint8_t receive_database = 2;
constexpr std::uint8_t send_work = 3;
constexpr std::uint8_t receive_work = 4;   // farm: "render chunk (link << 16 | argument)"
constexpr std::uint8_t release_link = 5;
constexpr std::uint16_t end_of_frame = 0xFFFF;  // nop with this argument: stop

inline std::uint32_t word(std::uint8_t op, std::uint8_t link, std::uint16_t arg) {
  return std::uint32_t{op} | (std::uint32_t{link} << 8) | (std::uint32_t{arg} << 16);
}
inline std::uint8_t op(std::uint32_t w) { return static_cast<std::uint8_t>(w & 0xFF); }
inline std::uint8_t link(std::uint32_t w) { return static_cast<std::uint8_t>((w >> 8) & 0xFF); }
inline std::uint16_t arg(std::uint32_t w) { return static_cast<std::uint16_t>(w >> 16); }
inline std::uint32_t end() { return word(nop, 0, end_of_frame); }
inline bool is_end(std::uint32_t w) { return op(w) == nop && arg(w) == end_of_frame; }
inline std::uint32_t chunk(std::uint32_t c) {
  return word(receive_work, static_cast<std::uint8_t>(c >> 16), static_cast<std::uint16_t>(c & 0xFFFF));
}
inline std::uint32_t chunk_of(std::uint32_t w) { return (std::uint32_t{link(w)} << 16) | arg(w); }
// Distributed, LBU (firmware/lbu.h): the master has joined this worker's LBU link to a
// partner through the crossbar.  give: send up to `rays` queued rays (and the database of
// their sub-regions) on `link`; take: receive from worker `giver` on `link`.
inline std::uint32_t give(std::uint8_t link, std::uint32_t rays) {
  return word(send_work, link, static_cast<std::uint16_t>(rays > 0xFFFFu ? 0xFFFFu : rays));
}
inline std::uint32_t take(std::uint8_t link, int giver) {
  return word(receive_work, link, static_cast<std::uint16_t>(giver));
}
}  // namespace cmd

// LOAD register.  Distributed: bit 31 = every slot this worker owns is finished,
// bits 30..28 = LBU transfers this worker has finished (give or take, mod 8: the master
// knows a pair is idle when both counters have caught up with its commands), bit 27 =
// this worker's last give moved nothing (the taker refused it all, or nothing was left),
// bits 26..0 = load: rays queued plus eye rays not yet launched (saturating).  Farm:
// bits 15..0 = chunks completed (mod 2^16).
namespace load {
constexpr std::uint32_t complete_bit = 0x80000000u;
constexpr std::uint32_t empty_give_bit = 0x08000000u;
constexpr std::uint32_t max_load = 0x07FFFFFFu;
inline std::uint32_t distributed(bool complete, std::uint64_t queued, std::uint32_t lbu_done = 0,
                                 bool empty_give = false) {
  return (complete ? complete_bit : 0u) | ((lbu_done & 7u) << 28) | (empty_give ? empty_give_bit : 0u) |
         static_cast<std::uint32_t>(queued > max_load ? max_load : queued);
}
inline bool empty_give(std::uint32_t w) { return (w & empty_give_bit) != 0; }
inline bool complete(std::uint32_t w) { return (w & complete_bit) != 0; }
inline std::uint32_t queued(std::uint32_t w) { return w & max_load; }
inline std::uint32_t lbu_done(std::uint32_t w) { return (w >> 28) & 7u; }
}  // namespace load

class ControlRegisters {  // one worker's side
 public:
  virtual ~ControlRegisters() = default;
  virtual void publish_load(runtime::Context& ctx, std::uint32_t value) = 0;
  virtual bool take_command(runtime::Context& ctx, std::uint32_t& word) = 0;  // never blocks
};

class ControlBus {  // the master's side
 public:
  virtual ~ControlBus() = default;
  virtual int workers() const = 0;
  virtual std::uint32_t read_load(runtime::Context& ctx, int worker) = 0;
  virtual void write_command(runtime::Context& ctx, int worker, std::uint32_t word) = 0;
};

// Registers in host memory; an access costs `access_cycles` of the caller's CPU.
class NativeControl : public ControlBus {
 public:
  explicit NativeControl(int workers, std::uint64_t access_cycles = 20)
      : regs_(static_cast<std::size_t>(workers)), cycles_(access_cycles) {
    for (int w = 0; w < workers; ++w) ports_.push_back(Port(this, w));
  }
  int workers() const override { return static_cast<int>(regs_.size()); }
  std::uint32_t read_load(runtime::Context& ctx, int w) override {
    ctx.charge_cycles(cycles_);
    return regs_[static_cast<std::size_t>(w)].load;
  }
  void write_command(runtime::Context& ctx, int w, std::uint32_t word) override {
    ctx.charge_cycles(cycles_);
    regs_[static_cast<std::size_t>(w)].commands.push_back(word);
  }
  ControlRegisters& worker(int w) { return ports_[static_cast<std::size_t>(w)]; }

 private:
  struct Regs {
    std::uint32_t load = 0;
    std::deque<std::uint32_t> commands;
  };
  class Port : public ControlRegisters {
   public:
    Port(NativeControl* c, int w) : c_(c), w_(w) {}
    void publish_load(runtime::Context& ctx, std::uint32_t v) override {
      ctx.charge_cycles(4);
      c_->regs_[static_cast<std::size_t>(w_)].load = v;
    }
    bool take_command(runtime::Context& ctx, std::uint32_t& word) override {
      ctx.charge_cycles(4);
      auto& q = c_->regs_[static_cast<std::size_t>(w_)].commands;
      if (q.empty()) return false;
      word = q.front();
      q.pop_front();
      return true;
    }

   private:
    NativeControl* c_;
    int w_;
  };
  std::vector<Regs> regs_;
  std::vector<Port> ports_;
  std::uint64_t cycles_;
};

}  // namespace transray::fw
