// The registry of document types, after OpenSim's object registry: every
// element a model or setup document may hold is a registered type with its XML
// name, its properties (attributes) and the children it takes. Documents are
// validated against it in one pass (document.h); extension libraries add types
// at run time (extension.h).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace jointkin {

class Element;
class TechnicalFrameRule;
class AngleConvention;

/// What an attribute's text must be.
enum class ValueKind {
    Text,     ///< any text
    Name,     ///< an item name: letters, digits, '_', '-', '.' (becomes an HDF5 name)
    Label,    ///< a marker or point label: any text without spaces
    Labels,   ///< a space-separated list of labels, at least one
    Number,   ///< a finite decimal number, in the property's unit
    Integer,  ///< a whole number
    Choice,   ///< one of `choices`
    Path,     ///< a file path, relative to the document's folder
};
const char* toString(ValueKind kind);

struct PropertyInfo {
    std::string name;
    ValueKind kind = ValueKind::Text;
    std::string unit;  ///< unit of a Number ("deg", "Hz", "m"), "" if none
    bool required = false;
    std::string defaultValue;          ///< XML text used when absent ("" = none)
    std::vector<std::string> choices;  ///< for Choice
    double min = -1e300, max = 1e300;  ///< inclusive range of a Number or Integer
    std::string doc;                   ///< one line
};

/// A child slot: `element` is a type name, or a category in angle brackets
/// ("<TechnicalFrameRule>") meaning any registered type of that category.
struct ChildInfo {
    std::string element;
    int min = 0;
    int max = 1;  ///< -1: any number
    std::string doc;
};

struct TypeInfo {
    std::string name;      ///< XML element name
    std::string category;  ///< e.g. "TechnicalFrameRule", "AngleConvention", "Document"
    std::string doc;       ///< what the type is, one or two sentences
    std::vector<PropertyInfo> properties;
    std::vector<ChildInfo> children;
    bool takesText = false;           ///< the element holds free text (a description)
    std::string origin = "built-in";  ///< "built-in" or the extension library

    /// Factories for the extensible categories (set for those types only).
    std::function<std::shared_ptr<const TechnicalFrameRule>(const Element&)> makeFrameRule;
    std::function<std::shared_ptr<const AngleConvention>(const Element&)> makeAngleConvention;

    const PropertyInfo* findProperty(const std::string& property) const;
};

/// A TypeInfo without factories (set them afterwards for the extensible categories).
TypeInfo makeTypeInfo(std::string name, std::string category, std::string doc,
                      std::vector<PropertyInfo> properties = {},
                      std::vector<ChildInfo> children = {}, bool takesText = false);

/// All registered types. The built-in ones are there from the start.
class Registry {
  public:
    /// The process-wide registry, with the built-in types registered.
    static Registry& get();

    /// Adds a type; throws Error if the name is taken or the info inconsistent.
    void add(TypeInfo type);
    /// nullptr if no type has that name.
    const TypeInfo* find(const std::string& name) const;
    /// Every type in registration order.
    std::vector<const TypeInfo*> list() const;
    /// Types of one category, in registration order.
    std::vector<const TypeInfo*> listCategory(const std::string& category) const;

    /// Types added from now on are marked as coming from `origin` (the
    /// extension loader sets the library path, then "built-in" again).
    void setOrigin(const std::string& origin) { origin_ = origin; }

  private:
    Registry();
    std::vector<std::unique_ptr<TypeInfo>> types_;
    std::string origin_ = "built-in";
};

/// A commented XML template of `type`: a comment with the doc line of the type
/// and of every property, then the element with every property (required ones
/// empty, optional ones at their default) and, nested, its required children.
std::string printTemplate(const TypeInfo& type, const Registry& registry);

/// A table of the types (no argument) or of one type's properties and children.
std::string printTypeInfo(const Registry& registry);
std::string printTypeInfo(const TypeInfo& type);

}  // namespace jointkin
