// NFF reader.  The file is one token stream: line breaks carry no meaning (SPD writes a
// cone on one line, NFF.TXT on three), so the parser asks for "the next number" and
// the lexer alone knows about lines, columns and comments.  Hand-rolled on a string
// held in memory with std::from_chars: gears.nff (1.3 MB) reads in milliseconds.
#include "scene/nff_reader.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string_view>

#include <glm/geometric.hpp>

#include "scene/polygon_area.h"

namespace transray::scene {

namespace {
std::string format_error(const std::string& file, int line, int column, const std::string& m) {
  std::string s = file;
  if (line > 0) s += ":" + std::to_string(line) + ":" + std::to_string(column);
  return s + ": error: " + m;
}
}  // namespace

NffError::NffError(std::string file, int line, int column, const std::string& message)
    : std::runtime_error(format_error(file, line, column, message)),
      file_(std::move(file)),
      message_(message),
      line_(line),
      column_(column) {}

dvec3 polygon_area_vector(const std::vector<dvec3>& v) {
  dvec3 n{0, 0, 0};
  for (std::size_t i = 1; i + 1 < v.size(); ++i) n += glm::cross(v[i] - v[0], v[i + 1] - v[0]);
  return n;
}

bool polygon_is_degenerate(const std::vector<dvec3>& v) {
  if (v.size() < 3) return true;
  dvec3 lo = v[0], hi = v[0];
  for (const dvec3& p : v) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const dvec3 e = hi - lo;
  const double extent = std::max({e.x, e.y, e.z});
  const double area2 = glm::length(polygon_area_vector(v));
  return !(area2 > 1e-12 * extent * extent);
}

namespace {

// Limits that catch corrupt files before they cost memory or time.
constexpr long long kMaxResolution = 65536;           // per axis
constexpr long long kMaxPixels = 1LL << 28;           // 16384 x 16384
constexpr double kParallelSine = 1e-9;                // |up x dir| below this: parallel

struct Token {
  std::string_view text;  // empty at end of file
  int line = 0, column = 0;
  bool eof() const { return text.empty(); }
};

class Lexer {
 public:
  explicit Lexer(std::string_view src) : src_(src) { scan(); }

  const Token& peek() const { return look_; }
  Token next() {
    Token t = look_;
    scan();
    return t;
  }
  // Bytes after the lookahead token starts (or from end of the consumed ones): each
  // further token needs at least one byte and one separator.
  std::size_t max_tokens_left() const {
    const std::size_t from = look_.eof() ? src_.size() : static_cast<std::size_t>(look_.text.data() - src_.data());
    return (src_.size() - from + 1) / 2;
  }

 private:
  static bool space(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
  }
  void scan() {
    while (pos_ < src_.size()) {
      const char c = src_[pos_];
      if (c == '\n') {
        ++line_;
        col_ = 1;
        ++pos_;
      } else if (space(c)) {
        ++col_;
        ++pos_;
      } else if (c == '#') {  // comment to end of line (the newline is kept)
        while (pos_ < src_.size() && src_[pos_] != '\n') ++pos_;
      } else {
        break;
      }
    }
    look_.line = line_;
    look_.column = col_;
    const std::size_t start = pos_;
    while (pos_ < src_.size() && !space(src_[pos_]) && src_[pos_] != '#') ++pos_;
    col_ += static_cast<int>(pos_ - start);
    look_.text = src_.substr(start, pos_ - start);
  }

  std::string_view src_;
  std::size_t pos_ = 0;
  int line_ = 1, col_ = 1;
  Token look_;
};

// A token as it appears in a message: quoted, shortened, control bytes escaped.
std::string shown(const Token& t) {
  if (t.eof()) return "end of file";
  std::string s = "'";
  const std::size_t n = std::min<std::size_t>(t.text.size(), 40);
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(t.text[i]);
    if (c < 32 || c >= 127) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      s += buf;
    } else {
      s += static_cast<char>(c);
    }
  }
  if (t.text.size() > n) s += "...";
  return s + "'";
}

bool starts_with_ci(std::string_view s, const char* p) {
  const std::size_t n = std::strlen(p);
  if (s.size() < n) return false;
  for (std::size_t i = 0; i < n; ++i)
    if (std::tolower(static_cast<unsigned char>(s[i])) != p[i]) return false;
  return true;
}

// Could this token be meant as a number (so a light's optional colour follows, or a
// message can say "too many numbers")?  nan/inf count, so they are reported as such.
bool looks_numeric(std::string_view s) {
  if (s.empty()) return false;
  std::string_view u = s;
  if (u[0] == '+' || u[0] == '-') u.remove_prefix(1);
  if (u.empty()) return false;
  const char c = u[0];
  return (c >= '0' && c <= '9') || c == '.' || starts_with_ci(u, "nan") || starts_with_ci(u, "inf");
}

// Names a value in messages without building strings on the fast path.
struct What {
  const char* thing;          // "sphere radius", "polygon vertex"
  long index = -1;            // vertex number (1-based) or -1
  const char* part = nullptr; // "x", "ny", ...
  std::string str() const {
    std::string s = thing;
    if (index >= 0) s += " " + std::to_string(index);
    if (part) s += std::string(" ") + part;
    return s;
  }
};

const char* const kXyz[3] = {"x", "y", "z"};
const char* const kNxyz[3] = {"nx", "ny", "nz"};
const char* const kRgb[3] = {"r", "g", "b"};

class Parser {
 public:
  Parser(std::string_view text, std::string file) : lex_(text), file_(std::move(file)) {
    scene_.source = file_;
  }

  Scene run() {
    while (!lex_.peek().eof()) statement();
    if (!have_view_) {
      const Token& e = lex_.peek();
      fail(e, "no 'v' block: an NFF scene needs a viewpoint "
              "(v from x y z at x y z up x y z angle a hither h resolution w h)");
    }
    return std::move(scene_);
  }

 private:
  [[noreturn]] void fail(const Token& t, const std::string& message) const {
    throw NffError(file_, t.line, t.column, message);
  }
  static std::string at(const Token& t) {
    return std::to_string(t.line) + ":" + std::to_string(t.column);
  }

  double number(const What& w) { return number(w, lex_.next()); }
  double number(const What& w, const Token& t) {
    if (t.eof()) fail(t, "expected a number for " + w.str() + ", got end of file");
    const char* b = t.text.data();
    const char* e = b + t.text.size();
    if (*b == '+' && e - b > 1 && b[1] != '-' && b[1] != '+') ++b;  // from_chars rejects '+'
    double v = 0;
    auto r = std::from_chars(b, e, v, std::chars_format::general);
    if (r.ec == std::errc::invalid_argument || r.ptr != e)
      fail(t, "expected a number for " + w.str() + ", got " + shown(t));
    if (r.ec == std::errc::result_out_of_range) {
      // Underflow (1e-400) is a legal zero; overflow (1e999) is not a finite number.
      const std::string copy(b, e);
      v = std::strtod(copy.c_str(), nullptr);
    }
    if (!std::isfinite(v))
      fail(t, "expected a finite number for " + w.str() + ", got " + shown(t));
    return v;
  }
  long long integer(const What& w, const Token& t) {
    if (t.eof()) fail(t, "expected an integer for " + w.str() + ", got end of file");
    const char* b = t.text.data();
    const char* e = b + t.text.size();
    if (*b == '+' && e - b > 1 && b[1] != '-' && b[1] != '+') ++b;
    long long v = 0;
    auto r = std::from_chars(b, e, v);
    if (r.ec == std::errc::result_out_of_range && r.ptr == e)
      fail(t, "integer " + shown(t) + " for " + w.str() + " is out of range");
    if (r.ec != std::errc() || r.ptr != e)
      fail(t, "expected an integer for " + w.str() + ", got " + shown(t));
    return v;
  }
  dvec3 vec3(const char* thing, long index = -1, const char* const* parts = kXyz) {
    dvec3 p;
    for (int i = 0; i < 3; ++i) p[i] = number({thing, index, parts[i]});
    return p;
  }
  // A colour: finite, non-negative components.
  dvec3 colour(const char* thing) {
    dvec3 c;
    for (int i = 0; i < 3; ++i) {
      const Token t = lex_.next();
      const What w{thing, -1, kRgb[i]};
      c[i] = number(w, t);
      if (c[i] < 0) fail(t, w.str() + " must be >= 0, got " + shown(t));
    }
    return c;
  }
  double non_negative(const char* thing) {
    const Token t = lex_.next();
    const double v = number({thing}, t);
    if (v < 0) fail(t, std::string(thing) + " must be >= 0, got " + shown(t));
    return v;
  }

  void statement() {
    const Token k = lex_.next();
    const std::string_view s = k.text;
    if (s == "v") return view(k);
    if (s == "b") {
      scene_.background = colour("background colour");
      return;
    }
    if (s == "l") return light();
    if (s == "f") return material();
    if (s == "s") return sphere(k);
    if (s == "c") return cone(k);
    if (s == "p") return polygon(k, false);
    if (s == "pp") return polygon(k, true);
    if (s == "from" || s == "at" || s == "up" || s == "angle" || s == "hither" || s == "resolution")
      fail(k, "'" + std::string(s) + "' outside a 'v' block (a 'v' block is: v from at up angle hither resolution)");
    if (looks_numeric(s))
      fail(k, "expected a keyword (v b l f c s p pp), got the number " + shown(k) +
                  (last_.eof() ? std::string() :
                   ": too many numbers after '" + std::string(last_.text) + "' at " + at(last_)));
    fail(k, "unknown keyword " + shown(k) + " (expected one of v b l f c s p pp, or # for a comment)");
  }

  void view(const Token& v) {
    if (have_view_) fail(v, "a second 'v' block (the first is at " + at(view_token_) + ")");
    have_view_ = true;
    view_token_ = v;
    last_ = v;
    static const char* const names[6] = {"from", "at", "up", "angle", "hither", "resolution"};
    Token seen[6];
    Camera& cam = scene_.camera;
    Token angle_value, xres_value, yres_value, hither_value;
    long long xres = 0, yres = 0;
    for (;;) {
      const Token& p = lex_.peek();
      int which = -1;
      for (int i = 0; i < 6; ++i)
        if (p.text == names[i]) which = i;
      if (which < 0) break;
      const Token k = lex_.next();
      if (!seen[which].eof())
        fail(k, "'" + std::string(names[which]) + "' given twice in the 'v' block (first at " +
                    at(seen[which]) + ")");
      seen[which] = k;
      switch (which) {
        case 0: cam.from = vec3("camera from"); break;
        case 1: cam.at = vec3("camera at"); break;
        case 2: cam.up = vec3("camera up"); break;
        case 3:
          angle_value = lex_.next();
          cam.angle_deg = number({"camera angle"}, angle_value);
          break;
        case 4:
          hither_value = lex_.next();
          cam.hither = number({"camera hither"}, hither_value);
          break;
        case 5:
          xres_value = lex_.next();
          xres = integer({"resolution width"}, xres_value);
          yres_value = lex_.next();
          yres = integer({"resolution height"}, yres_value);
          break;
      }
    }
    // hither may be left out (default 1e-3); the rest define the view.
    for (int i : {0, 1, 2, 3, 5})
      if (seen[i].eof())
        fail(lex_.peek(), "expected '" + std::string(names[i]) + "' in the 'v' block at " + at(v) +
                              ", got " + shown(lex_.peek()));
    const dvec3 dir = cam.at - cam.from;
    if (dir == dvec3(0)) fail(seen[1], "camera 'at' equals 'from': no view direction");
    if (cam.up == dvec3(0)) fail(seen[2], "camera 'up' is the zero vector");
    // Scaled by the largest component first, so 1e300 or 1e-300 coordinates do not
    // overflow or underflow the lengths.
    auto unit = [](const dvec3& v) {
      const dvec3 s = v / std::max({std::fabs(v.x), std::fabs(v.y), std::fabs(v.z)});
      return s / glm::length(s);
    };
    const dvec3 d = dir / std::max({std::fabs(dir.x), std::fabs(dir.y), std::fabs(dir.z)});
    if (!std::isfinite(d.x + d.y + d.z))  // at - from overflowed
      fail(seen[1], "camera 'at' - 'from' overflows: coordinates too large");
    if (glm::length(glm::cross(unit(cam.up), unit(d))) < kParallelSine)
      fail(seen[2], "camera 'up' is parallel to the view direction (at - from)");
    if (!(cam.angle_deg > 0 && cam.angle_deg < 180))
      fail(angle_value, "camera angle must be > 0 and < 180 degrees, got " + shown(angle_value));
    if (cam.hither < 0) fail(hither_value, "camera hither must be >= 0, got " + shown(hither_value));
    if (xres < 1) fail(xres_value, "resolution width must be >= 1, got " + shown(xres_value));
    if (yres < 1) fail(yres_value, "resolution height must be >= 1, got " + shown(yres_value));
    if (xres > kMaxResolution)
      fail(xres_value, "resolution width " + shown(xres_value) + " exceeds the maximum " + std::to_string(kMaxResolution));
    if (yres > kMaxResolution)
      fail(yres_value, "resolution height " + shown(yres_value) + " exceeds the maximum " + std::to_string(kMaxResolution));
    if (xres * yres > kMaxPixels)
      fail(xres_value, "resolution " + std::to_string(xres) + "x" + std::to_string(yres) +
                           " exceeds the maximum of " + std::to_string(kMaxPixels) + " pixels");
    cam.xres = static_cast<int>(xres);
    cam.yres = static_cast<int>(yres);
  }

  void light() {
    Light l;
    l.position = vec3("light position");
    if (looks_numeric(lex_.peek().text)) {
      l.colour = colour("light colour");
      l.has_colour = true;
    }
    scene_.lights.push_back(l);
  }

  void material() {
    Material m;
    m.colour = colour("material colour");
    m.kd = non_negative("material Kd");
    m.ks = non_negative("material Ks");
    m.shine = non_negative("material Shine");
    m.t = non_negative("material T");
    const Token it = lex_.next();
    m.ior = number({"material index of refraction"}, it);
    // SPD writes ior 0 on opaque surfaces (gears); only a transmitting one needs ior > 0.
    if (m.t > 0 && !(m.ior > 0))
      fail(it, "index of refraction must be > 0 for a material with T > 0, got " + shown(it));
    if (m.ior < 0) fail(it, "index of refraction must be >= 0, got " + shown(it));
    scene_.materials.push_back(m);
    have_material_ = true;
  }

  std::uint32_t current_material(const Token& k) const {
    if (!have_material_)
      fail(k, "'" + std::string(k.text) + "' before any 'f': a primitive needs a material "
              "(f r g b Kd Ks Shine T ior)");
    return static_cast<std::uint32_t>(scene_.materials.size() - 1);
  }

  void sphere(const Token& k) {
    last_ = k;
    Sphere s;
    s.material = current_material(k);
    s.centre = vec3("sphere centre");
    const Token rt = lex_.next();
    s.radius = number({"sphere radius"}, rt);
    if (!(s.radius > 0)) fail(rt, "sphere radius must be > 0, got " + shown(rt));
    scene_.spheres.push_back(s);
  }

  void cone(const Token& k) {
    last_ = k;
    Cone c;
    c.material = current_material(k);
    c.base = vec3("cone base");
    c.base_radius = std::fabs(number({"cone base radius"}));
    const Token apex = lex_.peek();
    c.apex = vec3("cone apex");
    const Token ar = lex_.next();
    c.apex_radius = std::fabs(number({"cone apex radius"}, ar));
    if (c.base == c.apex) fail(apex, "cone apex equals its base: no axis");
    if (c.base_radius == 0 && c.apex_radius == 0) fail(ar, "cone has both radii zero");
    scene_.cones.push_back(c);
  }

  void polygon(const Token& k, bool with_normals) {
    last_ = k;
    const char* what = with_normals ? "patch" : "polygon";
    Polygon poly;
    poly.material = current_material(k);
    const Token ct = lex_.next();
    const long long n = integer({with_normals ? "patch vertex count" : "polygon vertex count"}, ct);
    if (n < 3)
      fail(ct, std::string(what) + " needs at least 3 vertices, got " + shown(ct));
    const long long per = with_normals ? 6 : 3;
    // A corrupt count must not reserve a billion vertices: reserve no more than the rest
    // of the file can hold, and read on; the stream then runs out (or meets a keyword)
    // where the file really ends, and the message says the count was impossible.
    const long long room = static_cast<long long>(lex_.max_tokens_left() / per);
    poly.vertices.reserve(static_cast<std::size_t>(std::min(n, room)));
    if (with_normals) poly.normals.reserve(static_cast<std::size_t>(std::min(n, room)));
    const char* vname = with_normals ? "patch vertex" : "polygon vertex";
    const char* nname = "patch normal";
    try {
      for (long long i = 0; i < n; ++i) {
        poly.vertices.push_back(vec3(vname, static_cast<long>(i + 1)));
        if (with_normals) {
          const Token nt = lex_.peek();
          const dvec3 nv = vec3(nname, static_cast<long>(i + 1), kNxyz);
          if (nv == dvec3(0)) fail(nt, "patch normal " + std::to_string(i + 1) + " is the zero vector");
          poly.normals.push_back(nv);
        }
      }
    } catch (const NffError& e) {
      if (n <= room) throw;
      throw NffError(e.file(), e.line(), e.column(),
                     e.message() + " (the " + what + " vertex count " + shown(ct) + " at " + at(ct) +
                         " is more than the rest of the file can hold)");
    }
    if (polygon_is_degenerate(poly.vertices)) ++scene_.degenerate_polygons;
    scene_.polygons.push_back(std::move(poly));
  }

  Lexer lex_;
  std::string file_;
  Scene scene_;
  bool have_view_ = false, have_material_ = false;
  Token view_token_, last_;
};

}  // namespace

Scene read_nff_string(const std::string& text, const std::string& name) {
  return Parser(text, name).run();
}

Scene read_nff_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw NffError(path, 0, 0, "is a directory, expected an NFF scene file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw NffError(path, 0, 0, std::string("cannot open scene file: ") + std::strerror(errno));
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) throw NffError(path, 0, 0, "read error");
  return read_nff_string(buf.str(), path);
}

}  // namespace transray::scene
