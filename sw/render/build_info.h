#pragma once
// What built this program (generated at build time by cmake/build_info.cmake): the
// project version and the source tree's `git describe` (a "-dirty" suffix when the tree
// had uncommitted changes; "unknown" outside a git checkout).  Every stats JSON carries
// them (key `build`), so a table of results says which simulator made each row.
namespace transray::render {
const char* build_version();
const char* build_commit();
}  // namespace transray::render
