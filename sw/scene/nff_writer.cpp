// NFF writer.  std::to_chars gives the shortest decimal that reads back to the same
// double, so write -> read is exact and a generated file is byte-stable.
#include "scene/nff_writer.h"

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

namespace transray::scene {

namespace {

void num(std::ostream& os, double v) {
  if (v == 0) v = 0;  // no "-0" in files
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  os.write(buf, r.ptr - buf);
}

void vec(std::ostream& os, const dvec3& v) {
  num(os, v.x);
  os << ' ';
  num(os, v.y);
  os << ' ';
  num(os, v.z);
}

}  // namespace

void write_nff(std::ostream& os, const Scene& scene, const std::string& comment) {
  if (!comment.empty()) {
    std::istringstream lines(comment);
    for (std::string line; std::getline(lines, line);) os << "# " << line << '\n';
  }
  const Camera& c = scene.camera;
  os << "v\nfrom ";
  vec(os, c.from);
  os << "\nat ";
  vec(os, c.at);
  os << "\nup ";
  vec(os, c.up);
  os << "\nangle ";
  num(os, c.angle_deg);
  os << "\nhither ";
  num(os, c.hither);
  os << "\nresolution " << c.xres << ' ' << c.yres << "\nb ";
  vec(os, scene.background);
  os << '\n';
  for (const Light& l : scene.lights) {
    os << "l ";
    vec(os, l.position);
    if (l.has_colour) {
      os << ' ';
      vec(os, l.colour);
    }
    os << '\n';
  }
  long current = -1;
  auto material = [&](std::uint32_t m) {
    if (static_cast<long>(m) == current) return;
    current = m;
    const Material& f = scene.materials.at(m);
    os << "f ";
    vec(os, f.colour);
    for (double v : {f.kd, f.ks, f.shine, f.t, f.ior}) {
      os << ' ';
      num(os, v);
    }
    os << '\n';
  };
  for (const Sphere& s : scene.spheres) {
    material(s.material);
    os << "s ";
    vec(os, s.centre);
    os << ' ';
    num(os, s.radius);
    os << '\n';
  }
  for (const Cone& k : scene.cones) {
    material(k.material);
    os << "c\n";
    vec(os, k.base);
    os << ' ';
    num(os, k.base_radius);
    os << '\n';
    vec(os, k.apex);
    os << ' ';
    num(os, k.apex_radius);
    os << '\n';
  }
  for (const Polygon& p : scene.polygons) {
    material(p.material);
    const bool normals = !p.normals.empty();
    os << (normals ? "pp " : "p ") << p.vertices.size() << '\n';
    for (std::size_t i = 0; i < p.vertices.size(); ++i) {
      vec(os, p.vertices[i]);
      if (normals) {
        os << ' ';
        vec(os, p.normals.at(i));
      }
      os << '\n';
    }
  }
}

std::string nff_string(const Scene& scene, const std::string& comment) {
  std::ostringstream os;
  write_nff(os, scene, comment);
  return os.str();
}

void write_file_atomically(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error(path + ": cannot create " + tmp + ": " + std::strerror(errno));
  const bool ok = std::fwrite(content.data(), 1, content.size(), f) == content.size();
  const int err = errno;
  if (std::fclose(f) != 0 || !ok) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": write failed: " + std::strerror(ok ? errno : err));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot rename into place: " + std::strerror(e));
  }
}

}  // namespace transray::scene
