#include "render/output.h"

#include <png.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace transray::render {

namespace {
std::string temp_name(const std::string& path) {
  return path + ".tmp." + std::to_string(::getpid());
}

void commit(const std::string& tmp, const std::string& path) {
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(path + ": cannot write: " + ec.message());
  }
}

struct PngWriteGuard {
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~PngWriteGuard() { png_destroy_write_struct(&png, &info); }
};
struct PngReadGuard {
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~PngReadGuard() { png_destroy_read_struct(&png, &info, nullptr); }
};

bool size_matches(int width, int height, const std::vector<std::uint8_t>& rgb) {
  return width >= 1 && height >= 1 && rgb.size() == static_cast<std::size_t>(width) * height * 3;
}

// The PNG of 8-bit RGB rows, in memory (the one encoder: files and embedded figures).
std::vector<std::uint8_t> png_bytes(int width, int height, const std::vector<std::uint8_t>& rgb) {
  std::vector<std::uint8_t> out;
  auto put = [](png_structp png, png_bytep data, png_size_t n) {
    auto* v = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
    v->insert(v->end(), data, data + n);
  };
  volatile bool ok = false;  // set after setjmp
  {
    PngWriteGuard g;
    g.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    if (g.png) g.info = png_create_info_struct(g.png);
    if (g.png && g.info && !setjmp(png_jmpbuf(g.png))) {
      png_set_write_fn(g.png, &out, put, nullptr);
      png_set_IHDR(g.png, g.info, width, height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                   PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
      png_write_info(g.png, g.info);
      for (int y = 0; y < height; ++y)
        png_write_row(g.png, const_cast<png_bytep>(rgb.data() + static_cast<std::size_t>(y) * width * 3));
      png_write_end(g.png, nullptr);
      ok = true;
    }
  }
  if (!ok) throw std::runtime_error("libpng could not encode the image");
  return out;
}

// Writes `n` bytes to `path`'s temporary name and returns that name (the caller commits it).
std::string stage_bytes(const std::string& path, const char* data, std::size_t n) {
  const std::string tmp = temp_name(path);
  {
    std::ofstream os(tmp, std::ios::binary);
    if (!os) throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
    os.write(data, static_cast<std::streamsize>(n));
    os.close();
    if (!os) {
      std::remove(tmp.c_str());
      throw std::runtime_error(path + ": cannot write");
    }
  }
  return tmp;
}

std::string stage_png(const std::string& path, int width, int height, const std::vector<std::uint8_t>& rgb) {
  if (!size_matches(width, height, rgb)) throw std::runtime_error(path + ": image size does not match its pixels");
  std::vector<std::uint8_t> png;
  try {
    png = png_bytes(width, height, rgb);
  } catch (const std::runtime_error&) {
    throw std::runtime_error(path + ": cannot write PNG");
  }
  return stage_bytes(path, reinterpret_cast<const char*>(png.data()), png.size());
}

std::string stage_text(const std::string& path, const std::string& text) {
  return stage_bytes(path, text.data(), text.size());
}

std::string stage_json(const std::string& path, const nlohmann::json& j) { return stage_text(path, j.dump(2) + "\n"); }
}  // namespace

std::vector<std::uint8_t> encode_png(int width, int height, const std::vector<std::uint8_t>& rgb) {
  if (!size_matches(width, height, rgb)) throw std::runtime_error("encode_png: image size does not match its pixels");
  return png_bytes(width, height, rgb);
}

void write_png(const std::string& path, int width, int height, const std::vector<std::uint8_t>& rgb) {
  commit(stage_png(path, width, height, rgb), path);
}

void write_json(const std::string& path, const nlohmann::json& j) { commit(stage_json(path, j), path); }

std::string xml_escaped(const std::string& text) {
  std::string o;
  for (char c : text) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

void write_image_and_stats(const std::string& png_path, int width, int height, const std::vector<std::uint8_t>& rgb,
                           const std::string& stats_path, const nlohmann::json& stats,
                           const std::vector<TextOutput>& extra) {
  // The one rename that could fail once another has happened: onto a folder.
  std::vector<const std::string*> targets{&png_path, &stats_path};
  for (const TextOutput& e : extra) targets.push_back(&e.path);
  for (const std::string* p : targets)
    if (!p->empty() && std::filesystem::is_directory(*p)) throw std::runtime_error(*p + ": cannot write: is a directory");
  std::vector<std::pair<std::string, std::string>> staged;  // temporary, target
  try {
    staged.emplace_back(stage_png(png_path, width, height, rgb), png_path);
    if (!stats_path.empty()) staged.emplace_back(stage_json(stats_path, stats), stats_path);
    for (const TextOutput& e : extra) staged.emplace_back(stage_text(e.path, e.content), e.path);
  } catch (...) {
    for (const auto& s : staged) std::remove(s.first.c_str());
    throw;
  }
  detail::commit_all(staged, [](const std::string& from, const std::string& to, std::error_code& ec) {
    std::filesystem::rename(from, to, ec);
  });
}

void detail::commit_all(const std::vector<std::pair<std::string, std::string>>& staged, const Rename& rename) {
  struct Placed {
    std::string target, backup;  // backup empty: the target did not exist
  };
  std::vector<Placed> placed;
  // Every target back as it was, every temporary gone (those placed are already moved).
  auto undo = [&] {
    std::error_code ec;
    for (auto it = placed.rbegin(); it != placed.rend(); ++it) {
      std::filesystem::remove(it->target, ec);
      if (!it->backup.empty()) rename(it->backup, it->target, ec);
    }
    for (const auto& s : staged) std::filesystem::remove(s.first, ec);
  };
  for (std::size_t i = staged.size(); i-- > 0;) {
    const std::string& tmp = staged[i].first;
    const std::string& target = staged[i].second;
    std::error_code ec;
    Placed p{target, {}};
    if (std::filesystem::exists(target, ec)) {
      p.backup = target + ".old." + std::to_string(::getpid());
      rename(target, p.backup, ec);
      if (ec) {
        undo();
        throw std::runtime_error(target + ": cannot write: " + ec.message());
      }
    }
    rename(tmp, target, ec);
    if (ec) {
      std::error_code back;
      if (!p.backup.empty()) rename(p.backup, target, back);
      undo();
      throw std::runtime_error(target + ": cannot write: " + ec.message() +
                               (back ? " (its previous contents are in " + p.backup + ")" : ""));
    }
    placed.push_back(std::move(p));
  }
  std::error_code ec;
  for (const Placed& p : placed)
    if (!p.backup.empty()) std::filesystem::remove(p.backup, ec);
}

std::vector<std::uint8_t> read_png(const std::string& path, int& width, int& height) {
  FILE* fp = std::fopen(path.c_str(), "rb");
  if (!fp) throw std::runtime_error(path + ": cannot read: " + std::strerror(errno));
  std::vector<std::uint8_t> out;
  volatile bool ok = false;
  {
    PngReadGuard g;
    g.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    if (g.png) g.info = png_create_info_struct(g.png);
    if (g.png && g.info && !setjmp(png_jmpbuf(g.png))) {
      png_init_io(g.png, fp);
      png_read_info(g.png, g.info);
      if (png_get_bit_depth(g.png, g.info) == 8 &&
          png_get_color_type(g.png, g.info) == PNG_COLOR_TYPE_RGB) {
        width = static_cast<int>(png_get_image_width(g.png, g.info));
        height = static_cast<int>(png_get_image_height(g.png, g.info));
        out.resize(static_cast<std::size_t>(width) * height * 3);
        for (int y = 0; y < height; ++y) png_read_row(g.png, out.data() + static_cast<std::size_t>(y) * width * 3, nullptr);
        ok = true;
      }
    }
  }
  std::fclose(fp);
  if (!ok) throw std::runtime_error(path + ": not an 8-bit RGB PNG");
  return out;
}

}  // namespace transray::render
