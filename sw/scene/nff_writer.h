#pragma once
// NFF writer: a Scene back to text that read_nff_* reads to the same scene (numbers
// are written in the shortest form that round-trips exactly).  gen-scene uses it.
#include <ostream>
#include <string>

#include "scene/scene.h"

namespace transray::scene {

// `comment` (may hold several lines) is written first as '#' lines.  Primitives are
// written spheres, cones, then polygons, each in scene order, with an 'f' line whenever
// the material changes; material indices are therefore not preserved, values are.
void write_nff(std::ostream& os, const Scene& scene, const std::string& comment = "");
std::string nff_string(const Scene& scene, const std::string& comment = "");

// Writes `content` to a temporary file next to `path` and renames it into place, so a
// reader never sees half a file.  Throws std::runtime_error naming the path on failure.
void write_file_atomically(const std::string& path, const std::string& content);

}  // namespace transray::scene
