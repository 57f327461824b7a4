// libFuzzer target: the MATLAB .mat reader (matio; v5, and v7.3 through
// HDF5), and the reader in place (MappedMatTrial), which walks a v5 file
// itself: where it opens a file, every sample, the time and the rate must be
// the reader's, bit for bit. The input is a whole .mat file.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <vector>

#include "fuzz_support.h"
#include "jointkin/error.h"
#include "jointkin/mat_mapped_trial.h"
#include "jointkin/trial_io.h"

namespace {

bool isSameValue(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b));
}

// Aborts (a finding) unless `mapped` holds exactly what the reader read.
void checkSameTrial(const jointkin::MarkerTrial& read, const jointkin::MappedMatTrial& mapped) {
    const jointkin::MarkerTrial& trial = mapped.getTrial();
    if (trial.labels != read.labels || trial.time_s.size() != read.time_s.size() ||
        !isSameValue(trial.rate_hz, read.rate_hz) || trial.fileUnit != read.fileUnit)
        std::abort();
    for (size_t f = 0; f < read.time_s.size(); ++f)
        if (!isSameValue(trial.time_s[f], read.time_s[f])) std::abort();
    const long n = read.frameCount();
    std::vector<double> x(static_cast<size_t>(n)), y(x), z(x);
    for (int m = 0; m < read.markerCount(); ++m) {
        mapped.fillColumns(m, 0, n, x.data(), y.data(), z.data());
        const double* p = read.positions[static_cast<size_t>(m)].data();
        for (long f = 0; f < n; ++f)
            if (!isSameValue(x[f], p[3 * f]) || !isSameValue(y[f], p[3 * f + 1]) ||
                !isSameValue(z[f], p[3 * f + 2]))
                std::abort();
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = jointkin::fuzz::writeInputFile(data, size);
    std::optional<jointkin::MarkerTrial> read;
    try {
        jointkin::TrialReadOptions options;  // used only when the file has no `units`
        options.unit = jointkin::LengthUnit::Millimetre;
        options.unitSource = "fuzz";
        read = jointkin::readMatTrial(path, options);
        // The .mat reader keeps a NaN coordinate next to finite ones as it
        // is (mat_reader.cpp, "NaN stays NaN"), so the NaN rule is not checked.
        jointkin::fuzz::checkTrial(*read, jointkin::fuzz::NanRule::Any);
    } catch (const jointkin::Error&) {
    }
    std::unique_ptr<jointkin::MappedMatTrial> mapped;
    try {
        jointkin::ImportSpec spec;
        spec.unit = jointkin::LengthUnit::Millimetre;
        spec.unitSource = "fuzz";
        mapped = jointkin::MappedMatTrial::open(path, spec);
    } catch (const jointkin::Error&) {
        if (read) std::abort();  // it refused a file the reader read
        return 0;
    }
    if (mapped) {
        if (!read) std::abort();  // it opened a file the reader refused
        checkSameTrial(*read, *mapped);
    }
    return 0;
}
