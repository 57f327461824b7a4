#include "fuzz_support.h"

#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <set>

namespace jointkin::fuzz {
namespace {

[[noreturn]] void failInvariant(const std::string& what) {
    std::fprintf(stderr, "jointkin fuzz invariant broken: %s\n", what.c_str());
    std::abort();
}

[[noreturn]] void failSystem(const char* call) {
    std::fprintf(stderr, "jointkin fuzz: %s failed: %s\n", call, std::strerror(errno));
    std::abort();
}

}  // namespace

std::string writeInputFile(const std::uint8_t* data, std::size_t size) {
    static const int fd = memfd_create("jointkin-fuzz-input", MFD_CLOEXEC);
    if (fd < 0) failSystem("memfd_create");
    if (ftruncate(fd, 0) != 0) failSystem("ftruncate");
    std::size_t written = 0;
    while (written < size) {
        const ssize_t n = pwrite(fd, data + written, size - written, static_cast<off_t>(written));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) failSystem("pwrite");
        written += static_cast<std::size_t>(n);
    }
    return "/proc/self/fd/" + std::to_string(fd);
}

void checkTrial(const MarkerTrial& trial, NanRule nanRule) {
    if (trial.labels.size() != trial.positions.size())
        failInvariant(std::to_string(trial.labels.size()) + " labels but " +
                      std::to_string(trial.positions.size()) + " position matrices");
    std::set<std::string> seen;
    for (std::size_t m = 0; m < trial.labels.size(); ++m) {
        if (!seen.insert(trial.labels[m]).second)
            failInvariant("label '" + trial.labels[m] + "' appears twice");
        const Eigen::Matrix3Xd& p = trial.positions[m];
        if (p.cols() != trial.frameCount())
            failInvariant("marker '" + trial.labels[m] + "' has " + std::to_string(p.cols()) +
                          " frames, the trial " + std::to_string(trial.frameCount()));
        if (nanRule != NanRule::AllThree) continue;
        for (Eigen::Index f = 0; f < p.cols(); ++f) {
            const int nans = std::isnan(p(0, f)) + std::isnan(p(1, f)) + std::isnan(p(2, f));
            if (nans != 0 && nans != 3)
                failInvariant("marker '" + trial.labels[m] + "' frame " + std::to_string(f) +
                              " is NaN in " + std::to_string(nans) + " of 3 coordinates");
        }
    }
}

void checkC3dFile(const C3dFile& file) {
    const std::size_t points = file.labels.size();
    if (file.points.size() != points || file.residuals.size() != points)
        failInvariant(std::to_string(points) + " labels, " + std::to_string(file.points.size()) +
                      " point matrices, " + std::to_string(file.residuals.size()) +
                      " residual rows");
    for (std::size_t m = 0; m < points; ++m)
        if (file.points[m].cols() != file.frameCount() ||
            file.residuals[m].cols() != file.frameCount())
            failInvariant("point " + std::to_string(m + 1) + " does not have " +
                          std::to_string(file.frameCount()) + " frames");
}

}  // namespace jointkin::fuzz
