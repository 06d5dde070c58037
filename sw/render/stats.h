#pragma once
// Ray statistics of a render: integer counters only, so the sum over threads or
// processors is exact and independent of order (the simulated machine must report the
// same numbers as the native renderer).
#include <cstdint>

#include "rt/op_counts.h"

namespace transray::render {

struct RayStats {
  std::uint64_t eye = 0, eye_hits = 0;
  std::uint64_t shadow = 0, shadow_blocked = 0;
  std::uint64_t reflected = 0, reflected_hits = 0;
  std::uint64_t refracted = 0, refracted_hits = 0;
  std::uint64_t total_internal_reflections = 0;  // refracted rays sent the mirror way
  std::uint64_t intersection_tests = 0;          // ray/primitive tests after the mailbox
  std::uint64_t sphere_tests = 0, triangle_tests = 0, cone_tests = 0;
  std::uint64_t sphere_hits = 0, triangle_hits = 0, cone_hits = 0;  // tests that hit
  std::uint64_t global_tests = 0;                // tests against global primitives (in the above)
  std::uint64_t mailbox_skips = 0;               // cell items skipped as already tested
  std::uint64_t highlights = 0;                  // Phong terms evaluated (pow)
  std::uint64_t processed = 0;                   // process() calls (DDA resumes)
  std::uint64_t prepared = 0;                    // prepare_ray calls
  std::uint64_t light_samples = 0;               // lights considered at shaded hits
  std::uint64_t shaded[3] = {0, 0, 0};           // shaded hits on spheres, triangles, cones
  std::uint64_t cells_visited = 0;               // DDA steps into a cell (incl. empty)
  std::uint64_t subregion_entries = 0;           // mailbox resets (entries into a sub-region)
  std::uint64_t contributions = 0;               // (slot, rgb) contributions emitted
  std::uint64_t spawn_normals = 0;               // hits whose normal was normalised for spawning
  std::uint64_t coverage_checks = 0;             // eye rays looked up in the eye coverage
  std::uint64_t eye_culled = 0;                  // of those, finished without entering the grid
  // Shadow cache (shadow_cache.h), all 0 without it: shadow rays that looked, found a
  // blocker to test (in the *_tests above), were blocked by it; blockers stored.
  std::uint64_t shadow_cache_lookups = 0, shadow_cache_tests = 0, shadow_cache_hits = 0;
  std::uint64_t shadow_cache_stores = 0;
  rt::OpCounts ops;                              // charged kernel costs

  RayStats& operator+=(const RayStats& o) {
    eye += o.eye; eye_hits += o.eye_hits;
    shadow += o.shadow; shadow_blocked += o.shadow_blocked;
    reflected += o.reflected; reflected_hits += o.reflected_hits;
    refracted += o.refracted; refracted_hits += o.refracted_hits;
    total_internal_reflections += o.total_internal_reflections;
    intersection_tests += o.intersection_tests;
    sphere_tests += o.sphere_tests; triangle_tests += o.triangle_tests; cone_tests += o.cone_tests;
    sphere_hits += o.sphere_hits; triangle_hits += o.triangle_hits; cone_hits += o.cone_hits;
    global_tests += o.global_tests;
    mailbox_skips += o.mailbox_skips;
    highlights += o.highlights;
    processed += o.processed;
    prepared += o.prepared;
    light_samples += o.light_samples;
    for (int i = 0; i < 3; ++i) shaded[i] += o.shaded[i];
    cells_visited += o.cells_visited;
    subregion_entries += o.subregion_entries;
    contributions += o.contributions;
    spawn_normals += o.spawn_normals;
    coverage_checks += o.coverage_checks;
    eye_culled += o.eye_culled;
    shadow_cache_lookups += o.shadow_cache_lookups;
    shadow_cache_tests += o.shadow_cache_tests;
    shadow_cache_hits += o.shadow_cache_hits;
    shadow_cache_stores += o.shadow_cache_stores;
    ops += o.ops;
    return *this;
  }
  std::uint64_t total_rays() const { return eye + shadow + reflected + refracted; }
};

// a - b, field by field: the work between two snapshots of one processor's counters
// (the firmware charges each kernel step's difference).
inline RayStats operator-(const RayStats& a, const RayStats& b) {
  RayStats d;
  d.eye = a.eye - b.eye; d.eye_hits = a.eye_hits - b.eye_hits;
  d.shadow = a.shadow - b.shadow; d.shadow_blocked = a.shadow_blocked - b.shadow_blocked;
  d.reflected = a.reflected - b.reflected; d.reflected_hits = a.reflected_hits - b.reflected_hits;
  d.refracted = a.refracted - b.refracted; d.refracted_hits = a.refracted_hits - b.refracted_hits;
  d.total_internal_reflections = a.total_internal_reflections - b.total_internal_reflections;
  d.intersection_tests = a.intersection_tests - b.intersection_tests;
  d.sphere_tests = a.sphere_tests - b.sphere_tests;
  d.triangle_tests = a.triangle_tests - b.triangle_tests;
  d.cone_tests = a.cone_tests - b.cone_tests;
  d.sphere_hits = a.sphere_hits - b.sphere_hits;
  d.triangle_hits = a.triangle_hits - b.triangle_hits;
  d.cone_hits = a.cone_hits - b.cone_hits;
  d.global_tests = a.global_tests - b.global_tests;
  d.mailbox_skips = a.mailbox_skips - b.mailbox_skips;
  d.highlights = a.highlights - b.highlights;
  d.processed = a.processed - b.processed;
  d.prepared = a.prepared - b.prepared;
  d.light_samples = a.light_samples - b.light_samples;
  for (int i = 0; i < 3; ++i) d.shaded[i] = a.shaded[i] - b.shaded[i];
  d.cells_visited = a.cells_visited - b.cells_visited;
  d.subregion_entries = a.subregion_entries - b.subregion_entries;
  d.contributions = a.contributions - b.contributions;
  d.spawn_normals = a.spawn_normals - b.spawn_normals;
  d.coverage_checks = a.coverage_checks - b.coverage_checks;
  d.eye_culled = a.eye_culled - b.eye_culled;
  d.shadow_cache_lookups = a.shadow_cache_lookups - b.shadow_cache_lookups;
  d.shadow_cache_tests = a.shadow_cache_tests - b.shadow_cache_tests;
  d.shadow_cache_hits = a.shadow_cache_hits - b.shadow_cache_hits;
  d.shadow_cache_stores = a.shadow_cache_stores - b.shadow_cache_stores;
  for (std::size_t i = 0; i < rt::op_count; ++i) d.ops.n[i] = a.ops.n[i] - b.ops.n[i];
  return d;
}

bool operator==(const RayStats& a, const RayStats& b);

}  // namespace transray::render
