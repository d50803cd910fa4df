#include "base/atomic_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <locale>

#include "base/error.hpp"

namespace erythro {
namespace {

// errno is the only reason the standard streams give; it may be unset (e.g. a failbit set by a
// formatting operation), so fall back to a generic reason rather than print "Success".
std::string reason(const char* fallback) {
  return errno != 0 ? std::strerror(errno) : fallback;
}

}  // namespace

void write_atomically(const std::string& path, const std::function<void(std::ostream&)>& write,
                      bool binary) {
  // The pid keeps two processes writing the same output from sharing one temporary file.
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  auto fail = [&](const std::string& why) {
    std::remove(tmp.c_str());
    throw Error("cannot write " + path + ": " + why);
  };
  {
    errno = 0;
    std::ofstream out(tmp, binary ? std::ios::out | std::ios::trunc | std::ios::binary
                                  : std::ios::out | std::ios::trunc);
    if (!out) fail("cannot create " + tmp + ": " + reason("unknown error"));
    out.imbue(std::locale::classic());  // files are for programs: no digit grouping
    try {
      write(out);
    } catch (...) {
      // The caller's exception says more than a generic "cannot write"; just clean up.
      out.close();
      std::remove(tmp.c_str());
      throw;
    }
    errno = 0;
    out.flush();
    if (!out) fail(reason("write error"));
    out.close();  // close() flushes the last buffer: a full disk may only show up here
    if (!out) fail(reason("write error on close"));
  }
  // rename() replaces `path` in one step (same directory, so same file system): a reader sees
  // the old file or the new one, never a partial one. No fsync: this guards against the
  // process dying, which is what long runs need; surviving power loss is not a goal.
  if (std::rename(tmp.c_str(), path.c_str()) != 0) fail(std::strerror(errno));
}

}  // namespace erythro
