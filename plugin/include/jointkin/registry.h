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
    /// Non-empty: the property is an old spelling, still read; says what to
    /// write instead. The model reader warns where one is given
    /// (Model::warnings); templates mark it in their comment only.
    std::string deprecated;
    /// An optional property that templates show empty, to fill in: the usual
    /// one of alternatives the type's builder asks for (ThreeMarkerFrame's
    /// x_axis of x_axis, y_axis, z_axis).
    bool inTemplate = false;
};

/// A child slot: `element` is a type name, or a category in angle brackets
/// ("<TechnicalFrameRule>") meaning any registered type of that category.
struct ChildInfo {
    std::string element;
    int min = 0;
    int max = 1;  ///< -1: any number
    std::string doc;
    /// An optional child that templates show once: the usual one of
    /// alternatives (a Segment's TechnicalFrame and AnatomicalFrame).
    bool inTemplate = false;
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

/// ChildInfo::max of a slot that takes any number of children.
constexpr int kAnyNumber = -1;

/// Declares a type by named calls; the one way types are written, built-in
/// or in an extension (tests/extension/test_extension.cpp is the tutorial):
///
///     registry.add(TypeBuilder("CentroidFrame", "TechnicalFrameRule")
///                      .doc("The three-marker axes with the origin at the centroid.")
///                      .label("a", "origin-side marker")
///                      .number("min_angle_deg", "deg", "frames this flat are flagged")
///                      .byDefault("1")
///                      .range(0.001, 89.999)
///                      .frameRule(makeCentroidFrame));
///
/// Each property call adds one property, required unless optional() or
/// byDefault() follows it; unit() and range() also change the property just
/// added. A type with an angleConvention() factory gets what every convention
/// shares unless it declares them itself: `name` (first), `gimbal_margin_deg`,
/// `continuous` and three Angle children (last), as the built-in AngleSet.
class TypeBuilder {
  public:
    /// `name` is the XML element name; `category` e.g. "TechnicalFrameRule".
    TypeBuilder(std::string name, std::string category);
    /// What the type is, one or two sentences.
    TypeBuilder& doc(std::string text);

    /// Properties (attributes); `doc` is one line.
    TypeBuilder& text(std::string property, std::string doc);
    TypeBuilder& name(std::string property, std::string doc);  ///< ValueKind::Name
    TypeBuilder& label(std::string property, std::string doc);
    TypeBuilder& labels(std::string property, std::string doc);
    TypeBuilder& number(std::string property, std::string unit, std::string doc);
    TypeBuilder& integer(std::string property, std::string doc);
    TypeBuilder& choice(std::string property, std::vector<std::string> choices, std::string doc);
    TypeBuilder& path(std::string property, std::string doc);
    /// The property just added may be absent, with no default.
    TypeBuilder& optional();
    /// The property just added may be absent and then reads `value`.
    TypeBuilder& byDefault(std::string value);
    /// The unit of the property just added ("deg", "Hz", "m").
    TypeBuilder& unit(std::string unit);
    /// The inclusive range of the Number or Integer just added.
    TypeBuilder& range(double min, double max);
    /// The property just added is an old spelling, optional, still read;
    /// `instead` says what to write now.
    TypeBuilder& deprecated(std::string instead);
    /// The optional property or child just added is shown in templates
    /// (PropertyInfo::inTemplate, ChildInfo::inTemplate).
    TypeBuilder& inTemplate();

    /// A child slot, `min` to `max` (or kAnyNumber) elements of type or
    /// category `element` ("<TechnicalFrameRule>": any type of it).
    TypeBuilder& child(std::string element, int min, int max, std::string doc);
    /// The element holds free text (a description).
    TypeBuilder& takesText();

    /// Factories of the extensible categories.
    TypeBuilder& frameRule(
        std::function<std::shared_ptr<const TechnicalFrameRule>(const Element&)> factory);
    TypeBuilder& angleConvention(
        std::function<std::shared_ptr<const AngleConvention>(const Element&)> factory);

    TypeInfo build() const;

  private:
    TypeBuilder& addProperty(std::string property, ValueKind kind, std::string doc);
    PropertyInfo& getLast();
    TypeInfo type_;
    bool isChildLast_ = false;  ///< the last call added a child, not a property
};

/// All registered types. The built-in ones are there from the start.
class Registry {
  public:
    /// The process-wide registry, with the built-in types registered.
    static Registry& get();

    /// Adds a type; throws Error if the name is taken or the info
    /// inconsistent, and for a Landmark type from an extension (landmark
    /// kinds are built in: ModelBuilder and the kinematics know each one).
    void add(TypeInfo type);
    void add(const TypeBuilder& type) { add(type.build()); }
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
