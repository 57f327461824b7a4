// The type registry, its template printer and its listing.
#include "jointkin/registry.h"

#include <algorithm>
#include <cassert>
#include <sstream>

#include "documents/builtin_types.h"
#include "jointkin/error.h"

namespace jointkin {

const char* toString(ValueKind kind) {
    switch (kind) {
        case ValueKind::Text:
            return "text";
        case ValueKind::Name:
            return "name";
        case ValueKind::Label:
            return "label";
        case ValueKind::Labels:
            return "labels";
        case ValueKind::Number:
            return "number";
        case ValueKind::Integer:
            return "integer";
        case ValueKind::Choice:
            return "choice";
        case ValueKind::Path:
            return "path";
    }
    return "text";
}

const PropertyInfo* TypeInfo::findProperty(const std::string& property) const {
    for (const PropertyInfo& p : properties)
        if (p.name == property) return &p;
    return nullptr;
}

TypeBuilder::TypeBuilder(std::string name, std::string category) {
    type_.name = std::move(name);
    type_.category = std::move(category);
}

TypeBuilder& TypeBuilder::doc(std::string text) {
    type_.doc = std::move(text);
    return *this;
}

TypeBuilder& TypeBuilder::addProperty(std::string property, ValueKind kind, std::string doc) {
    PropertyInfo p;
    p.name = std::move(property);
    p.kind = kind;
    p.required = true;
    p.doc = std::move(doc);
    type_.properties.push_back(std::move(p));
    isChildLast_ = false;
    return *this;
}

TypeBuilder& TypeBuilder::text(std::string property, std::string doc) {
    return addProperty(std::move(property), ValueKind::Text, std::move(doc));
}
TypeBuilder& TypeBuilder::name(std::string property, std::string doc) {
    return addProperty(std::move(property), ValueKind::Name, std::move(doc));
}
TypeBuilder& TypeBuilder::label(std::string property, std::string doc) {
    return addProperty(std::move(property), ValueKind::Label, std::move(doc));
}
TypeBuilder& TypeBuilder::labels(std::string property, std::string doc) {
    return addProperty(std::move(property), ValueKind::Labels, std::move(doc));
}
TypeBuilder& TypeBuilder::number(std::string property, std::string unit, std::string doc) {
    addProperty(std::move(property), ValueKind::Number, std::move(doc));
    getLast().unit = std::move(unit);
    return *this;
}
TypeBuilder& TypeBuilder::integer(std::string property, std::string doc) {
    return addProperty(std::move(property), ValueKind::Integer, std::move(doc));
}
TypeBuilder& TypeBuilder::choice(std::string property, std::vector<std::string> choices,
                                 std::string doc) {
    addProperty(std::move(property), ValueKind::Choice, std::move(doc));
    getLast().choices = std::move(choices);
    return *this;
}
TypeBuilder& TypeBuilder::path(std::string property, std::string doc) {
    return addProperty(std::move(property), ValueKind::Path, std::move(doc));
}

TypeBuilder& TypeBuilder::optional() {
    getLast().required = false;
    return *this;
}
TypeBuilder& TypeBuilder::byDefault(std::string value) {
    getLast().required = false;
    getLast().defaultValue = std::move(value);
    return *this;
}
TypeBuilder& TypeBuilder::unit(std::string unit) {
    getLast().unit = std::move(unit);
    return *this;
}
TypeBuilder& TypeBuilder::deprecated(std::string instead) {
    getLast().required = false;
    getLast().deprecated = std::move(instead);
    return *this;
}
TypeBuilder& TypeBuilder::inTemplate() {
    if (isChildLast_)
        type_.children.back().inTemplate = true;
    else
        getLast().inTemplate = true;
    return *this;
}
TypeBuilder& TypeBuilder::range(double min, double max) {
    getLast().min = min;
    getLast().max = max;
    return *this;
}

TypeBuilder& TypeBuilder::child(std::string element, int min, int max, std::string doc) {
    type_.children.push_back({std::move(element), min, max, std::move(doc)});
    isChildLast_ = true;
    return *this;
}
TypeBuilder& TypeBuilder::takesText() {
    type_.takesText = true;
    return *this;
}

TypeBuilder& TypeBuilder::frameRule(
    std::function<std::shared_ptr<const TechnicalFrameRule>(const Element&)> factory) {
    type_.makeFrameRule = std::move(factory);
    return *this;
}
TypeBuilder& TypeBuilder::angleConvention(
    std::function<std::shared_ptr<const AngleConvention>(const Element&)> factory) {
    type_.makeAngleConvention = std::move(factory);
    return *this;
}

PropertyInfo& TypeBuilder::getLast() {
    assert(!type_.properties.empty() && "a property modifier before any property");
    return type_.properties.back();
}

namespace {
// Every angle convention's `name`, `gimbal_margin_deg`, `continuous` and
// Angle slot (what ModelBuilder reads from any of them), where `type` has
// not declared its own.
void addSharedConventionItems(TypeInfo& type) {
    TypeBuilder shared("", "");
    shared.name("name", "dataset name")
        .number("gimbal_margin_deg", "deg", "frames this close to gimbal lock are flagged")
        .byDefault("1")
        .range(0, 44.999)
        .choice("continuous", {"true", "false"},
                "true: each frame takes the equivalent angles nearest the previous frame (no "
                "wrap at +-180 deg)")
        .byDefault("false")
        .child("Angle", 3, 3, "one per rotation, in output column order");
    const TypeInfo items = shared.build();
    if (!type.findProperty("name"))
        type.properties.insert(type.properties.begin(), items.properties[0]);
    for (size_t k = 1; k < items.properties.size(); ++k)
        if (!type.findProperty(items.properties[k].name))
            type.properties.push_back(items.properties[k]);
    bool slot = false;
    for (const ChildInfo& c : type.children) slot = slot || c.element == "Angle";
    if (!slot) type.children.push_back(items.children[0]);
}
}  // namespace

TypeInfo TypeBuilder::build() const {
    TypeInfo type = type_;
    if (type.makeAngleConvention) addSharedConventionItems(type);
    return type;
}

Registry::Registry() {
    registerBuiltinTypes(*this);
}

Registry& Registry::get() {
    static Registry registry;
    return registry;
}

void Registry::add(TypeInfo type) {
    type.origin = origin_;
    const ErrorContext where{type.origin, 0, "type '" + type.name + "'", -1};
    if (type.name.empty()) throw Error(where, "a registered type needs a name");
    if (const TypeInfo* existing = find(type.name))
        throw Error(where,
                    "a type of this name is already registered (from " + existing->origin + ")");
    if (type.category == "TechnicalFrameRule" && !type.makeFrameRule)
        throw Error(where, "a TechnicalFrameRule type needs a makeFrameRule factory");
    if (type.category == "AngleConvention") {
        if (!type.makeAngleConvention)
            throw Error(where, "an AngleConvention type needs a makeAngleConvention factory");
        bool slot = false;
        for (const ChildInfo& c : type.children)
            slot = slot || (c.element == "Angle" && c.min == 3 && c.max == 3);
        const PropertyInfo* name = type.findProperty("name");
        const PropertyInfo* margin = type.findProperty("gimbal_margin_deg");
        const PropertyInfo* continuous = type.findProperty("continuous");
        if (!slot || !name || name->kind != ValueKind::Name || !margin ||
            margin->kind != ValueKind::Number || margin->unit != "deg" || !continuous ||
            continuous->kind != ValueKind::Choice ||
            continuous->choices != std::vector<std::string>{"true", "false"})
            throw Error(where,
                        "an AngleConvention type needs a 'name' (name), a 'gimbal_margin_deg' "
                        "(number, deg) and a 'continuous' (true/false) property and exactly "
                        "three Angle children; TypeBuilder::angleConvention() supplies them");
    }
    if (type.category == "Landmark" && type.origin != "built-in") {
        std::string kinds;
        for (const TypeInfo* t : listCategory("Landmark"))
            kinds += (kinds.empty() ? "" : ", ") + t->name;
        throw Error(where,
                    "an extension cannot add a Landmark type: this version builds only its "
                    "own landmark kinds (" +
                        kinds + ")");
    }
    for (const PropertyInfo& p : type.properties) {
        if (p.kind == ValueKind::Choice && p.choices.empty())
            throw Error(where, "property '" + p.name + "' is a choice without choices");
        if (p.name == "file")
            throw Error(where, "'file' is reserved: it pulls an element from another file");
    }
    types_.push_back(std::make_unique<TypeInfo>(std::move(type)));
}

const TypeInfo* Registry::find(const std::string& name) const {
    for (const auto& t : types_)
        if (t->name == name) return t.get();
    return nullptr;
}

std::vector<const TypeInfo*> Registry::list() const {
    std::vector<const TypeInfo*> all;
    for (const auto& t : types_) all.push_back(t.get());
    return all;
}

std::vector<const TypeInfo*> Registry::listCategory(const std::string& category) const {
    std::vector<const TypeInfo*> all;
    for (const auto& t : types_)
        if (t->category == category) all.push_back(t.get());
    return all;
}

namespace {

std::string describeProperty(const PropertyInfo& p) {
    std::ostringstream out;
    out << p.name << " (" << toString(p.kind);
    if (!p.unit.empty()) out << ", " << p.unit;
    if (p.kind == ValueKind::Choice) {
        out << ":";
        for (const std::string& c : p.choices) out << " " << c;
    }
    if (p.required)
        out << ", required";
    else if (!p.defaultValue.empty())
        out << ", default " << p.defaultValue;
    else
        out << ", optional";
    if (!p.deprecated.empty()) out << ", deprecated";
    out << ")";
    if (!p.doc.empty()) out << ": " << p.doc;
    if (!p.deprecated.empty()) out << "; " << p.deprecated;
    return out.str();
}

// The type a child slot names: itself, or the first type of its category.
const TypeInfo* findSlotType(const ChildInfo& slot, const Registry& registry) {
    if (!slot.element.empty() && slot.element.front() == '<') {
        const std::vector<const TypeInfo*> types =
            registry.listCategory(slot.element.substr(1, slot.element.size() - 2));
        return types.empty() ? nullptr : types.front();
    }
    return registry.find(slot.element);
}

void printElement(const TypeInfo& type, const Registry& registry, const std::string& indent,
                  std::ostringstream& out) {
    out << indent << "<!-- " << type.name;
    if (!type.category.empty()) out << " [" << type.category << "]";
    out << ": " << type.doc << "\n";
    for (const PropertyInfo& p : type.properties)
        out << indent << "     " << describeProperty(p) << "\n";
    for (const ChildInfo& c : type.children) {
        out << indent << "     child " << c.element << " (";
        if (c.max < 0)
            out << c.min << " or more";
        else if (c.min == c.max)
            out << "exactly " << c.min;
        else
            out << c.min << " to " << c.max;
        out << ")" << (c.doc.empty() ? "" : ": " + c.doc) << "\n";
    }
    out << indent << "-->\n" << indent << "<" << type.name;
    // Required properties empty (to fill in), optional ones at their default;
    // optional ones without a default appear in the comment only.
    for (const PropertyInfo& p : type.properties)
        if (p.required || p.inTemplate || !p.defaultValue.empty())
            out << " " << p.name << "=\"" << (p.required || p.inTemplate ? "" : p.defaultValue)
                << "\"";
    std::vector<const TypeInfo*> required;
    for (const ChildInfo& c : type.children)
        if (c.min > 0 || c.inTemplate)
            if (const TypeInfo* child = findSlotType(c, registry))
                for (int n = 0; n < std::max(c.min, 1); ++n) required.push_back(child);
    if (required.empty() && !type.takesText) {
        out << "/>\n";
        return;
    }
    out << ">";
    if (type.takesText) out << "text";
    if (!required.empty()) {
        out << "\n";
        for (const TypeInfo* child : required) printElement(*child, registry, indent + "  ", out);
        out << indent;
    }
    out << "</" << type.name << ">\n";
}

}  // namespace

std::string printTemplate(const TypeInfo& type, const Registry& registry) {
    std::ostringstream out;
    printElement(type, registry, "", out);
    return out.str();
}

std::string printTypeInfo(const Registry& registry) {
    std::ostringstream out;
    out << "Registered types (jointkin info <Type> for one, jointkin print-xml <Type> for a "
           "template):\n";
    for (const TypeInfo* t : registry.list()) {
        out << "  " << t->name << " [" << t->category << "]";
        if (t->origin != "built-in") out << " from " << t->origin;
        out << "\n      " << t->doc << "\n";
    }
    return out.str();
}

std::string printTypeInfo(const TypeInfo& type) {
    std::ostringstream out;
    out << type.name << " [" << type.category << "], " << type.origin << "\n  " << type.doc << "\n";
    if (!type.properties.empty()) out << "properties:\n";
    for (const PropertyInfo& p : type.properties) out << "  " << describeProperty(p) << "\n";
    if (!type.children.empty()) out << "children:\n";
    for (const ChildInfo& c : type.children) {
        out << "  " << c.element << ": " << c.min << " to "
            << (c.max < 0 ? std::string("any") : std::to_string(c.max));
        if (!c.doc.empty()) out << ", " << c.doc;
        out << "\n";
    }
    if (type.takesText) out << "text: free text\n";
    return out.str();
}

}  // namespace jointkin
