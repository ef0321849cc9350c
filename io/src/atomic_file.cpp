// Atomic file replacement (see atomic_file.hpp).
#include "objslam/io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace objslam::io {
namespace {
AtomicWriteFault g_fault = AtomicWriteFault::kNone;

bool fail(Diagnostics& diag, const std::string& path, const std::string& what, int e) {
  diag.error(path, 0, what + (e ? std::string(": ") + std::strerror(e) : std::string()));
  return false;
}
}  // namespace

void set_atomic_write_fault_for_testing(AtomicWriteFault f) { g_fault = f; }

bool write_file_atomic(const std::string& path, const std::string& content, Diagnostics& diag) {
  const AtomicWriteFault fault = g_fault;
  g_fault = AtomicWriteFault::kNone;
  const std::size_t slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  if (name.empty()) return fail(diag, path, "no file name", 0);
  const std::string tmp = (dir == "/" ? "" : dir) + "/." + name + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return fail(diag, path, "cannot create temporary file " + tmp, errno);
  auto abandon = [&](const std::string& what, int e) {
    ::close(fd);
    ::unlink(tmp.c_str());
    return fail(diag, path, what, e);
  };
  std::size_t limit = content.size();
  if (fault == AtomicWriteFault::kPartialWrite) limit /= 2;
  std::size_t done = 0;
  while (done < limit) {
    const ssize_t n = ::write(fd, content.data() + done, limit - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return abandon("write failed", errno);
    }
    done += static_cast<std::size_t>(n);
  }
  if (fault == AtomicWriteFault::kPartialWrite) return abandon("write failed (injected fault)", ENOSPC);
  if (::fsync(fd) != 0) return abandon("fsync failed", errno);
  if (::close(fd) != 0) {
    ::unlink(tmp.c_str());
    return fail(diag, path, "close failed", errno);
  }
  if (fault == AtomicWriteFault::kBeforeRename) {
    ::unlink(tmp.c_str());
    return fail(diag, path, "rename failed (injected fault)", EIO);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    return fail(diag, path, "rename failed", e);
  }
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);  // best effort: the rename is durable once the folder is synced
    ::close(dfd);
  }
  return true;
}

}  // namespace objslam::io
