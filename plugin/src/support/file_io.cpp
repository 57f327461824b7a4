#include "support/file_io.h"

#include <unistd.h>

#include <cerrno>

namespace jointkin {

long readSome(int fd, void* into, std::size_t bytes, std::uint64_t offset) {
    for (;;) {
        const ssize_t n = ::pread(fd, into, bytes, static_cast<off_t>(offset));
        if (n >= 0 || errno != EINTR) return static_cast<long>(n);
    }
}

int readFully(int fd, void* into, std::size_t bytes, std::uint64_t offset) {
    auto* to = static_cast<unsigned char*>(into);
    for (std::size_t done = 0; done < bytes;) {
        const long n = readSome(fd, to + done, bytes - done, offset + done);
        if (n < 0) return errno;
        if (n == 0) return -1;
        done += static_cast<std::size_t>(n);
    }
    return 0;
}

int writeFully(int fd, const void* from, std::size_t bytes, std::uint64_t offset) {
    const auto* data = static_cast<const unsigned char*>(from);
    for (std::size_t done = 0; done < bytes;) {
        const ssize_t n =
            ::pwrite(fd, data + done, bytes - done, static_cast<off_t>(offset + done));
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) return errno;
        if (n == 0) return -1;
        done += static_cast<std::size_t>(n);
    }
    return 0;
}

}  // namespace jointkin
