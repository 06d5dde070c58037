// Display: the frame buffer assembles an image and writes an exact PNG; the display
// switch joins a display link to a chosen worker; polling the workers in turn through
// it gives the pixel rate that the link and switch timing imply (printed, with the
// seed's expectation of about 100 KB/s per link for comparison).
#define SC_INCLUDE_DYNAMIC_PROCESSES
#include <boost/test/unit_test.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include <systemc>

#include "display/display_switch.h"
#include "display/frame_buffer.h"

using namespace transray::hw;
using sc_core::sc_time;
using sc_core::SC_US;

namespace {

sc_time now() { return sc_core::sc_time_stamp(); }

std::string temp_png(const std::string& tag) {
  return (std::filesystem::temp_directory_path() /
          ("transray_" + tag + "_" + std::to_string(::getpid()) + ".png"))
      .string();
}

// The expected colour of pixel (x, y): every channel distinct and position-dependent.
void colour(int x, int y, std::uint8_t c[3]) {
  c[0] = static_cast<std::uint8_t>(x * 37 + y * 11);
  c[1] = static_cast<std::uint8_t>(255 - x * 5 - y * 3);
  c[2] = static_cast<std::uint8_t>((x ^ y) * 7 + 1);
}

}  // namespace

// Pixels arrive through all three write paths, in scrambled order; the PNG read back
// must hold exactly those bytes, and no temporary file may remain.
BOOST_AUTO_TEST_CASE(frame_buffer_png) {
  const int w = 13, h = 7;
  const std::string path = temp_png("fb");
  std::filesystem::remove(path);
  auto fb = std::make_unique<display::frame_buffer>("fb", w, h, path);
  sc_core::sc_spawn([&] {
    // Row 0 with one write_pixels call, rows 1..3 pixel by pixel backwards, the rest by TLM.
    std::vector<std::uint8_t> row(3 * w);
    for (int x = 0; x < w; ++x) colour(x, 0, &row[3 * x]);
    fb->write_pixels(0, row.data(), w);
    sc_core::wait(sc_time(1, SC_US));
    for (int y = 3; y >= 1; --y)
      for (int x = w - 1; x >= 0; --x) {
        std::uint8_t c[3];
        colour(x, y, c);
        fb->write_pixel(x, y, c[0], c[1], c[2]);
      }
    for (int y = 4; y < h; ++y) {
      std::vector<std::uint8_t> r(3 * w);
      for (int x = 0; x < w; ++x) colour(x, y, &r[3 * x]);
      tlm::tlm_generic_payload gp;
      gp.set_command(tlm::TLM_WRITE_COMMAND);
      gp.set_address(3 * static_cast<std::uint64_t>(y) * w);
      gp.set_data_ptr(r.data());
      gp.set_data_length(3 * w);
      gp.set_streaming_width(3 * w);
      sc_time d = sc_core::SC_ZERO_TIME;
      fb->in.get_base_export()->b_transport(gp, d);  // as an initiator bound to `in` would
      BOOST_CHECK_EQUAL(gp.get_response_status(), tlm::TLM_OK_RESPONSE);
    }
  });
  sc_core::sc_start();
  BOOST_CHECK_EQUAL(fb->unwritten(), 0u);
  BOOST_CHECK_EQUAL(fb->stats().pixel_writes, static_cast<std::uint64_t>(w * h));
  BOOST_CHECK(fb->stats().last_write == sc_time(1, SC_US));
  sc_core::sc_stop();  // runs end_of_simulation: the PNG is written now
  BOOST_REQUIRE(std::filesystem::exists(path));
  int rw = 0, rh = 0;
  const std::vector<std::uint8_t> got = display::read_png_rgb(path, rw, rh);
  BOOST_CHECK_EQUAL(rw, w);
  BOOST_CHECK_EQUAL(rh, h);
  std::size_t mismatches = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t c[3];
      colour(x, y, c);
      for (int k = 0; k < 3; ++k) mismatches += got.at(3 * (y * w + x) + k) != c[k];
    }
  BOOST_CHECK_EQUAL(mismatches, 0u);
  BOOST_CHECK(got == fb->rgb());
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::temp_directory_path()))
    BOOST_CHECK(e.path().string().find(path + ".tmp") == std::string::npos);
  std::filesystem::remove(path);
}

BOOST_AUTO_TEST_CASE(frame_buffer_errors) {
  BOOST_CHECK_THROW(display::frame_buffer("zero", 0, 5), std::invalid_argument);
  display::frame_buffer fb("fb", 4, 3);
  BOOST_CHECK_THROW(fb.write_pixel(4, 0, 1, 2, 3), std::out_of_range);
  BOOST_CHECK_THROW(fb.write_pixel(0, -1, 1, 2, 3), std::out_of_range);
  const std::uint8_t px[6] = {1, 2, 3, 4, 5, 6};
  BOOST_CHECK_THROW(fb.write_pixels(11, px, 2), std::out_of_range);
  fb.write_pixels(10, px, 2);  // the last two pixels: fine
  // TLM: a write that would split a pixel, and one past the end.
  for (std::uint64_t addr : {1ull, 36ull}) {
    tlm::tlm_generic_payload gp;
    std::uint8_t d[3] = {0, 0, 0};
    gp.set_command(tlm::TLM_WRITE_COMMAND);
    gp.set_address(addr);
    gp.set_data_ptr(d);
    gp.set_data_length(3);
    gp.set_streaming_width(3);
    sc_time t = sc_core::SC_ZERO_TIME;
    fb.in.get_base_export()->b_transport(gp, t);
    BOOST_CHECK_EQUAL(gp.get_response_status(), tlm::TLM_ADDRESS_ERROR_RESPONSE);
  }
  BOOST_CHECK_EQUAL(fb.stats().bad_writes, 5u);
  // An unwritable destination: a clear error, and nothing left behind.
  const std::string bad = "/nonexistent_dir_transray/x.png";
  try {
    fb.save_png(bad);
    BOOST_ERROR("save_png into a missing directory succeeded");
  } catch (const std::runtime_error& e) {
    BOOST_CHECK(std::string(e.what()).find(bad) != std::string::npos);
  }
  BOOST_CHECK(!std::filesystem::exists(bad));
}

// select() re-points a display link: one arbitrated request (disconnect the old pair,
// link the new one), after which data flows display <-> worker through one hop.
BOOST_AUTO_TEST_CASE(display_switch_select) {
  display::display_switch_params p;
  p.link.rate_bps = 20'000'000;
  display::display_switch ds("display_switch", 6, p);
  BOOST_CHECK_EQUAL(ds.crossbar().ports(), 72);  // the default size; 64 ports spare
  BOOST_CHECK_THROW(display::display_switch("too_many", 71, p), std::invalid_argument);
  BOOST_CHECK_THROW(ds.worker_end(6), std::out_of_range);
  BOOST_CHECK_THROW(ds.display_end(2), std::out_of_range);
  std::uint8_t got3 = 0, got5 = 0;
  sc_time first_select, second_select, reselect_start;
  sc_core::sc_spawn([&] {
    ds.select(0, 3);
    first_select = now();
    const std::uint8_t q = 42;
    ds.display_end(0).send(&q, 1);
    reselect_start = now();
    ds.select(0, 5);
    second_select = now();
    const std::uint8_t r = 43;
    ds.display_end(0).send(&r, 1);
  });
  sc_core::sc_spawn([&] { ds.worker_end(3).receive(&got3, 1); });
  sc_core::sc_spawn([&] { ds.worker_end(5).receive(&got5, 1); });
  sc_core::sc_start();
  BOOST_CHECK_EQUAL(got3, 42);
  BOOST_CHECK_EQUAL(got5, 43);
  BOOST_CHECK_EQUAL(ds.selected(0), 5);
  BOOST_CHECK_EQUAL(ds.crossbar().driver_of(0), 2 + 5);
  BOOST_CHECK_EQUAL(ds.crossbar().driver_of(2 + 5), 0);
  BOOST_CHECK_EQUAL(ds.crossbar().driver_of(2 + 3), -1);
  BOOST_CHECK(first_select == sc_time(3.6, SC_US));  // one link_pair at 10 Mbit/s + settle
  // disconnect_pair then link_pair: the second command's first byte waits for the gap
  // after the first one's last ack (34.5 T), its ack is not delayed by the settle, so
  // it ends at 34.5 T + 2 * 11.5 T + 11 T + settle = 70.5 T = 7.05 us.
  BOOST_CHECK(second_select - reselect_start == sc_time(7.05, SC_US));
  std::printf("display select: first %.3f us, re-select (disconnect + connect) %.3f us\n",
              first_select.to_seconds() * 1e6,
              (second_select - reselect_start).to_seconds() * 1e6);
}

namespace {

// The bench's display protocol (the display firmware proper belongs to sw/firmware):
// display link k polls workers k, k+L, ... in turn; per poll it selects the worker,
// sends a 2-byte request (most pixels wanted), and reads a 6-byte header (first pixel
// index u32, count u16, little-endian) and count RGB triples.  Worker w owns rows
// w, w+W, ...; all its pixels are ready at t = 0 (the seed's "pixel values already
// available"), so the figure is the transfer capacity of link + switch.
struct poll_result {
  double seconds = 0;
  std::uint64_t polls = 0;
  std::uint64_t pixels = 0;
  std::size_t mismatches = 0;
};

poll_result poll_image(int workers, int links, int width, int height, unsigned block,
                       std::uint64_t link_rate, std::uint64_t config_rate) {
  display::display_switch_params p;
  p.display_links = links;
  p.link.rate_bps = link_rate;
  p.xbar.config_link.rate_bps = config_rate;
  display::display_switch ds("display_switch", workers, p);
  display::frame_buffer fb("fb", width, height);
  poll_result res;
  std::vector<int> done_workers(links, 0);
  for (int w = 0; w < workers; ++w)
    sc_core::sc_spawn([&, w] {
      link::link_end_if& e = ds.worker_end(w);
      int row = w, col = 0;
      for (;;) {
        std::uint8_t req[2];
        e.receive(req, 2);
        const unsigned want = req[0] | (req[1] << 8);
        unsigned n = 0;
        std::uint32_t first = 0;
        if (row < height) {
          first = static_cast<std::uint32_t>(row * width + col);
          n = std::min<unsigned>(want, static_cast<unsigned>(width - col));
        }
        std::vector<std::uint8_t> msg{static_cast<std::uint8_t>(first), static_cast<std::uint8_t>(first >> 8),
                                      static_cast<std::uint8_t>(first >> 16), static_cast<std::uint8_t>(first >> 24),
                                      static_cast<std::uint8_t>(n), static_cast<std::uint8_t>(n >> 8)};
        for (unsigned i = 0; i < n; ++i) {
          std::uint8_t c[3];
          colour(col + static_cast<int>(i), row, c);
          msg.insert(msg.end(), c, c + 3);
        }
        e.send(msg.data(), msg.size());
        col += static_cast<int>(n);
        if (col == width) {
          col = 0;
          row += workers;
        }
      }
    });
  for (int k = 0; k < links; ++k)
    sc_core::sc_spawn([&, k] {
      link::link_end_if& e = ds.display_end(k);
      std::vector<int> mine;
      for (int w = k; w < workers; w += links) mine.push_back(w);
      std::vector<bool> finished(mine.size(), false);
      std::size_t left = mine.size();
      for (std::size_t i = 0; left > 0; i = (i + 1) % mine.size()) {
        if (finished[i]) continue;
        ds.select(k, mine[i]);
        const std::uint8_t req[2] = {static_cast<std::uint8_t>(block), static_cast<std::uint8_t>(block >> 8)};
        e.send(req, 2);
        std::uint8_t hdr[6];
        e.receive(hdr, 6);
        ++res.polls;
        const std::uint32_t first = hdr[0] | (hdr[1] << 8) | (hdr[2] << 16) | (static_cast<std::uint32_t>(hdr[3]) << 24);
        const unsigned n = hdr[4] | (hdr[5] << 8);
        if (n == 0) {
          finished[i] = true;
          --left;
          continue;
        }
        std::vector<std::uint8_t> rgb(3 * n);
        e.receive(rgb.data(), rgb.size());
        fb.write_pixels(first, rgb.data(), n);
        res.pixels += n;
      }
      if (++done_workers[0] == links) sc_core::sc_stop();
    });
  sc_core::sc_start();
  res.seconds = fb.stats().last_write.to_seconds();
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      std::uint8_t c[3], g[3];
      colour(x, y, c);
      fb.pixel(x, y, g);
      res.mismatches += c[0] != g[0] || c[1] != g[1] || c[2] != g[2];
    }
  BOOST_CHECK_EQUAL(fb.unwritten(), 0u);
  // Polled workers always wait for input, so no byte is ever taken early.
  BOOST_CHECK_EQUAL(ds.fabric().stats().early_bytes, 0u);
  BOOST_CHECK_EQUAL(ds.fabric().stats().stale_reuse, 0u);
  return res;
}

void polling_case(int links, unsigned block) {
  const int workers = 8, width = 64, height = 32;
  const std::uint64_t rate = 20'000'000, config_rate = 10'000'000;
  const poll_result r = poll_image(workers, links, width, height, block, rate, config_rate);
  BOOST_CHECK_EQUAL(r.mismatches, 0u);
  BOOST_CHECK_EQUAL(r.pixels, static_cast<std::uint64_t>(width * height));
  // Lower bound: the pixel bytes alone, at the raw 11 bits a byte, shared by `links`.
  const double floor_s = 3.0 * width * height * 11 / rate / links;
  BOOST_CHECK(r.seconds > floor_s);
  const double bytes = 3.0 * width * height;
  std::printf("display polling: %d workers, %d display link(s), block %u px, data links "
              "%llu bit/s, config link %llu bit/s: %llu polls, image in %.3f ms = %.1f KB/s "
              "total, %.1f KB/s per link (seed expects ~100 KB/s per link; 1000x1000x3 "
              "would take %.1f s)\n",
              workers, links, block, static_cast<unsigned long long>(rate),
              static_cast<unsigned long long>(config_rate),
              static_cast<unsigned long long>(r.polls), r.seconds * 1e3, bytes / r.seconds / 1e3,
              bytes / r.seconds / 1e3 / links, 3e6 / (bytes / r.seconds));
}

}  // namespace

BOOST_AUTO_TEST_CASE(polling_pixel_by_pixel) { polling_case(2, 1); }
BOOST_AUTO_TEST_CASE(polling_blocks_of_16) { polling_case(2, 16); }
BOOST_AUTO_TEST_CASE(polling_rows) { polling_case(2, 64); }
BOOST_AUTO_TEST_CASE(polling_rows_one_link) { polling_case(1, 64); }
