#define BOOST_TEST_MODULE accel_paged_vector
#include <boost/test/unit_test.hpp>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <new>
#include <sstream>
#include <string>
#include <vector>

#include "accel/paged_vector.h"

// Arrays mapped over a page image (accel/paged_vector.h): what restricted databases are
// made of.  They must read as the image, keep their writes to themselves, and behave as
// ordinary vectors when copied.

using namespace transray::accel;

namespace {
constexpr std::size_t n = 3 * 4096 / sizeof(std::uint32_t) + 17;  // a few pages and a part
}

BOOST_AUTO_TEST_CASE(mapped_array_reads_the_image) {
  auto poison = PageImage::filled(n * sizeof(std::uint32_t), 0xFF);
  const paged_vector<std::uint32_t> a = mapped_array<std::uint32_t>(n, poison);
  BOOST_TEST(a.size() == n);
  for (std::uint32_t v : a) BOOST_REQUIRE_EQUAL(v, ~std::uint32_t{0});
  std::vector<std::uint32_t> src(n);
  for (std::size_t i = 0; i < n; ++i) src[i] = static_cast<std::uint32_t>(i * 7 + 1);
  auto copy = PageImage::copy_of(src.data(), n * sizeof(std::uint32_t));
  const paged_vector<std::uint32_t> b = mapped_array<std::uint32_t>(n, copy);
  BOOST_TEST(std::memcmp(b.data(), src.data(), n * sizeof(std::uint32_t)) == 0);
  // A shorter array over the same image sees its first elements.
  const paged_vector<std::uint32_t> c = mapped_array<std::uint32_t>(5, copy);
  BOOST_TEST((std::vector<std::uint32_t>(c.begin(), c.end()) == std::vector<std::uint32_t>(src.begin(), src.begin() + 5)));
}

BOOST_AUTO_TEST_CASE(writes_stay_private) {
  auto poison = PageImage::filled(n * sizeof(std::uint32_t), 0xFF);
  paged_vector<std::uint32_t> a = mapped_array<std::uint32_t>(n, poison);
  paged_vector<std::uint32_t> b = mapped_array<std::uint32_t>(n, poison);
  a[1] = 5;
  a[n - 1] = 6;
  BOOST_TEST(a[1] == 5u);
  BOOST_TEST(a[n - 1] == 6u);
  BOOST_TEST(a[2] == ~std::uint32_t{0});  // the rest of a written page is still the image
  BOOST_TEST(b[1] == ~std::uint32_t{0});  // another mapping never sees the write
  BOOST_TEST(b[n - 1] == ~std::uint32_t{0});
  const paged_vector<std::uint32_t> again = mapped_array<std::uint32_t>(n, poison);
  BOOST_TEST(again[1] == ~std::uint32_t{0});  // nor does a later one: the image is immutable
}

BOOST_AUTO_TEST_CASE(copies_are_heap_arrays_and_moves_keep_the_mapping) {
  auto poison = PageImage::filled(n * sizeof(std::uint32_t), 0xFF);
  paged_vector<std::uint32_t> a = mapped_array<std::uint32_t>(n, poison);
  a[3] = 9;
  const paged_vector<std::uint32_t> copy = a;
  BOOST_TEST(!copy.get_allocator().image());
  BOOST_TEST(copy == a);
  const std::uint32_t* data = a.data();
  paged_vector<std::uint32_t> moved = std::move(a);
  BOOST_TEST(moved.data() == data);
  BOOST_TEST(moved.get_allocator().image() == poison);
  paged_vector<std::uint32_t> assigned;
  assigned = std::move(moved);
  BOOST_TEST(assigned.data() == data);
  BOOST_TEST(assigned[3] == 9u);
}

BOOST_AUTO_TEST_CASE(heap_arrays_value_initialise) {
  paged_vector<std::uint32_t> v(n);
  for (std::uint32_t x : v) BOOST_REQUIRE_EQUAL(x, 0u);
  v.push_back(4);
  BOOST_TEST(v.back() == 4u);
  // Elements that were written, then dropped, come back value-initialised.
  for (auto& x : v) x = 3;
  v.resize(10);
  v.resize(n);
  for (std::size_t i = 10; i < n; ++i) BOOST_REQUIRE_EQUAL(v[i], 0u);
  v.clear();
  v.emplace_back();
  BOOST_TEST(v[0] == 0u);
}

BOOST_AUTO_TEST_CASE(an_image_does_not_grow) {
  auto poison = PageImage::filled(n * sizeof(std::uint32_t), 0xFF);
  paged_vector<std::uint32_t> a = mapped_array<std::uint32_t>(n, poison);
  a.shrink_to_fit();
  // Growing past the image would need bytes the image does not have.
  BOOST_CHECK_THROW(a.reserve(2 * 4096 + n), std::bad_array_new_length);
  BOOST_CHECK_THROW(mapped_array<std::uint32_t>(2 * 4096 + n, poison), std::bad_array_new_length);
}

// What backs a mapped array: a memory file, or where memfd_create is refused (the
// accel_paged_vector_file_fallback entry preloads a shim that refuses it) an unlinked
// temporary file.  Read from the mapping's name in /proc/self/maps.
BOOST_AUTO_TEST_CASE(image_backing) {
  auto poison = PageImage::filled(n * sizeof(std::uint32_t), 0xFF);
  const paged_vector<std::uint32_t> a = mapped_array<std::uint32_t>(n, poison);
  std::ostringstream at;
  at << std::hex << reinterpret_cast<std::uintptr_t>(a.data()) << "-";
  std::ifstream maps("/proc/self/maps");
  std::string line, name;
  while (std::getline(maps, line))
    if (line.rfind(at.str(), 0) == 0) name = line;
  BOOST_TEST_MESSAGE("mapping: " << name);
  BOOST_REQUIRE(!name.empty());
  const char* want = std::getenv("TRANSRAY_EXPECT_IMAGE_BACKING");
  if (want && std::string(want) == "file")
    BOOST_TEST(name.find("/transray-page-image-") != std::string::npos);
  else
    BOOST_TEST(name.find("/memfd:transray-page-image") != std::string::npos);
  BOOST_TEST(a[0] == ~std::uint32_t{0});
}
