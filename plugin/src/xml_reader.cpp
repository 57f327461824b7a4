#include "xml_reader.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace jointkin {

XmlElementReader::XmlElementReader(const tinyxml2::XMLElement& element, const std::string& file,
                                   ErrorCollector& errors)
    : element_(element), file_(file), errors_(errors) {}

ErrorContext XmlElementReader::at(const std::string& attribute) const {
    std::string item = "<" + std::string(element_.Name());
    if (!attribute.empty()) item += " " + attribute + "=...";
    item += ">";
    return ErrorContext{file_, element_.GetLineNum(), item, -1};
}

void XmlElementReader::addError(const std::string& what, const std::string& attribute) const {
    errors_.add(at(attribute), what);
}

std::optional<std::string> XmlElementReader::findString(const char* name) {
    asked_.insert(name);
    const char* value = element_.Attribute(name);
    if (!value) return std::nullopt;
    return std::string(value);
}

std::string XmlElementReader::requireString(const char* name) {
    const std::optional<std::string> value = findString(name);
    if (!value) {
        addError(std::string("required attribute '") + name + "' is missing");
        return "";
    }
    if (value->empty()) {
        addError(std::string("attribute '") + name + "' is empty", name);
        return "";
    }
    return *value;
}

std::optional<double> XmlElementReader::findDouble(const char* name) {
    const std::optional<std::string> text = findString(name);
    if (!text) return std::nullopt;
    const char* begin = text->c_str();
    char* end = nullptr;
    errno = 0;
    const double value = std::strtod(begin, &end);
    while (end && (*end == ' ' || *end == '\t')) ++end;
    if (end == begin || *end != '\0' || errno == ERANGE || !std::isfinite(value)) {
        addError("'" + *text + "' is not a number", name);
        return std::nullopt;
    }
    return value;
}

double XmlElementReader::requireDouble(const char* name) {
    if (!element_.Attribute(name)) {
        asked_.insert(name);
        addError(std::string("required attribute '") + name + "' is missing");
        return 0;
    }
    return findDouble(name).value_or(0);
}

std::optional<long> XmlElementReader::findInteger(const char* name) {
    const std::optional<std::string> text = findString(name);
    if (!text) return std::nullopt;
    const char* begin = text->c_str();
    char* end = nullptr;
    errno = 0;
    const long value = std::strtol(begin, &end, 10);
    if (end == begin || *end != '\0' || errno == ERANGE) {
        addError("'" + *text + "' is not a whole number", name);
        return std::nullopt;
    }
    return value;
}

std::vector<const tinyxml2::XMLElement*> XmlElementReader::children() const {
    std::vector<const tinyxml2::XMLElement*> list;
    for (const tinyxml2::XMLElement* c = element_.FirstChildElement(); c;
         c = c->NextSiblingElement())
        list.push_back(c);
    return list;
}

void XmlElementReader::rejectText() {
    for (const tinyxml2::XMLNode* n = element_.FirstChild(); n; n = n->NextSibling()) {
        const tinyxml2::XMLText* text = n->ToText();
        if (!text) continue;
        const std::string value = text->Value();
        if (value.find_first_not_of(" \t\r\n") != std::string::npos)
            errors_.add(
                ErrorContext{file_, n->GetLineNum(), "<" + std::string(element_.Name()) + ">", -1},
                "unexpected text '" + value.substr(0, 40) + "'");
    }
}

void XmlElementReader::finish() {
    for (const tinyxml2::XMLAttribute* a = element_.FirstAttribute(); a; a = a->Next()) {
        if (asked_.count(a->Name())) continue;
        std::string known;
        for (const std::string& k : asked_) known += (known.empty() ? "" : ", ") + k;
        errors_.add(
            ErrorContext{file_, a->GetLineNum(), "<" + std::string(element_.Name()) + ">", -1},
            "unknown attribute '" + std::string(a->Name()) + "'" +
                (known.empty() ? " (this element takes none)"
                               : " (expected one of: " + known + ")"));
    }
}

void parseXmlDocument(tinyxml2::XMLDocument& document, const std::string& text,
                      const std::string& file) {
    if (document.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS) {
        const char* detail = document.ErrorStr();
        throw Error(ErrorContext{file, document.ErrorLineNum(), "", -1},
                    std::string("malformed XML: ") + (detail ? detail : "parse error"));
    }
}

}  // namespace jointkin
