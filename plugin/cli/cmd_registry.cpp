// jointkin print-xml <Type> and jointkin info [<Type>]: the registry, read.
#include <cstdio>
#include <memory>
#include <string>

#include "args.h"
#include "commands.h"
#include "jointkin/model.h"
#include "jointkin/model_xml.h"
#include "jointkin/registry.h"

namespace jointkin::cli {
namespace {

const TypeInfo* findTypeOrComplain(const std::string& name) {
    const TypeInfo* type = Registry::get().find(name);
    if (!type)
        std::fprintf(stderr,
                     "jointkin: no type '%s' is registered (jointkin info lists them; types from "
                     "extension libraries need -L lib.so)\n",
                     name.c_str());
    return type;
}

int printXml(const std::string& name) {
    const TypeInfo* type = findTypeOrComplain(name);
    if (!type) return kExitFailed;
    std::printf("%s", printTemplate(*type, Registry::get()).c_str());
    return kExitOk;
}

// `jointkin info MODEL.xml`: the model's frames and joints (describeModel).
bool isModelFile(const std::string& name) {
    return name.size() > 4 && name.compare(name.size() - 4, 4, ".xml") == 0;
}

int printInfo(const std::string& name) {
    if (isModelFile(name)) {
        std::printf("%s", describeModel(readModelFile(name)).c_str());
        return kExitOk;
    }
    if (name.empty()) {
        std::printf("%s", printTypeInfo(Registry::get()).c_str());
        return kExitOk;
    }
    const TypeInfo* type = findTypeOrComplain(name);
    if (!type) return kExitFailed;
    std::printf("%s", printTypeInfo(*type).c_str());
    return kExitOk;
}

}  // namespace

Command addPrintXmlCommand(CLI::App& app) {
    CLI::App* command = addCommand(app, "print-xml", "a commented template of a document type",
                                   "jointkin [-L lib.so ...] print-xml <Type>",
                                   "Prints a commented template of a registered type; fill in the "
                                   "required\n(empty) values and it is a valid document.\n");
    const auto name = std::make_shared<std::string>();
    command->add_option("Type", *name, "a registered type (jointkin info lists them)")->required();
    return {command, [name] { return printXml(*name); }};
}

Command addInfoCommand(CLI::App& app) {
    CLI::App* command =
        addCommand(app, "info", "the registered types, one type's properties, or a model",
                   "jointkin [-L lib.so ...] info [<Type> | MODEL.xml]",
                   "Lists the registered types, or one type's properties and children; for a\n"
                   "model file, each segment's frames with their axes as formulas of the\n"
                   "markers and each joint's angle sets.\n");
    const auto name = std::make_shared<std::string>();
    command->add_option("Type", *name, "a registered type, or a model file (.xml)");
    return {command, [name] { return printInfo(*name); }};
}

}  // namespace jointkin::cli
