#pragma once
// A database's shape for the stats JSON (native_renderer.h DatabaseShape).
#include "render/database.h"
#include "render/native_renderer.h"

namespace transray::render {

template <class R>
DatabaseShape database_shape(const Database<R>& db) {
  DatabaseShape d;
  d.grid_res = db.grid.cells.res;
  d.grid_subregions = db.grid.cells.sub;
  d.grid_items = db.grid.cells.items.size();
  d.spheres = db.spheres.size();
  d.triangles = db.flat_end - db.sphere_end;
  d.patch_triangles = db.triangle_end - db.flat_end;
  d.cones = db.cones.size();
  d.globals = db.globals.size();
  return d;
}

}  // namespace transray::render
