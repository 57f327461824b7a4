// libFuzzer target: the MATLAB .mat reader (matio; v5, and v7.3 through
// HDF5). The input is a whole .mat file.
#include <cstddef>
#include <cstdint>

#include "fuzz_support.h"
#include "jointkin/error.h"
#include "jointkin/trial_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = jointkin::fuzz::writeInputFile(data, size);
    try {
        jointkin::TrialReadOptions options;  // used only when the file has no `units`
        options.unit = jointkin::LengthUnit::Millimetre;
        options.unitSource = "fuzz";
        // The .mat reader keeps a NaN coordinate next to finite ones as it
        // is (mat_reader.cpp, "NaN stays NaN"), so the NaN rule is not checked.
        jointkin::fuzz::checkTrial(jointkin::readMatTrial(path, options),
                                   jointkin::fuzz::NanRule::Any);
    } catch (const jointkin::Error&) {
    }
    return 0;
}
