#include "accel/paged_vector.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <system_error>

namespace transray::accel {
namespace {
std::size_t page_size() {
  static const std::size_t p = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  return p;
}
std::size_t round_up(std::size_t bytes) {
  const std::size_t p = page_size();
  return (bytes + p - 1) / p * p;
}
[[noreturn]] void fail(const char* what) { throw std::system_error(errno, std::generic_category(), what); }
void write_all(int fd, const void* p, std::size_t bytes, off_t at) {
  const auto* c = static_cast<const char*>(p);
  while (bytes) {
    const ssize_t k = pwrite(fd, c, bytes, at);
    if (k < 0) {
      if (errno == EINTR) continue;
      fail("PageImage: pwrite");
    }
    c += k;
    bytes -= static_cast<std::size_t>(k);
    at += k;
  }
}
// An anonymous memory file; where memfd_create is refused (an old kernel, a seccomp
// filter), an unlinked temporary file, which maps the same way.
int anonymous_file() {
  int fd = memfd_create("transray-page-image", MFD_CLOEXEC);
  if (fd >= 0) return fd;
  const char* dir = std::getenv("TMPDIR");
  std::string path = std::string(dir && *dir ? dir : "/tmp") + "/transray-page-image-XXXXXX";
  fd = mkostemp(path.data(), O_CLOEXEC);
  if (fd < 0) fail("PageImage: memfd_create and mkostemp");
  unlink(path.c_str());
  return fd;
}
}  // namespace

std::shared_ptr<const PageImage> PageImage::create(std::size_t bytes) {
  const int fd = anonymous_file();
  // The file covers whole pages, so a mapping of any length up to `bytes` is backed.
  if (ftruncate(fd, static_cast<off_t>(round_up(bytes ? bytes : 1))) != 0) {
    const int e = errno;
    close(fd);
    errno = e;
    fail("PageImage: ftruncate");
  }
  return std::shared_ptr<const PageImage>(new PageImage(fd, bytes));
}

std::shared_ptr<const PageImage> PageImage::filled(std::size_t bytes, unsigned char fill) {
  auto img = create(bytes);
  if (fill != 0) {  // a fresh memory file reads as zeros already
    std::string chunk(std::min<std::size_t>(bytes, std::size_t{1} << 20), static_cast<char>(fill));
    for (std::size_t at = 0; at < bytes; at += chunk.size())
      write_all(img->fd_, chunk.data(), std::min(chunk.size(), bytes - at), static_cast<off_t>(at));
  }
  return img;
}

std::shared_ptr<const PageImage> PageImage::copy_of(const void* p, std::size_t bytes) {
  auto img = create(bytes);
  write_all(img->fd_, p, bytes, 0);
  return img;
}

PageImage::~PageImage() { close(fd_); }

void* PageImage::map(std::size_t bytes) const {
  if (bytes == 0) bytes = 1;  // a vector may ask for room before it has elements
  if (bytes > round_up(bytes_ ? bytes_ : 1)) throw std::logic_error("PageImage::map: beyond the image");
  void* p = mmap(nullptr, round_up(bytes), PROT_READ | PROT_WRITE, MAP_PRIVATE, fd_, 0);
  if (p == MAP_FAILED) throw std::bad_alloc();
  return p;
}

void PageImage::unmap(void* p, std::size_t bytes) {
  if (bytes == 0) bytes = 1;
  munmap(p, round_up(bytes));
}

}  // namespace transray::accel
