// Reading a model document (XML). Strict: every unknown element or attribute,
// missing required value or bad reference is reported with file and line, all
// in one pass (one Error listing every problem).
#pragma once

#include <string>

#include "jointkin/model.h"

namespace jointkin {

/// Parses the model file at `path`.
Model readModelFile(const std::string& path);
/// Parses model XML held in memory; `path` is used for messages and for
/// resolving file= includes.
Model readModelText(const std::string& text, const std::string& path);

class Element;
class ErrorCollector;
/// Builds into `model`, adding every problem to `errors` (for documents that
/// embed a model and report all their problems together).
void buildModel(const Element& root, const std::string& text, Model& model, ErrorCollector& errors);
/// Builds the model from an already validated <JointkinModel> element (for
/// example one inside a setup document); `text` is kept for provenance.
Model buildModel(const Element& root, const std::string& text);

}  // namespace jointkin
