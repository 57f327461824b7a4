// Reading a model document (XML). Strict: every unknown element or attribute,
// missing required value or bad reference is reported with file and line, all
// in one pass (one Error listing every problem).
#pragma once

#include <string>

#include "jointkin/model.h"

namespace jointkin {

/// Parses the model file at `path`.
Model readModelFile(const std::string& path);
/// Parses model XML held in memory; `path` is used for messages only.
Model readModelText(const std::string& text, const std::string& path);

}  // namespace jointkin
