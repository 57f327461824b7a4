// libFuzzer target: the OpenSim .trc reader. The input is a whole .trc file.
#include <cstddef>
#include <cstdint>

#include "fuzz_support.h"
#include "jointkin/error.h"
#include "jointkin/trial_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = jointkin::fuzz::writeInputFile(data, size);
    try {
        const jointkin::TrialReadOptions options;  // the unit comes from the header
        jointkin::fuzz::checkTrial(jointkin::readTrcTrial(path, options),
                                   jointkin::fuzz::NanRule::AllThree);
    } catch (const jointkin::Error&) {
    }
    return 0;
}
