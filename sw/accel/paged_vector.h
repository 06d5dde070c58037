#pragma once
// Host memory for the big arrays of a database (slot arrays, material words, cell lists).
//
// A paged_vector is a std::vector.  By default it lives on the heap like any other.  Built
// with an allocator that names a PageImage, it is instead a private copy-on-write mapping
// of that image: it starts out holding the image's bytes, costs neither memory nor time
// until a page is written, and only the pages written become its own.
//
// That is what the distributed machine's restricted databases need (firmware/setup.h).
// Each worker's database keeps the full database's layout: ray messages and cell lists
// name primitives by their global numbers.  But the worker holds only a few primitives
// and cells.  Mapped over a poison image (all bits set), a worker's arrays cost only the
// pages of what it holds.  Mapped over the full database's cell offsets, the offsets cost
// nothing per worker.  Before this, each worker wrote full-size arrays.  Gears on 16x16
// workers held 975 MB that way, and set-up spent most of its time in page faults.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace transray::accel {

// An immutable byte image in an anonymous memory file, mapped privately by arrays.  The
// image's pages are in the page cache once; every mapping shares them until it writes.
class PageImage {
 public:
  // `bytes` bytes, every one `fill`.
  static std::shared_ptr<const PageImage> filled(std::size_t bytes, unsigned char fill);
  // A copy of bytes [p, p + bytes).
  static std::shared_ptr<const PageImage> copy_of(const void* p, std::size_t bytes);
  ~PageImage();
  PageImage(const PageImage&) = delete;
  PageImage& operator=(const PageImage&) = delete;

  std::size_t size() const { return bytes_; }
  // A private writable mapping of the image's first `bytes` bytes (at most size()).
  void* map(std::size_t bytes) const;
  static void unmap(void* p, std::size_t bytes);

 private:
  PageImage(int fd, std::size_t bytes) : fd_(fd), bytes_(bytes) {}
  static std::shared_ptr<const PageImage> create(std::size_t bytes);
  int fd_;
  std::size_t bytes_;
};

template <class T>
class PagedAllocator {
  static_assert(std::is_trivially_copyable_v<T>, "an image's bytes can stand for a value only of a trivial type");

 public:
  using value_type = T;
  using propagate_on_container_move_assignment = std::true_type;
  using propagate_on_container_swap = std::true_type;
  using is_always_equal = std::false_type;

  PagedAllocator() = default;
  explicit PagedAllocator(std::shared_ptr<const PageImage> image) : image_(std::move(image)) {}
  template <class U>
  PagedAllocator(const PagedAllocator<U>& o) : image_(o.image()) {}

  const std::shared_ptr<const PageImage>& image() const { return image_; }

  // Fresh storage already holds the value-initialised elements: zeros on the heap (as
  // calloc gives them), the image's bytes when mapped.  So construct() with no arguments
  // writes nothing, and vector(n) over an image is a loop the compiler drops (a test of
  // which kind of storage in every element was 11 % of a 16x16 set-up: -O2 does not hoist
  // it).  destroy() puts the zeros back on the heap, for a vector that shrinks and grows
  // again; a mapped array keeps its size (what restrict_database makes).
  T* allocate(std::size_t n) {
    if (image_) {
      if (n * sizeof(T) > image_->size()) throw std::bad_array_new_length();  // an image does not grow
      return static_cast<T*>(image_->map(n * sizeof(T)));
    }
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
    void* p = std::calloc(n ? n : 1, sizeof(T));
    if (!p) throw std::bad_alloc();
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t n) {
    if (image_) PageImage::unmap(p, n * sizeof(T));
    else std::free(p);
  }
  template <class U, class... A>
  void construct(U* p, A&&... a) {
    ::new (static_cast<void*>(p)) U(std::forward<A>(a)...);
  }
  template <class U>
  void construct(U*) {}
  template <class U>
  void destroy(U* p) {
    if (!image_) std::memset(static_cast<void*>(p), 0, sizeof(U));
  }
  // A copy of a mapped array is an ordinary heap array.
  PagedAllocator select_on_container_copy_construction() const { return PagedAllocator(); }

  template <class U>
  bool operator==(const PagedAllocator<U>& o) const { return image_ == o.image(); }
  template <class U>
  bool operator!=(const PagedAllocator<U>& o) const { return !(*this == o); }

 private:
  std::shared_ptr<const PageImage> image_;
};

template <class T>
using paged_vector = std::vector<T, PagedAllocator<T>>;

// `n` elements over `image` (its first n * sizeof(T) bytes), nothing written.
template <class T>
paged_vector<T> mapped_array(std::size_t n, std::shared_ptr<const PageImage> image) {
  return paged_vector<T>(n, PagedAllocator<T>(std::move(image)));
}

}  // namespace transray::accel
