// User errors: one exception type that says where the problem is.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace jointkin {

/// Where a user error was found. Empty fields are left out of the message.
struct ErrorContext {
    std::string file;  ///< input file (model, setup, trial or output)
    int line = 0;      ///< 1-based line in `file`, 0 if not applicable
    std::string item;  ///< element, attribute, marker, parameter or dataset
    long frame = -1;   ///< 0-based frame index, -1 if not applicable
};

/// A mistake in the user's input (file, XML, marker names, units).
/// Internal bugs are asserts, never this type. The message reads
/// "file:line: item: what (frame N)" so editors can jump to it.
class Error : public std::runtime_error {
  public:
    Error(const ErrorContext& where, const std::string& what);
    explicit Error(const std::string& what) : Error(ErrorContext{}, what) {}

    const ErrorContext& where() const { return where_; }
    /// The message without the location prefix.
    const std::string& detail() const { return detail_; }

  private:
    ErrorContext where_;
    std::string detail_;
};

/// Collects every problem of one document before throwing, so a user fixes
/// them all in one pass. throwIfAny() throws one Error listing them all.
class ErrorCollector {
  public:
    void add(const ErrorContext& where, const std::string& what);
    bool empty() const { return errors_.empty(); }
    const std::vector<Error>& errors() const { return errors_; }
    void throwIfAny() const;

  private:
    std::vector<Error> errors_;
};

/// Formats "file:line: item: what (frame N)".
std::string formatErrorMessage(const ErrorContext& where, const std::string& what);

}  // namespace jointkin
