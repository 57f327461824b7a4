// TimeColumn (time_column.h): the times of a trial, owned or read in place.
#include "jointkin/time_column.h"

namespace jointkin {

TimeColumn TimeColumn::makeInPlace(const double* values, std::size_t count,
                                   std::shared_ptr<const void> keep) {
    TimeColumn column;
    column.inPlace_ = values;
    column.inPlaceCount_ = count;
    // Held even for no times, so that the column says where it came from.
    column.keep_ = keep ? std::move(keep) : std::make_shared<int>(0);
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
