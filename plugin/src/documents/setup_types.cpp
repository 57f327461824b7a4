// The setup's document types: one row per element a setup may hold.
#include "documents/builtin_types.h"

namespace jointkin {

void registerSetupTypes(Registry& r) {
    const char* const kModel = "the model, inline or as <JointkinModel file=\"model.xml\"/>";
    const char* const kTrialFile = "trial file (.c3d, .trc, .csv, .mat)";
    r.add(TypeBuilder("JointkinSetup", "Document")
              .doc("A run: the model, how to read the trials, the output file and the subjects. "
                   "Relative paths resolve against this file's folder.")
              .integer("format_version", "setup format version (1)")
              .byDefault("1")
              .range(1, 1)
              .child("JointkinModel", 1, 1, kModel)
              .child("Input", 0, 1, "units, lab axes and processing of the trial files")
              .child("MarkerMap", 0, 1, "file labels to model marker names")
              .child("Output", 1, 1, "the HDF5 file")
              .child("SideModel", 0, 2, "the model for the subjects of one side")
              .child("Subject", 0, kAnyNumber, "a subject with its static and dynamic trials")
              .child("SubjectPattern", 0, kAnyNumber, "subjects found by path patterns"));
    r.add(TypeBuilder("SubjectPattern", "Setup")
              .doc("Finds subjects on disk: {subject} and {trial} each stand for one part of a "
                   "file or folder name. Every match of `static` is a subject; its trials are "
                   "the matches of `trials` with that subject. An explicit <Subject> of the same "
                   "id replaces the found one.")
              .path("static", "e.g. data/{subject}/static.c3d")
              .path("trials", "e.g. data/{subject}/{trial}.c3d; {trial} names the trial")
              .choice("side", {"right", "left"},
                      "side of the subjects found; picks the <SideModel> of that side")
              .optional()
              .child("MarkerMap", 0, 1, "label renames for the subjects found"));
    r.add(TypeBuilder("Input", "Setup")
              .doc("How trial files are read.")
              .choice("units", {"mm", "cm", "m"},
                      "unit of files that declare none (a file declaring another unit is an "
                      "error)")
              .optional()
              .text("lab_axes",
                    "lab rotation at import: z-up, y-up (X forward, Y up, Z right) "
                    "or new X,Y,Z as old axes, e.g. \"x,-z,y\"")
              .byDefault("z-up")
              .number("rate_hz", "Hz",
                      "sample rate of files that declare none (a CSV; a TRC without DataRate), "
                      "checked against their time column; a file declaring another rate is an "
                      "error")
              .optional()
              .range(1e-6, 1e9)
              .child("GapFill", 0, 1, "fill short gaps")
              .child("LowPass", 0, 1, "zero-lag Butterworth low-pass"));
    r.add(TypeBuilder("GapFill", "Processing")
              .doc("Fills interior gaps of at most max_frames by a cubic spline; longer gaps stay "
                   "NaN.")
              .integer("max_frames", "longest gap filled, in frames")
              .range(1, 1e9));
    r.add(TypeBuilder("LowPass", "Processing")
              .doc("Zero-lag Butterworth low-pass (forward and backward), each run of valid "
                   "samples alone.")
              .number("cutoff_hz", "Hz", "cutoff of one pass (as MATLAB butter + filtfilt)")
              .range(1e-6, 1e9)
              .integer("order", "filter order of one pass")
              .byDefault("4")
              .range(1, 8));
    r.add(TypeBuilder("MarkerMap", "Setup")
              .doc("Renames file labels to the model's marker names.")
              .child("Map", 0, kAnyNumber, "one label"));
    r.add(TypeBuilder("Map", "Setup")
              .doc("One renamed label.")
              .label("from", "label in the trial files")
              .label("to", "marker name in the model"));
    r.add(TypeBuilder("Output", "Setup")
              .doc("The HDF5 result file (layout: docs/hdf5-layout.md).")
              .path("path", "output file")
              .choice("angle_units", {"deg", "rad"}, "unit of the angle datasets")
              .byDefault("deg")
              .choice("poses", {"true", "false"}, "write per-frame segment poses (X_GcsAcs)")
              .byDefault("false")
              .choice("compression", {"none", "gzip"},
                      "of the per-frame datasets; none is fastest, gzip shrinks flags a lot and "
                      "angles little")
              .byDefault("none")
              .integer("gzip_level", "deflate level with compression=\"gzip\"")
              .byDefault("4")
              .range(1, 9)
              .choice("checksums", {"xxh3", "sha256"},
                      "digest of every input file, for provenance and resuming: xxh3 "
                      "(XXH3-128, fast) or sha256 (cryptographic)")
              .byDefault("xxh3"));
    r.add(
        TypeBuilder("Subject", "Setup")
            .doc("One subject: a static trial and one or more dynamic trials.")
            .name("id", "subject name (HDF5 group)")
            .choice("side", {"right", "left"}, "side measured; picks the <SideModel> of that side")
            .optional()
            .child("JointkinModel", 0, 1, "this subject's own model (overrides the setup's)")
            .child("Static", 0, 1,
                   "the static calibration trial (only a model whose every segment is a "
                   "TrackedAnatomicalFrame runs without one)")
            .inTemplate()
            .child("Trial", 1, kAnyNumber, "a dynamic trial")
            .child("MarkerMap", 0, 1, "extra label renames for this subject")
            .child("Parameter", 0, kAnyNumber,
                   "a subject parameter (leg length, knee width ...) given here instead of, "
                   "or over, the static trial's"));
    r.add(TypeBuilder("Parameter", "Setup")
              .doc("A subject parameter a model reads from the static trial, such as the "
                   "Conventional Gait Model's PROCESSING:RLegLength: this value replaces the "
                   "file's parameter of that name (case ignored), or stands for it when the file "
                   "has none. The value is in the unit the file would hold it in (mm for the "
                   "PROCESSING lengths, degrees for angles).")
              .text("name", "GROUP:NAME as the model names it, e.g. PROCESSING:RLegLength")
              .number("value", "", "the parameter's value"));
    r.add(TypeBuilder("SideModel", "Setup")
              .doc("The model for subjects with this side=, e.g. knee_left.xml beside a "
                   "right-knee setup model. Subjects without a side take the setup's model.")
              .choice("side", {"right", "left"}, "the subjects' side")
              .child("JointkinModel", 1, 1, kModel));
    r.add(TypeBuilder("Static", "Setup")
              .doc("The static calibration trial (several frames are averaged).")
              .path("path", kTrialFile));
    r.add(TypeBuilder("Trial", "Setup")
              .doc("A dynamic trial.")
              .path("path", kTrialFile)
              .name("name", "output group name (default: the file stem)")
              .optional());
}

}  // namespace jointkin
