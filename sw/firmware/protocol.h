#pragma once
// Frames on the ray network (docs/machine.md "Protocol").  Every transfer on a network
// link is a FrameHeader, then `bytes` bytes of body if bytes > 0: one output of both (a
// link is a byte stream), and two inputs, so the receiver learns the body size before it
// inputs it.  Between processes of one transputer a whole Frame travels in one
// soft-channel transfer.
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "render/film.h"
#include "render/kernel.h"

namespace transray::fw {

enum class FrameType : std::uint8_t {
  ray = 1,     // a ray message going to the worker that holds its next sub-region
  report = 2,  // a terminated ray's contribution and returned credit, to the slot's owner
  credit = 3,  // flow control: `credits` buffers of class `cls` freed downstream
};

struct FrameHeader {
  FrameType type = FrameType::credit;
  std::uint8_t cls = 0;      // dateline class of the hop the frame is on (0 or 1)
  std::uint8_t dim = 0;      // 0: X ring (row), 1: Y ring (column), of that hop
  std::uint8_t credits = 0;  // buffers freed downstream, returned with any frame (credit_count)
  std::uint16_t dest = 0;    // destination worker
  std::uint16_t bytes = 0;   // body bytes that follow
};
static_assert(sizeof(FrameHeader) == 8, "8-byte header on the wire");

// A ray in flight: the kernel's message plus the termination bookkeeping.
template <class R>
struct RayBody {
  render::RayMessage<R> msg;
  std::uint16_t owner = 0;      // worker owning msg.slot (where reports go)
  std::uint8_t credit_exp = 0;  // this ray carries credit 2^-credit_exp of one eye ray
};

// What a terminated ray (or a ray tree's leaves) returns to the slot's owner.
struct ReportBody {
  render::FixedRgb rgb;         // sum of the fixed-point contributions
  std::uint32_t slot = 0;
  std::uint16_t credit_m = 0;   // credit returned: credit_m * 2^-credit_exp
  std::uint8_t credit_exp = 0;
};

constexpr std::size_t max_body = 160;
static_assert(sizeof(RayBody<double>) <= max_body, "ray body fits a frame");
static_assert(sizeof(ReportBody) <= max_body, "report body fits a frame");

struct Frame {
  FrameHeader h;
  alignas(8) std::uint8_t body[max_body];

  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>, "plain bytes");
    std::memcpy(body, &v, sizeof(T));
    h.bytes = static_cast<std::uint16_t>(sizeof(T));
  }
  template <class T>
  T get() const {
    T v;
    std::memcpy(&v, body, sizeof(T));
    return v;
  }
  std::size_t wire_bytes() const { return sizeof(FrameHeader) + h.bytes; }
};

// Flow-control credits ride in every frame's header: `credits` holds the buffers of class
// 0 (low nibble) and class 1 (high nibble) the sender returns to the receiver.  A sender
// attaches what it owes on that link to each ray or report frame it sends, and sends a
// credit frame (a header alone) only when it has no frame ready for that link and a
// credit frame is due: half the buffers of a class owed (credit_frame_due).  That keeps
// the torus deadlock-free: a sender is blocked only when all `buffers` of the class are
// occupied or owed downstream, and occupied buffers always drain (the channel dependency
// graph is acyclic, docs/machine.md), so the owed count reaches the batch and goes back.
// Used by every sender (routers and workers), so both follow the same rule.
constexpr int max_credits_per_frame = 15;
inline int credit_batch(int buffers) { return buffers > 1 ? (buffers + 1) / 2 : 1; }
inline bool credit_frame_due(int owed0, int owed1, int batch) { return owed0 >= batch || owed1 >= batch; }
inline int credit_count(const FrameHeader& h, int cls) { return cls ? h.credits >> 4 : h.credits & 15; }
inline void attach_credits(int& owed0, int& owed1, FrameHeader& h) {
  const int c0 = owed0 < max_credits_per_frame ? owed0 : max_credits_per_frame;
  const int c1 = owed1 < max_credits_per_frame ? owed1 : max_credits_per_frame;
  h.credits = static_cast<std::uint8_t>(c0 | (c1 << 4));
  owed0 -= c0;
  owed1 -= c1;
}
// Credits owed and nothing else to send on the link: a credit frame `f`.
inline bool take_credit_frame(int& owed0, int& owed1, Frame& f) {
  if (owed0 <= 0 && owed1 <= 0) return false;
  f.h = FrameHeader{};
  f.h.type = FrameType::credit;
  attach_credits(owed0, owed1, f.h);
  return true;
}

}  // namespace transray::fw
