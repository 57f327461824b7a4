// libFuzzer target: the C3D reader. The input is a whole .c3d file.
#include <cstddef>
#include <cstdint>

#include "fuzz_support.h"
#include "jointkin/c3d_reader.h"
#include "jointkin/error.h"
#include "jointkin/trial_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = jointkin::fuzz::writeInputFile(data, size);
    try {
        jointkin::fuzz::checkC3dFile(jointkin::readC3dFile(path));
        // The conversion to a MarkerTrial: units, subject prefixes, labels.
        const jointkin::TrialReadOptions options;  // the unit comes from the file
        jointkin::fuzz::checkTrial(jointkin::readC3dTrial(path, options),
                                   jointkin::fuzz::NanRule::AllThree);
    } catch (const jointkin::Error&) {
        // A user error naming the bad part of the file: the expected outcome.
    }
    return 0;
}
