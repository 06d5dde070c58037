// An LD_PRELOAD shim that refuses memfd_create, as an old kernel or a seccomp filter
// would: accel_paged_vector_file_fallback runs the page-image tests on the fallback.
#include <cerrno>

extern "C" int memfd_create(const char*, unsigned int) {
  errno = ENOSYS;
  return -1;
}
