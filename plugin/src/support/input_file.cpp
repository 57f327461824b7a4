#include "support/input_file.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <optional>

#include "support/text.h"

namespace jointkin {
namespace {

constexpr std::uint64_t kMiB = std::uint64_t(1) << 20;

struct KindInfo {
    const char* what;      // "a trial", for messages
    const char* variable;  // the environment variable of its limit
    std::uint64_t defaultLimit_MiB;
};

KindInfo describe(InputKind kind) {
    switch (kind) {
        case InputKind::Trial:
            return {"a trial", "JOINTKIN_MAX_TRIAL_MB", 4096};
        case InputKind::Document:
            return {"an XML document", "JOINTKIN_MAX_XML_MB", 64};
        case InputKind::Result:
            return {"a result file", nullptr, 0};
    }
    return {"file", "", 0};
}

const char* describeType(mode_t mode) {
    if (S_ISDIR(mode)) return "a folder";
    if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
    if (S_ISCHR(mode)) return "a character device";
    if (S_ISBLK(mode)) return "a block device";
    if (S_ISSOCK(mode)) return "a socket";
    return "not a regular file";
}

}  // namespace

std::uint64_t findInputSizeLimit(InputKind kind) {
    const KindInfo info = describe(kind);
    if (!info.variable) return UINT64_MAX;  // no limit
    const char* value = std::getenv(info.variable);
    if (!value || !*value) return info.defaultLimit_MiB * kMiB;
    const std::optional<long> mib = text::parseInteger(value);
    if (!mib || *mib <= 0 || static_cast<std::uint64_t>(*mib) > (UINT64_MAX >> 20))
        throw Error(std::string(info.variable) + "='" + value +
                    "' is not a positive whole number of MiB");
    return static_cast<std::uint64_t>(*mib) * kMiB;
}

std::uint64_t checkInputFile(const std::string& path, InputKind kind, const ErrorContext& where) {
    const KindInfo info = describe(kind);
    // The message names the file once: as the error's file or in the text.
    const std::string named = where.file == path ? "the file" : "'" + path + "'";
    struct stat status {};
    if (::stat(path.c_str(), &status) != 0)
        throw Error(where, "cannot open " + named + ": " + std::strerror(errno));
    if (!S_ISREG(status.st_mode))
        throw Error(where, named + " is " + describeType(status.st_mode) +
                               "; only regular files are read as " + info.what);
    const auto size = static_cast<std::uint64_t>(status.st_size);
    std::uint64_t limit = 0;
    try {
        limit = findInputSizeLimit(kind);
    } catch (const Error& e) {
        throw Error(where, "cannot check the size of " + named + ": " + e.detail());
    }
    if (size > limit)
        throw Error(where, named + " is " + std::to_string((size + kMiB - 1) / kMiB) +
                               " MiB, more than the " + std::to_string(limit / kMiB) + " MiB " +
                               info.what + " may have (set " + info.variable +
                               " to a larger number of MiB to read it)");
    return size;
}

std::uint64_t checkInputFile(const std::string& path, InputKind kind) {
    return checkInputFile(path, kind, ErrorContext{path, 0, "", -1});
}

}  // namespace jointkin
