#include "results/result_layout.h"

#include <ctime>

#include "jointkin/error.h"
#include "jointkin/result_file.h"
#include "jointkin/version.h"
#include "support/input_file.h"

namespace jointkin {
namespace {

const char* const kFormatName = "jointkin-results";

std::string makeUtcTimestamp() {
    const std::time_t now = std::time(nullptr);
    std::tm utc{};
    gmtime_r(&now, &utc);
    char text[32];
    std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
    return text;
}

}  // namespace

void writeRootAttributes(const h5::Location& root, const std::string& angleUnit) {
    h5::writeAttribute(root.id, root, "format", std::string(kFormatName));
    h5::writeAttribute(root.id, root, "format_version_major",
                       static_cast<long>(kFormatVersionMajor));
    h5::writeAttribute(root.id, root, "format_version_minor",
                       static_cast<long>(kFormatVersionMinor));
    h5::writeAttribute(root.id, root, "program", std::string("jointkin"));
    h5::writeAttribute(root.id, root, "program_version", std::string(kVersion));
    h5::writeAttribute(root.id, root, "created_utc", makeUtcTimestamp());
    h5::writeAttribute(root.id, root, "angle_unit", angleUnit);
    h5::writeAttribute(root.id, root, "length_unit", std::string("m"));
    h5::writeAttribute(root.id, root, "time_unit", std::string("s"));
}

h5::Handle openResultFile(const std::string& path) {
    checkInputFile(path, InputKind::Result);  // a FIFO would block HDF5's open forever
    h5::Handle file = h5::openFile(path);
    const h5::Location root{file.get(), path, "/"};
    if (h5::readTextAttribute(root.id, root, "format").value_or("") != kFormatName)
        throw Error(ErrorContext{path, 0, "/", -1},
                    "not a jointkin result file (no format attribute)");
    const long major = h5::readIntAttribute(root.id, root, "format_version_major").value_or(-1);
    if (major != kFormatVersionMajor)
        throw Error(ErrorContext{path, 0, "/", -1},
                    "result format major version " + std::to_string(major) +
                        ", this jointkin reads " + std::to_string(kFormatVersionMajor));
    return file;
}

}  // namespace jointkin
