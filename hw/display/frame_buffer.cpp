#include "display/frame_buffer.h"

#include <png.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>

#include <unistd.h>

namespace transray::hw::display {

static const char* const msg_type = "transray/display/frame_buffer";

frame_buffer::frame_buffer(sc_core::sc_module_name name, int width, int height,
                           std::string png_path)
    : sc_core::sc_module(name), in("in"), width_(width), height_(height),
      png_path_(std::move(png_path)) {
  if (width < 1 || height < 1 || width > 65535 || height > 65535)
    throw std::invalid_argument(std::string(this->name()) + ": image size " +
                                std::to_string(width) + "x" + std::to_string(height) +
                                ", expected 1..65535 each way");
  const std::size_t n = static_cast<std::size_t>(width) * height;
  rgb_.assign(3 * n, 0);
  written_.assign(n, false);
  in.register_b_transport(this, &frame_buffer::b_transport);
}

void frame_buffer::mark(std::uint64_t first, std::uint64_t n) {
  for (std::uint64_t i = first; i < first + n; ++i) written_[i] = true;
  stats_.pixel_writes += n;
  stats_.last_write = sc_core::sc_time_stamp();
}

void frame_buffer::write_pixel(int x, int y, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  if (x < 0 || y < 0 || x >= width_ || y >= height_) {
    ++stats_.bad_writes;
    throw std::out_of_range(std::string(name()) + ": pixel (" + std::to_string(x) + "," +
                            std::to_string(y) + ") outside " + std::to_string(width_) + "x" +
                            std::to_string(height_));
  }
  const std::uint64_t i = static_cast<std::uint64_t>(y) * width_ + x;
  rgb_[3 * i] = r;
  rgb_[3 * i + 1] = g;
  rgb_[3 * i + 2] = b;
  mark(i, 1);
}

void frame_buffer::write_pixels(std::uint64_t first, const std::uint8_t* rgb, std::uint64_t n) {
  const std::uint64_t total = written_.size();
  if (first > total || n > total - first) {
    ++stats_.bad_writes;
    throw std::out_of_range(std::string(name()) + ": pixels " + std::to_string(first) + ".." +
                            std::to_string(first + n) + " outside the " +
                            std::to_string(total) + "-pixel image");
  }
  std::memcpy(rgb_.data() + 3 * first, rgb, 3 * n);
  mark(first, n);
}

void frame_buffer::pixel(int x, int y, std::uint8_t out[3]) const {
  if (x < 0 || y < 0 || x >= width_ || y >= height_)
    throw std::out_of_range(std::string(name()) + ": pixel outside the image");
  const std::size_t i = 3 * (static_cast<std::size_t>(y) * width_ + x);
  std::memcpy(out, rgb_.data() + i, 3);
}

std::uint64_t frame_buffer::unwritten() const {
  std::uint64_t n = 0;
  for (bool w : written_) n += !w;
  return n;
}

// Byte-addressed writes: whole pixels only (address and length multiples of 3), so a
// pixel is never half-updated.  Reads are allowed too (for checking from firmware).
void frame_buffer::b_transport(tlm::tlm_generic_payload& gp, sc_core::sc_time&) {
  const std::uint64_t a = gp.get_address(), n = gp.get_data_length();
  if (a % 3 != 0 || n % 3 != 0 || a > rgb_.size() || n > rgb_.size() - a) {
    ++stats_.bad_writes;
    gp.set_response_status(tlm::TLM_ADDRESS_ERROR_RESPONSE);
    return;
  }
  if (gp.get_byte_enable_ptr() || gp.get_streaming_width() < n) {
    ++stats_.bad_writes;
    gp.set_response_status(tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE);
    return;
  }
  if (gp.is_write()) {
    std::memcpy(rgb_.data() + a, gp.get_data_ptr(), n);
    mark(a / 3, n / 3);
  } else if (gp.is_read()) {
    std::memcpy(gp.get_data_ptr(), rgb_.data() + a, n);
  } else {
    gp.set_response_status(tlm::TLM_COMMAND_ERROR_RESPONSE);
    return;
  }
  gp.set_response_status(tlm::TLM_OK_RESPONSE);
}

void frame_buffer::end_of_simulation() {
  if (png_path_.empty()) return;
  try {
    save_png(png_path_);
  } catch (const std::exception& e) {
    SC_REPORT_ERROR(msg_type, e.what());
  }
}

namespace {
struct file_closer {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

// libpng reports errors by longjmp; these helpers keep only trivially destructible
// locals between setjmp and the libpng calls.
struct png_error_text {
  char text[256] = {0};
};
void on_png_error(png_structp png, png_const_charp msg) {
  auto* e = static_cast<png_error_text*>(png_get_error_ptr(png));
  std::snprintf(e->text, sizeof e->text, "%s", msg);
  png_longjmp(png, 1);
}
void on_png_warning(png_structp, png_const_charp) {}

bool write_rgb_png(std::FILE* f, int w, int h, const std::uint8_t* rgb, png_error_text& err) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &err, on_png_error, on_png_warning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, static_cast<png_uint_32>(w), static_cast<png_uint_32>(h), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < h; ++y)
    png_write_row(png, const_cast<png_bytep>(rgb + 3 * static_cast<std::size_t>(y) * w));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

// Reads into `out` (3*w*h bytes, allocated by the caller once the size is known through
// `size_cb`); returns false with err set on failure.
bool read_rgb_png(std::FILE* f, std::vector<std::uint8_t>& out, int& w, int& h,
                  png_error_text& err) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &err, on_png_error, on_png_warning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_init_io(png, f);
  png_read_info(png, info);
  w = static_cast<int>(png_get_image_width(png, info));
  h = static_cast<int>(png_get_image_height(png, info));
  if (png_get_color_type(png, info) != PNG_COLOR_TYPE_RGB || png_get_bit_depth(png, info) != 8) {
    std::snprintf(err.text, sizeof err.text, "not an 8-bit RGB PNG");
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  out.resize(3 * static_cast<std::size_t>(w) * h);  // may throw bad_alloc: no longjmp pending
  for (int y = 0; y < h; ++y)
    png_read_row(png, out.data() + 3 * static_cast<std::size_t>(y) * w, nullptr);
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}
}  // namespace

void frame_buffer::save_png(const std::string& path) const {
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  std::FILE* raw = std::fopen(tmp.c_str(), "wb");
  if (!raw)
    throw std::runtime_error(path + ": cannot create (" + std::strerror(errno) + ")");
  std::unique_ptr<std::FILE, file_closer> f(raw);
  png_error_text err;
  const bool ok = write_rgb_png(f.get(), width_, height_, rgb_.data(), err);
  const bool flushed = ok && std::fflush(f.get()) == 0 && !std::ferror(f.get());
  const std::string why = ok ? std::strerror(errno) : err.text;
  f.reset();
  if (!flushed || std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string reason = flushed ? std::strerror(errno) : why;
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot write PNG (" + reason + ")");
  }
}

std::vector<std::uint8_t> read_png_rgb(const std::string& path, int& width, int& height) {
  std::FILE* raw = std::fopen(path.c_str(), "rb");
  if (!raw) throw std::runtime_error(path + ": cannot open (" + std::strerror(errno) + ")");
  std::unique_ptr<std::FILE, file_closer> f(raw);
  std::vector<std::uint8_t> out;
  png_error_text err;
  if (!read_rgb_png(f.get(), out, width, height, err))
    throw std::runtime_error(path + ": PNG read failed: " + err.text);
  return out;
}

}  // namespace transray::hw::display
