#pragma once
// The frame buffer the display transputer writes finished pixels into (seed: "a
// dedicated display transputer ... interrogates the worker transputers in turn for pixel
// values already available").  8-bit RGB, row-major, (0,0) top left.  Written either by
// the firmware through the C++ API or by a TLM initiator (byte address = 3*(y*width+x)
// + channel, any length within the image).  Writes are instantaneous: the time that
// matters is the links' and the switch's, which the display transputer already pays.
// At the end of simulation (or on save_png) the image is written as a PNG through a
// temporary file renamed into place, so no half-written image is ever left behind.
#include <cstdint>
#include <string>
#include <vector>

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_target_socket.h>

namespace transray::hw::display {

struct frame_buffer_stats {
  std::uint64_t pixel_writes = 0;  // pixels written (a pixel written twice counts twice)
  std::uint64_t bad_writes = 0;    // refused (outside the image, bad TLM access)
  sc_core::sc_time last_write;     // when the last pixel arrived
};

class frame_buffer : public sc_core::sc_module {
 public:
  tlm_utils::simple_target_socket_optional<frame_buffer> in;  // may stay unbound

  // `png_path` non-empty: written at end_of_simulation.  Throws std::invalid_argument
  // for a zero or absurd size.
  frame_buffer(sc_core::sc_module_name name, int width, int height, std::string png_path = "");

  int width() const { return width_; }
  int height() const { return height_; }

  // Throw std::out_of_range naming the pixel if outside the image.
  void write_pixel(int x, int y, std::uint8_t r, std::uint8_t g, std::uint8_t b);
  // `n` pixels of RGB bytes starting at pixel index `first` (= y*width + x), row-major,
  // wrapping to following rows.
  void write_pixels(std::uint64_t first, const std::uint8_t* rgb, std::uint64_t n);
  void pixel(int x, int y, std::uint8_t rgb[3]) const;
  const std::vector<std::uint8_t>& rgb() const { return rgb_; }
  // Pixels never written.
  std::uint64_t unwritten() const;

  // Write the image as an 8-bit RGB PNG (temp file + rename); std::runtime_error naming
  // the file on failure, in which case nothing is left at `path`.
  void save_png(const std::string& path) const;

  const frame_buffer_stats& stats() const { return stats_; }

 private:
  void b_transport(tlm::tlm_generic_payload& gp, sc_core::sc_time& delay);
  void end_of_simulation() override;
  void mark(std::uint64_t first, std::uint64_t n);

  int width_, height_;
  std::string png_path_;
  std::vector<std::uint8_t> rgb_;
  std::vector<bool> written_;
  frame_buffer_stats stats_;
};

// Read an 8-bit RGB PNG (for tests and comparisons); std::runtime_error on failure.
std::vector<std::uint8_t> read_png_rgb(const std::string& path, int& width, int& height);

}  // namespace transray::hw::display
