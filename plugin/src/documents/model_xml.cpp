// Reading model documents (model_xml.h): the document reader checks the
// structure against the registry (model_types.cpp), the builder the meaning
// (model_builder.cpp). Every shipped model in models/ is an example.
#include "jointkin/model_xml.h"

#include "documents/model_builder.h"
#include "jointkin/document.h"
#include "jointkin/error.h"

namespace jointkin {

void buildModel(const Element& root, const std::string& text, Model& model,
                ErrorCollector& errors) {
    model.sourceFile = root.getFile();
    model.sourceText = text;
    model.includedFiles = listIncludedFiles(root);
    if (root.getType() != "JointkinModel") return;  // no usable root: reported already
    buildModelItems(root, model, errors);
}

Model buildModel(const Element& root, const std::string& text) {
    Model model;
    ErrorCollector errors;
    buildModel(root, text, model, errors);
    errors.throwIfAny();
    return model;
}

Model readModelText(const std::string& text, const std::string& path) {
    ErrorCollector errors;
    const Element root = readDocumentText(text, path, "JointkinModel", errors);
    Model model;
    buildModel(root, text, model, errors);
    errors.throwIfAny();
    return model;
}

Model readModelFile(const std::string& path) {
    return readModelText(readDocumentSource(path), path);
}

}  // namespace jointkin
