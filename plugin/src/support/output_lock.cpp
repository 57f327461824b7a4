#include "support/output_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "jointkin/error.h"
#include "support/text.h"

namespace jointkin {
namespace {

// "pid 1234 on host lab-pc" from the holder's "1234 lab-pc\n".
std::string describeHolder(int fd) {
    char buffer[512] = {};
    const ssize_t n = ::pread(fd, buffer, sizeof buffer - 1, 0);
    const std::string text = text::trim(std::string(buffer, n > 0 ? static_cast<size_t>(n) : 0));
    const size_t space = text.find(' ');
    if (text.empty() || space == std::string::npos) return "a process that has not said which";
    return "pid " + text.substr(0, space) + " on host " + text.substr(space + 1);
}

bool isSameFile(int fd, const std::string& path) {
    struct stat open {
    }, named{};
    return ::fstat(fd, &open) == 0 && ::stat(path.c_str(), &named) == 0 &&
           open.st_dev == named.st_dev && open.st_ino == named.st_ino;
}

}  // namespace

std::string OutputLock::makeLockPath(const std::string& output) {
    return output + ".lock";
}

OutputLock::OutputLock(const std::string& output, const OnWait& onWait,
                       const std::atomic<int>* stop)
    : path_(makeLockPath(output)) {
    const ErrorContext where{output, 0, "", -1};
    // A holder removes the file before it releases the lock, so a lock taken
    // on a file that is no longer at the path is worth nothing: open again.
    for (;;) {
        fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
        if (fd_ < 0)
            throw Error(where, "cannot create the lock file '" + path_ +
                                   "': " + std::strerror(errno) +
                                   "; check that the output folder is writable");
        if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
            if (errno != EWOULDBLOCK) {
                const std::string reason = std::strerror(errno);
                ::close(fd_);
                throw Error(where, "cannot lock '" + path_ + "': " + reason);
            }
            const std::string holder = describeHolder(fd_);
            if (!onWait) {
                ::close(fd_);
                throw Error(where, "another jointkin run (" + holder +
                                       ") is writing this output; nothing was done. Wait for it "
                                       "(or add --wait-lock), or choose another --out");
            }
            onWait("waiting for " + holder + ", which is writing " + output);
            while (::flock(fd_, LOCK_EX) != 0) {  // EINTR: a signal came
                if (errno != EINTR || (stop && stop->load() != 0)) {
                    ::close(fd_);
                    throw Error(where,
                                "stopped while waiting for " + holder + "; nothing was done");
                }
            }
        }
        if (isSameFile(fd_, path_)) break;
        ::close(fd_);
    }
    char host[256] = {};
    ::gethostname(host, sizeof host - 1);
    const std::string me = std::to_string(::getpid()) + " " + host + "\n";
    if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, me.data(), me.size(), 0) < 0) {
        const std::string reason = std::strerror(errno);
        ::unlink(path_.c_str());
        ::close(fd_);
        throw Error(where, "cannot write the lock file '" + path_ + "': " + reason);
    }
}

OutputLock::~OutputLock() {
    ::unlink(path_.c_str());
    ::close(fd_);
}

}  // namespace jointkin
