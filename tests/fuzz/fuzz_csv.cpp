// libFuzzer target: the wide CSV reader. The input is a whole .csv file.
#include <cstddef>
#include <cstdint>

#include "fuzz_support.h"
#include "jointkin/error.h"
#include "jointkin/trial_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = jointkin::fuzz::writeInputFile(data, size);
    try {
        jointkin::TrialReadOptions options;  // a CSV declares no unit
        options.unit = jointkin::LengthUnit::Millimetre;
        options.unitSource = "fuzz";
        jointkin::fuzz::checkTrial(jointkin::readCsvTrial(path, options),
                                   jointkin::fuzz::NanRule::AllThree);
    } catch (const jointkin::Error&) {
    }
    return 0;
}
