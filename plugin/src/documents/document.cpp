// Validating XML documents against the registry.
#include "jointkin/document.h"

#include <tinyxml2.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <list>
#include <optional>
#include <set>
#include <sstream>

#include "jointkin/units.h"
#include "support/input_file.h"
#include "support/text.h"

namespace jointkin {
namespace {

using text::formatNumber;
using text::parseInteger;
using text::parseNumber;
using text::trim;

std::string readFileText(const std::string& path, const ErrorContext& where) {
    checkInputFile(path, InputKind::Document, where);
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(where, "cannot open '" + path + "'");
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

bool isItemName(const std::string& name) {
    if (name.empty() || name[0] == '.') return false;
    for (char c : name)
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
              c == '_' || c == '-' || c == '.'))
            return false;
    return true;
}

// Whether a child slot takes an element of `type`: a slot names either one
// type ("Joint") or a whole category in angle brackets ("<TechnicalFrameRule>").
bool slotAccepts(const ChildInfo& slot, const TypeInfo& type) {
    if (!slot.element.empty() && slot.element.front() == '<')
        return slot.element == "<" + type.category + ">";
    return slot.element == type.name;
}

}  // namespace

ErrorContext Element::at(const std::string& attribute) const {
    return ErrorContext{
        file_, line_, "<" + type_ + (attribute.empty() ? "" : " " + attribute + "=...") + ">", -1};
}

bool Element::isGiven(const std::string& property) const {
    const auto it = given_.find(property);
    return it != given_.end() && it->second;
}

const std::string& Element::getText(const std::string& property) const {
    static const std::string empty;
    const auto it = values_.find(property);
    return it == values_.end() ? empty : it->second;
}

double Element::getNumber(const std::string& property) const {
    return parseNumber(trim(getText(property))).value_or(0.0);
}

long Element::getInteger(const std::string& property) const {
    return parseInteger(trim(getText(property))).value_or(0);
}

double Element::getAngle(const std::string& property) const {
    assert(info_ && info_->findProperty(property) && info_->findProperty(property)->unit == "deg");
    return getNumber(property) * radiansPer(AngleUnit::Degree);
}

std::optional<std::vector<double>> Element::getNumbers(const std::string& property) const {
    std::istringstream in(getText(property));
    std::vector<double> values;
    for (std::string item; in >> item;) {
        const std::optional<double> v = parseNumber(item);
        if (!v) return std::nullopt;
        values.push_back(*v);
    }
    return values;
}

std::vector<std::string> Element::getLabels(const std::string& property) const {
    std::istringstream in(getText(property));
    std::vector<std::string> labels;
    for (std::string l; in >> l;) labels.push_back(l);
    return labels;
}

std::string Element::getPath(const std::string& property) const {
    const std::string& text = getText(property);
    if (text.empty()) return text;
    const std::filesystem::path p(text);
    return p.is_absolute() ? text
                           : (std::filesystem::path(folder_) / p).lexically_normal().string();
}

std::vector<const Element*> Element::findChildren(const std::string& typeOrCategory) const {
    std::vector<const Element*> found;
    for (const Element& c : children_) {
        const bool category = !typeOrCategory.empty() && typeOrCategory.front() == '<';
        if (category ? "<" + c.info_->category + ">" == typeOrCategory : c.type_ == typeOrCategory)
            found.push_back(&c);
    }
    return found;
}

const Element* Element::findChild(const std::string& typeOrCategory) const {
    const std::vector<const Element*> found = findChildren(typeOrCategory);
    return found.empty() ? nullptr : found.front();
}

class DocumentReader {
  public:
    DocumentReader(const Registry& registry, ErrorCollector& errors)
        : registry_(registry), errors_(errors) {}

    Element readText(const std::string& text, const std::string& file,
                     const std::string& rootType) {
        tinyxml2::XMLDocument& document = documents_.emplace_back();
        if (document.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS) {
            errors_.add(
                {file, document.ErrorLineNum(), "", -1},
                std::string("malformed XML: ") + (document.ErrorStr() ? document.ErrorStr() : ""));
            return Element();
        }
        const tinyxml2::XMLElement* root = document.RootElement();
        if (!root) {
            errors_.add({file, 0, "", -1}, "the document has no root element");
            return Element();
        }
        if (rootType != root->Name()) {
            errors_.add({file, root->GetLineNum(), "<" + std::string(root->Name()) + ">", -1},
                        "the root element must be <" + rootType + ">");
            return Element();
        }
        return readElement(*root, file);
    }

  private:
    Element readElement(const tinyxml2::XMLElement& xml, const std::string& file) {
        Element e;
        e.type_ = xml.Name();
        e.file_ = file;
        e.line_ = xml.GetLineNum();
        e.folder_ = std::filesystem::path(file).parent_path().string();
        e.info_ = registry_.find(e.type_);
        if (!e.info_) {  // callers check placement; here only existence
            errors_.add(e.at(),
                        "unknown element (not a registered type; jointkin info lists them)");
            return e;
        }
        if (const char* include = xml.Attribute("file")) return readInclude(xml, e, include);
        readAttributes(xml, e);
        readBody(xml, e);
        readChildren(xml, e);
        return e;
    }

    Element readInclude(const tinyxml2::XMLElement& xml, const Element& at,
                        const std::string& path) {
        if (xml.FirstAttribute()->Next() || xml.FirstChildElement())
            errors_.add(at.at("file"),
                        "an element with file= holds nothing else: it is read from that file");
        const std::string resolved =
            std::filesystem::path(path).is_absolute()
                ? path
                : (std::filesystem::path(at.folder_) / path).lexically_normal().string();
        if (!included_.insert(resolved).second) {
            errors_.add(at.at("file"), "'" + resolved + "' includes itself");
            return at;
        }
        std::string text;
        try {
            text = readFileText(resolved, at.at("file"));
        } catch (const Error& error) {
            errors_.add(error.where(), error.detail());
            return at;
        }
        Element e = readText(text, resolved, at.type_);
        included_.erase(resolved);
        return e;
    }

    void readAttributes(const tinyxml2::XMLElement& xml, Element& e) {
        const TypeInfo& info = *e.info_;
        for (const tinyxml2::XMLAttribute* a = xml.FirstAttribute(); a; a = a->Next()) {
            const PropertyInfo* p = info.findProperty(a->Name());
            const ErrorContext where{e.file_, a->GetLineNum(),
                                     "<" + e.type_ + " " + a->Name() + "=...>", -1};
            if (!p) {
                std::string known;
                for (const PropertyInfo& q : info.properties)
                    known += (known.empty() ? "" : ", ") + q.name;
                errors_.add(where, "unknown attribute '" + std::string(a->Name()) + "' (" +
                                       (known.empty() ? "this element takes none"
                                                      : "expected one of: " + known) +
                                       ")");
                continue;
            }
            const std::string value = a->Value();
            if (const std::string problem = checkValue(*p, value); !problem.empty())
                errors_.add(where, problem + " (" + p->name +
                                       (p->unit.empty() ? "" : ", in " + p->unit) +
                                       (p->doc.empty() ? "" : ": " + p->doc) + ")");
            e.values_[p->name] = value;
            e.given_[p->name] = true;
        }
        for (const PropertyInfo& p : info.properties) {
            if (e.given_.count(p.name)) continue;
            if (p.required)
                errors_.add(e.at(),
                            "required attribute '" + p.name + "' is missing (" + p.doc + ")");
            else
                e.values_[p.name] = p.defaultValue;
        }
    }

    static std::string checkValue(const PropertyInfo& p, const std::string& value) {
        const std::string quoted = "'" + value + "'";
        switch (p.kind) {
            case ValueKind::Text:
            case ValueKind::Path:
                if (p.required && trim(value).empty()) return "must not be empty";
                return "";
            case ValueKind::Name:
                return isItemName(value)
                           ? ""
                           : quoted + " is not a valid name (letters, digits, '_', '-', '.')";
            case ValueKind::Label:
                return !value.empty() && value.find_first_of(" \t") == std::string::npos
                           ? ""
                           : quoted + " is not a label (non-empty, no spaces)";
            case ValueKind::Labels:
                return trim(value).empty()
                           ? "is empty: it needs at least one label (space separated)"
                           : "";
            case ValueKind::Number: {
                const std::optional<double> v = parseNumber(trim(value));
                if (!v) return quoted + " is not a number";
                if (*v < p.min || *v > p.max)
                    return quoted + " is outside [" + formatNumber(p.min) + ", " +
                           formatNumber(p.max) + "]";
                return "";
            }
            case ValueKind::Integer: {
                const std::optional<long> v = parseInteger(trim(value));
                if (!v) return quoted + " is not a whole number";
                if (static_cast<double>(*v) < p.min || static_cast<double>(*v) > p.max)
                    return quoted + " is outside [" + formatNumber(p.min) + ", " +
                           formatNumber(p.max) + "]";
                return "";
            }
            case ValueKind::Choice:
                for (const std::string& c : p.choices)
                    if (c == value) return "";
                {
                    std::string list;
                    for (const std::string& c : p.choices) list += (list.empty() ? "" : ", ") + c;
                    return quoted + " is not one of: " + list;
                }
        }
        return "";
    }

    void readBody(const tinyxml2::XMLElement& xml, Element& e) {
        std::string body;
        for (const tinyxml2::XMLNode* n = xml.FirstChild(); n; n = n->NextSibling())
            if (const tinyxml2::XMLText* t = n->ToText()) body += t->Value();
        e.body_ = trim(body);
        if (!e.body_.empty() && !e.info_->takesText)
            errors_.add(e.at(), "unexpected text '" + e.body_.substr(0, 40) +
                                    "' (this element holds no text)");
    }

    void readChildren(const tinyxml2::XMLElement& xml, Element& e) {
        const TypeInfo& info = *e.info_;
        std::vector<int> counts(info.children.size(), 0);
        for (const tinyxml2::XMLElement* c = xml.FirstChildElement(); c;
             c = c->NextSiblingElement()) {
            const TypeInfo* childInfo = registry_.find(c->Name());
            int slot = -1;
            for (size_t s = 0; childInfo && s < info.children.size(); ++s)
                if (slotAccepts(info.children[s], *childInfo)) slot = static_cast<int>(s);
            if (slot < 0) {
                std::string allowed;
                for (const ChildInfo& s : info.children)
                    allowed += (allowed.empty() ? "" : ", ") + s.element;
                errors_.add({e.file_, c->GetLineNum(), "<" + std::string(c->Name()) + ">", -1},
                            std::string(childInfo ? "element not allowed" : "unknown element") +
                                " inside <" + e.type_ + "> (" +
                                (allowed.empty() ? "it takes no elements" : "expected " + allowed) +
                                ")");
                continue;
            }
            ++counts[slot];
            e.children_.push_back(readElement(*c, e.file_));
        }
        for (size_t s = 0; s < info.children.size(); ++s) {
            const ChildInfo& slot = info.children[s];
            if (counts[s] < slot.min)
                errors_.add(e.at(),
                            "needs " +
                                std::string(slot.min == slot.max ? "exactly " : "at least ") +
                                std::to_string(slot.min) + " " + slot.element + ", found " +
                                std::to_string(counts[s]));
            else if (slot.max >= 0 && counts[s] > slot.max)
                errors_.add(e.at(), "takes at most " + std::to_string(slot.max) + " " +
                                        slot.element + ", found " + std::to_string(counts[s]));
        }
    }

    const Registry& registry_;
    ErrorCollector& errors_;
    std::list<tinyxml2::XMLDocument> documents_;
    std::set<std::string> included_;
};

Element readDocumentText(const std::string& text, const std::string& file,
                         const std::string& rootType, ErrorCollector& errors,
                         const Registry& registry) {
    return DocumentReader(registry, errors).readText(text, file, rootType);
}

Element readDocumentText(const std::string& text, const std::string& file,
                         const std::string& rootType, const Registry& registry) {
    ErrorCollector errors;
    Element root = readDocumentText(text, file, rootType, errors, registry);
    errors.throwIfAny();
    return root;
}

std::string readDocumentSource(const std::string& file) {
    return readFileText(file, {file, 0, "", -1});
}

std::vector<std::string> listIncludedFiles(const Element& root) {
    std::vector<std::string> files;
    std::vector<const Element*> todo = {&root};
    while (!todo.empty()) {
        const Element* e = todo.back();
        todo.pop_back();
        if (e->getFile() != root.getFile() &&
            std::find(files.begin(), files.end(), e->getFile()) == files.end())
            files.push_back(e->getFile());
        const std::vector<Element>& children = e->getChildren();
        for (auto it = children.rbegin(); it != children.rend(); ++it) todo.push_back(&*it);
    }
    return files;
}

Element readDocumentFile(const std::string& file, const std::string& rootType,
                         const Registry& registry) {
    return readDocumentText(readDocumentSource(file), file, rootType, registry);
}

}  // namespace jointkin
