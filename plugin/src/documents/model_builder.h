// Building a Model from a validated <JointkinModel> element (private).
#pragma once

#include "jointkin/model.h"

namespace jointkin {

class Element;
class ErrorCollector;

/// Fills `model` with the landmarks, segments and joints of `root`, adding
/// every problem of meaning (unknown or duplicate names, a landmark used
/// before it is declared, incomplete angle sets) to `errors`.
void buildModelItems(const Element& root, Model& model, ErrorCollector& errors);

}  // namespace jointkin
