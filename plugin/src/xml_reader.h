// Strict reading of one XML element (private to the library): every attribute
// the caller does not ask for is reported as unknown by finish(), and every
// problem goes to an ErrorCollector with file and line.
#pragma once

#include <tinyxml2.h>

#include <optional>
#include <set>
#include <string>
#include <vector>

#include "jointkin/error.h"

namespace jointkin {

class XmlElementReader {
  public:
    XmlElementReader(const tinyxml2::XMLElement& element, const std::string& file,
                     ErrorCollector& errors);

    const tinyxml2::XMLElement& element() const { return element_; }
    int line() const { return element_.GetLineNum(); }
    /// Context naming this element, or "<Element attribute=...>".
    ErrorContext at(const std::string& attribute = "") const;
    void addError(const std::string& what, const std::string& attribute = "") const;

    /// A required attribute; records an error and returns "" if absent or empty.
    std::string requireString(const char* name);
    std::optional<std::string> findString(const char* name);
    /// A number; records an error on text that is not a finite number.
    std::optional<double> findDouble(const char* name);
    double requireDouble(const char* name);
    std::optional<long> findInteger(const char* name);

    /// Child elements, in document order.
    std::vector<const tinyxml2::XMLElement*> children() const;
    /// Reports the element's text as an error if it holds any (non-space).
    void rejectText();
    /// Reports every attribute not asked for.
    void finish();

  private:
    const tinyxml2::XMLElement& element_;
    std::string file_;
    ErrorCollector& errors_;
    std::set<std::string> asked_;
};

/// Parses `text`; throws Error with file and tinyxml2's line on malformed XML.
void parseXmlDocument(tinyxml2::XMLDocument& document, const std::string& text,
                      const std::string& file);

}  // namespace jointkin
