// TimeColumn (time_column.h): the times of a trial, owned or read in place.
#include "jointkin/time_column.h"

#include <cassert>

namespace jointkin {

TimeColumn TimeColumn::makeInPlace(const double* values, std::size_t count,
                                   std::shared_ptr<const void> keep) {
    TimeColumn column;
    column.inPlace_ = values;
    column.inPlaceCount_ = count;
    assert(keep && "an in-place column needs what keeps its values");
    column.keep_ = std::move(keep);
    return column;
}

std::vector<double>& TimeColumn::own() {
    if (keep_) {
        owned_.assign(inPlace_, inPlace_ + inPlaceCount_);
        keep_.reset();
        inPlace_ = nullptr;
        inPlaceCount_ = 0;
    }
    return owned_;
}

}  // namespace jointkin
