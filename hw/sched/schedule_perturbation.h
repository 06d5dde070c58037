#pragma once
// Schedule perturbation: a check that the machine's results do not depend on the order in
// which SystemC runs processes that are due at one instant (`debug.schedule_perturbation`;
// docs/machine.md "Order independence").
//
// IEEE 1666 leaves that order unspecified.  SystemC 2.3.4 takes the timed notifications of
// one instant from a binary heap whose order among equal times follows the heap's
// insertion history, and the processes they wake run in that order (and wake others in
// theirs).  A model that reads shared state in whatever order its writers happened to run
// gives other results when that history changes, e.g. after an unrelated model adds one
// timed event: a bug that no single run shows.
//
// The models make their timed waits and (uncancelled) timed notifications through wait()
// and notify() below.  Off (seed 0, the default) these are SystemC's own, behind one test
// of a flag.  With a seed, the wake-ups are held by one method instead, which at each
// instant notifies the ones due then, immediately and in an order shuffled by the seed:
// the same processes run in the same evaluation phase (the same delta cycle, so the same
// sc_delta_count()), in another order.  Notifications a model may cancel stay SystemC's;
// perturb_before_timed() then adds dummy notifications for the same instant, which
// change the heap's order around them.
#include <cstdint>

#include <systemc>

namespace transray::hw::sched {

namespace detail {
extern bool g_perturbing;
void shuffled_wait(const sc_core::sc_time& delay, sc_core::sc_event* or_event);
void shuffled_notify(sc_core::sc_event& e, const sc_core::sc_time& delay);
void perturb(const sc_core::sc_time& delay);
}  // namespace detail

// Seed 0 turns it off.  Set before the simulation starts.
void set_perturbation_seed(std::uint64_t seed);
std::uint64_t perturbation_seed();
// What the perturbation did so far (a test that it ran): wake-ups it released in a
// shuffled order, and dummy notifications it made.
std::uint64_t shuffled_wakeups();
std::uint64_t dummy_notifications();

// sc_core::wait(delay), from a thread.
inline void wait(const sc_core::sc_time& delay) {
  if (__builtin_expect(detail::g_perturbing, 0)) return detail::shuffled_wait(delay, nullptr);
  sc_core::wait(delay);
}
// sc_core::wait(delay, e): until `e` or the timeout, whichever is first.
inline void wait(const sc_core::sc_time& delay, sc_core::sc_event& e) {
  if (__builtin_expect(detail::g_perturbing, 0)) return detail::shuffled_wait(delay, &e);
  sc_core::wait(delay, e);
}
// e.notify(delay) for a notification nobody cancels, on an event with no other pending
// (held ones are not merged as SystemC merges two pending notifications of one event).
inline void notify(sc_core::sc_event& e, const sc_core::sc_time& delay) {
  if (__builtin_expect(detail::g_perturbing, 0)) return detail::shuffled_notify(e, delay);
  e.notify(delay);
}
// Before a timed notification `delay` from now that may be cancelled.
inline void perturb_before_timed(const sc_core::sc_time& delay) {
  if (__builtin_expect(detail::g_perturbing, 0)) detail::perturb(delay);
}

}  // namespace transray::hw::sched
