// sc_spawn (the shuffling method) needs the dynamic-process API.
#define SC_INCLUDE_DYNAMIC_PROCESSES
#include "sched/schedule_perturbation.h"

#include <array>
#include <map>
#include <utility>

namespace transray::hw::sched {

namespace {
std::uint64_t g_seed = 0;
std::uint64_t g_calls = 0;
std::uint64_t g_shuffled = 0, g_dummies = 0;

// splitmix64: a well-mixed stream from (seed, call number), so each call's draw is
// independent of the last.
std::uint64_t draw() {
  std::uint64_t x = g_seed * 0x100000001b3ull + ++g_calls + 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

std::uint64_t now_ps() { return static_cast<std::uint64_t>(sc_core::sc_time_stamp().value()); }

// The held wake-ups, by (instant, random key): the method notifies each instant's in key
// order, so the draw is the order.  `fired`, if set, tells a waiter it was woken here.
struct Held {
  sc_core::sc_event* event;
  bool* fired;
};
using Book = std::multimap<std::pair<std::uint64_t, std::uint64_t>, Held>;

struct Shuffler {
  Book book;
  sc_core::sc_event due;
  std::uint64_t armed_at = ~std::uint64_t{0};

  Shuffler() {
    sc_core::sc_spawn_options o;
    o.spawn_method();
    o.dont_initialize();
    o.set_sensitivity(&due);
    sc_core::sc_spawn([this] { run(); }, "transray_schedule_shuffler", &o);
  }

  Book::iterator hold(std::uint64_t at, Held h) {
    const Book::iterator it = book.emplace(std::make_pair(at, draw()), h);
    if (at < armed_at) {
      due.cancel();
      due.notify(sc_core::sc_time::from_value(at - now_ps()));
      armed_at = at;
    }
    ++g_shuffled;
    return it;
  }

  void run() {
    const std::uint64_t now = now_ps();
    while (!book.empty() && book.begin()->first.first <= now) {
      const Held h = book.begin()->second;
      book.erase(book.begin());
      if (h.fired) *h.fired = true;
      h.event->notify();  // immediate: runnable in this evaluation phase
    }
    armed_at = ~std::uint64_t{0};
    if (!book.empty()) {
      armed_at = book.begin()->first.first;
      due.notify(sc_core::sc_time::from_value(armed_at - now));
    }
  }
};

Shuffler& shuffler() {
  // Never destroyed: its event must not outlive the simulation context at exit.
  static auto* s = new Shuffler;
  return *s;
}

constexpr std::size_t kDummies = 13;

std::array<sc_core::sc_event, kDummies>& dummies() {
  static auto* d = new std::array<sc_core::sc_event, kDummies>;
  return *d;
}
}  // namespace

namespace detail {
bool g_perturbing = false;

void shuffled_wait(const sc_core::sc_time& delay, sc_core::sc_event* or_event) {
  if (delay == sc_core::SC_ZERO_TIME) {  // a delta wait: nothing to order
    if (or_event) return sc_core::wait(delay, *or_event);
    return sc_core::wait(delay);
  }
  sc_core::sc_event mine;
  bool fired = false;
  Shuffler& s = shuffler();
  const Book::iterator it = s.hold(now_ps() + static_cast<std::uint64_t>(delay.value()), {&mine, &fired});
  if (!or_event) return sc_core::wait(mine);
  sc_core::wait(mine | *or_event);
  if (!fired) s.book.erase(it);  // woken by the other event first
}

void shuffled_notify(sc_core::sc_event& e, const sc_core::sc_time& delay) {
  if (delay == sc_core::SC_ZERO_TIME) return e.notify(delay);  // a delta notification
  shuffler().hold(now_ps() + static_cast<std::uint64_t>(delay.value()), {&e, nullptr});
}

void perturb(const sc_core::sc_time& delay) {
  std::uint64_t h = draw();
  // None to three dummies: some instants keep their heap as it was.
  for (unsigned n = h & 3; n > 0; --n) {
    h >>= 2;
    // An event keeps only the earlier of two pending notifications, so cancel first: the
    // old entry stays in the heap (cancelled) and the new one goes in.
    sc_core::sc_event& e = dummies()[h % kDummies];
    e.cancel();
    e.notify(delay);
    ++g_dummies;
  }
}
}  // namespace detail

void set_perturbation_seed(std::uint64_t seed) {
  g_seed = seed;
  detail::g_perturbing = seed != 0;
  if (detail::g_perturbing) {
    shuffler();
    dummies();
  }
}

std::uint64_t perturbation_seed() { return g_seed; }
std::uint64_t shuffled_wakeups() { return g_shuffled; }
std::uint64_t dummy_notifications() { return g_dummies; }

}  // namespace transray::hw::sched
