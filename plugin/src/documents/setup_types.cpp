// The setup's document types: one row per element a setup may hold.
#include "documents/builtin_types.h"

namespace jointkin {
namespace {

PropertyInfo makeProperty(const std::string& name, ValueKind kind, bool required,
                          const std::string& def, const std::string& doc,
                          std::vector<std::string> choices = {}, double lo = -1e300,
                          double hi = 1e300, const std::string& unit = "") {
    return {name, kind, unit, required, def, std::move(choices), lo, hi, doc};
}

}  // namespace

void registerSetupTypes(Registry& r) {
    r.add(makeTypeInfo(
        "JointkinSetup", "Document",
        "A run: the model, how to read the trials, the output file and the subjects. Relative "
        "paths "
        "resolve against this file's folder.",
        {makeProperty("format_version", ValueKind::Integer, false, "1", "setup format version (1)",
                      {}, 1, 1)},
        {{"JointkinModel", 1, 1, "the model, inline or as <JointkinModel file=\"model.xml\"/>"},
         {"Input", 0, 1, "units, lab axes and processing of the trial files"},
         {"MarkerMap", 0, 1, "file labels to model marker names"},
         {"Output", 1, 1, "the HDF5 file"},
         {"SideModel", 0, 2, "the model for the subjects of one side"},
         {"Subject", 0, -1, "a subject with its static and dynamic trials"},
         {"SubjectPattern", 0, -1, "subjects found by path patterns"}}));
    r.add(makeTypeInfo(
        "SubjectPattern", "Setup",
        "Finds subjects on disk: {subject} and {trial} each stand for one part of a file or folder "
        "name. Every match of `static` is a subject; its trials are the matches of `trials` with "
        "that subject. An explicit <Subject> of the same id replaces the found one.",
        {makeProperty("static", ValueKind::Path, true, "", "e.g. data/{subject}/static.c3d"),
         makeProperty("trials", ValueKind::Path, true, "",
                      "e.g. data/{subject}/{trial}.c3d; {trial} names the trial"),
         makeProperty("side", ValueKind::Choice, false, "",
                      "side of the subjects found; picks the <SideModel> of that side",
                      {"right", "left"})},
        {{"MarkerMap", 0, 1, "label renames for the subjects found"}}));
    r.add(makeTypeInfo(
        "Input", "Setup", "How trial files are read.",
        {makeProperty("units", ValueKind::Choice, false, "",
                      "unit of files that declare none (a file declaring another unit is an error)",
                      {"mm", "cm", "m"}),
         makeProperty("lab_axes", ValueKind::Text, false, "z-up",
                      "lab rotation at import: z-up, y-up (X forward, Y up, Z right) or new X,Y,Z "
                      "as old axes, e.g. \"x,-z,y\"")},
        {{"GapFill", 0, 1, "fill short gaps"},
         {"LowPass", 0, 1, "zero-lag Butterworth low-pass"}}));
    r.add(makeTypeInfo(
        "GapFill", "Processing",
        "Fills interior gaps of at most max_frames by a cubic spline; longer gaps stay NaN.",
        {makeProperty("max_frames", ValueKind::Integer, true, "", "longest gap filled, in frames",
                      {}, 1, 1e9)}));
    r.add(makeTypeInfo(
        "LowPass", "Processing",
        "Zero-lag Butterworth low-pass (forward and backward), each run of valid samples alone.",
        {makeProperty("cutoff_hz", ValueKind::Number, true, "",
                      "cutoff of one pass (as MATLAB butter + filtfilt)", {}, 1e-6, 1e9, "Hz"),
         makeProperty("order", ValueKind::Integer, false, "4", "filter order of one pass", {}, 1,
                      8)}));
    r.add(makeTypeInfo("MarkerMap", "Setup", "Renames file labels to the model's marker names.", {},
                       {{"Map", 0, -1, "one label"}}));
    r.add(
        makeTypeInfo("Map", "Setup", "One renamed label.",
                     {makeProperty("from", ValueKind::Label, true, "", "label in the trial files"),
                      makeProperty("to", ValueKind::Label, true, "", "marker name in the model")}));
    r.add(makeTypeInfo("Output", "Setup", "The HDF5 result file (layout: docs/hdf5-layout.md).",
                       {makeProperty("path", ValueKind::Path, true, "", "output file"),
                        makeProperty("angle_units", ValueKind::Choice, false, "deg",
                                     "unit of the angle datasets", {"deg", "rad"}),
                        makeProperty("poses", ValueKind::Choice, false, "true",
                                     "write per-frame segment poses", {"true", "false"})}));
    r.add(makeTypeInfo(
        "Subject", "Setup", "One subject: a static trial and one or more dynamic trials.",
        {makeProperty("id", ValueKind::Name, true, "", "subject name (HDF5 group)"),
         makeProperty("side", ValueKind::Choice, false, "",
                      "side measured; picks the <SideModel> of that side", {"right", "left"})},
        {{"JointkinModel", 0, 1, "this subject's own model (overrides the setup's)"},
         {"Static", 1, 1, "the static calibration trial"},
         {"Trial", 1, -1, "a dynamic trial"},
         {"MarkerMap", 0, 1, "extra label renames for this subject"}}));
    r.add(makeTypeInfo(
        "SideModel", "Setup",
        "The model for subjects with this side=, e.g. knee_left.xml beside a right-knee setup "
        "model. Subjects without a side take the setup's model.",
        {makeProperty("side", ValueKind::Choice, true, "", "the subjects' side",
                      {"right", "left"})},
        {{"JointkinModel", 1, 1, "the model, inline or as <JointkinModel file=\"model.xml\"/>"}}));
    r.add(makeTypeInfo(
        "Static", "Setup", "The static calibration trial (several frames are averaged).",
        {makeProperty("path", ValueKind::Path, true, "", "trial file (.c3d, .trc, .csv, .mat)")}));
    r.add(makeTypeInfo(
        "Trial", "Setup", "A dynamic trial.",
        {makeProperty("path", ValueKind::Path, true, "", "trial file (.c3d, .trc, .csv, .mat)"),
         makeProperty("name", ValueKind::Name, false, "",
                      "output group name (default: the file stem)")}));
}

}  // namespace jointkin
