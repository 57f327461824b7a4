// Reading an XML document through the registry. Structure is checked here
// (known elements in allowed places and numbers, known attributes of the right
// kind, required ones present); meaning is checked by whoever builds from the
// Element tree (model_xml.h, setup.h). Every problem is reported in one Error.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "jointkin/error.h"
#include "jointkin/registry.h"

namespace jointkin {

/// One validated element: attributes with defaults filled in, children, text.
class Element {
  public:
    const std::string& getType() const { return type_; }
    const std::string& getFile() const { return file_; }
    int getLine() const { return line_; }
    ErrorContext at(const std::string& attribute = "") const;

    /// True when the attribute was written in the document (not a default).
    bool isGiven(const std::string& property) const;
    /// Attribute text (or its default; "" if neither).
    const std::string& getText(const std::string& property) const;
    double getNumber(const std::string& property) const;  ///< 0 if absent without default
    long getInteger(const std::string& property) const;
    /// A Number property in degrees ("deg"), in radians.
    double getAngle(const std::string& property) const;
    /// A Text property holding space-separated finite numbers; nullopt if an
    /// item is not one.
    std::optional<std::vector<double>> getNumbers(const std::string& property) const;
    std::vector<std::string> getLabels(const std::string& property) const;
    /// A Path property resolved against the document's folder.
    std::string getPath(const std::string& property) const;
    /// The element's free text, trimmed.
    const std::string& getBody() const { return body_; }

    const std::vector<Element>& getChildren() const { return children_; }
    /// Children of one type, or of one category when given as "<Category>".
    std::vector<const Element*> findChildren(const std::string& typeOrCategory) const;
    const Element* findChild(const std::string& typeOrCategory) const;

    const TypeInfo& getTypeInfo() const { return *info_; }

  private:
    friend class DocumentReader;
    const TypeInfo* info_ = nullptr;
    std::string type_, file_, folder_, body_;
    int line_ = 0;
    std::map<std::string, std::string> values_;
    std::map<std::string, bool> given_;
    std::vector<Element> children_;
};

/// Reads `text` (from `file`, for messages and relative paths), whose root
/// must be of type `rootType`. An element holding only a `file` attribute is
/// replaced by the root element of that file (same type required), so parts
/// of a document can live in files of their own.
Element readDocumentText(const std::string& text, const std::string& file,
                         const std::string& rootType, const Registry& registry = Registry::get());
Element readDocumentFile(const std::string& file, const std::string& rootType,
                         const Registry& registry = Registry::get());

/// The same without throwing: problems go to `errors`, and the tree holds
/// whatever could be read (absent required attributes read as "", unknown
/// elements are left out), so a builder can add its own checks and the user
/// sees every problem at once. An empty getType() means no usable root.
Element readDocumentText(const std::string& text, const std::string& file,
                         const std::string& rootType, ErrorCollector& errors,
                         const Registry& registry = Registry::get());
/// Reads a file's text; Error naming the file if it cannot be read (or if
/// it is not a regular file, or larger than the limit of docs/inputs.md).
std::string readDocumentSource(const std::string& file);

/// The files the tree under `root` was read from through includes (file=),
/// each once, in document order, without root.getFile() itself.
std::vector<std::string> listIncludedFiles(const Element& root);

}  // namespace jointkin
