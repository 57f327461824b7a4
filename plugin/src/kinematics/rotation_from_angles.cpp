// The rotation of three angles of a sequence, by Simbody's own conversion
// (rotation_sequence.h). A file of its own: the jointkin tool links the
// library's objects from an archive, and no run calls this, so the tool
// leaves it out and with it its one need of libSimTKcommon.so
// (plugin/CMakeLists.txt).
#include "jointkin/rotation_sequence.h"

namespace jointkin {

SimTK::Rotation calcRotationFromAngles(const SimTK::Vec3& q, const RotationSequence& sequence) {
    auto axis = [](Axis a) { return SimTK::CoordinateAxis(static_cast<int>(a)); };
    SimTK::Rotation R;
    R.setRotationFromThreeAnglesThreeAxes(
        sequence.type == RotationType::BodyFixed ? SimTK::BodyRotationSequence
                                                 : SimTK::SpaceRotationSequence,
        q[0], axis(sequence.axes[0]), q[1], axis(sequence.axes[1]), q[2], axis(sequence.axes[2]));
    return R;
}

}  // namespace jointkin
