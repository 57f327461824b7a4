// A MarkerTrial handed out as columns of frames (marker_columns.h).
#include "jointkin/marker_columns.h"

namespace jointkin {

void MarkerTrialColumns::fillColumns(int marker, long begin, long count, double* x, double* y,
                                     double* z) const {
    const double* p = findRows(marker, begin);
    for (long f = 0; f < count; ++f) {
        x[f] = p[3 * f];
        y[f] = p[3 * f + 1];
        z[f] = p[3 * f + 2];
    }
}

const double* MarkerTrialColumns::findRows(int marker, long begin) const {
    return trial_.positions[static_cast<size_t>(marker)].data() + 3 * begin;
}

}  // namespace jointkin
