// The TrackedAnatomicalFrame document type (tracked_frame_type.cpp).
#pragma once

#include <memory>

#include "jointkin/model.h"

namespace jointkin {

class Element;
class ErrorCollector;
class Registry;

void registerTrackedFrameType(Registry& registry);

/// The rule of a <TrackedAnatomicalFrame> element `e`, read into `frame`:
/// each point a marker or a Midpoint or WeightedPoint landmark of `model`
/// built from markers (through other such landmarks), so it can be
/// evaluated in every frame. Problems go to `errors` (nullptr then).
std::shared_ptr<const TechnicalFrameRule> buildTrackedFrameRule(const Element& e,
                                                                const AnatomicalFrameDef& frame,
                                                                const Model& model,
                                                                ErrorCollector& errors);

}  // namespace jointkin
