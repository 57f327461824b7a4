#include "jointkin/error.h"

#include <sstream>

namespace jointkin {

std::string formatErrorMessage(const ErrorContext& where, const std::string& what) {
    std::ostringstream out;
    if (!where.file.empty()) {
        out << where.file;
        if (where.line > 0) out << ':' << where.line;
        out << ": ";
    }
    if (!where.item.empty()) out << where.item << ": ";
    out << what;
    if (where.frame >= 0) out << " (frame " << where.frame << ')';
    return out.str();
}

Error::Error(const ErrorContext& where, const std::string& what)
    : std::runtime_error(formatErrorMessage(where, what)), where_(where), detail_(what) {}

void ErrorCollector::add(const ErrorContext& where, const std::string& what) {
    errors_.emplace_back(where, what);
}

void ErrorCollector::throwIfAny() const {
    if (errors_.empty()) return;
    if (errors_.size() == 1) throw errors_.front();
    std::ostringstream out;
    out << errors_.size() << " problems:";
    for (const Error& e : errors_) out << "\n  " << e.what();
    // Each listed line carries its own location; the combined error keeps the
    // file so callers can still tell which document failed.
    throw Error(ErrorContext{errors_.front().where().file, 0, "", -1}, out.str());
}

}  // namespace jointkin
