// jointkin._core: the compiled part of the Python package, a thin layer over
// the public headers (like the CLI, it includes nothing else). numpy arrays
// in and out; where a copy is made it is said below and in docs/python.md.
// Metres and radians inside; angles leave in the unit asked for, converted
// with the same expression as the result file (value * (1 / radiansPer)).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstring>
#include <exception>
#include <memory>
#include <thread>

#include "jointkin/error.h"
#include "jointkin/kinematics.h"
#include "jointkin/kinematics_block.h"
#include "jointkin/model.h"
#include "jointkin/model_xml.h"
#include "jointkin/run.h"
#include "jointkin/setup.h"
#include "jointkin/static_checks.h"
#include "jointkin/trial_import.h"
#include "jointkin/trial_io.h"
#include "jointkin/units.h"
#include "jointkin/version.h"

namespace py = pybind11;
namespace jk = jointkin;

namespace {

// ---- errors -----------------------------------------------------------------

/// Raises the jointkin.errors class `kind` (ModelError, TrialError, ...) for
/// `e`, with its file, line, item and frame as attributes.
[[noreturn]] void raiseError(const char* kind, const jk::Error& e) {
    const jk::ErrorContext& where = e.where();
    py::object cls = py::module_::import("jointkin.errors").attr(kind);
    py::object exc = cls(e.what(), py::arg("file") = where.file, py::arg("line") = where.line,
                         py::arg("item") = where.item, py::arg("frame") = where.frame,
                         py::arg("detail") = e.detail());
    PyErr_SetObject(cls.ptr(), exc.ptr());
    throw py::error_already_set();
}

/// Calls f(); a jointkin::Error leaving it becomes the Python class `kind`.
template <class F>
auto guarded(const char* kind, F&& f) -> decltype(f()) {
    try {
        return f();
    } catch (const jk::Error& e) {
        raiseError(kind, e);
    }
}

jk::LengthUnit parseLength(const std::string& text, const char* what) {
    const std::optional<jk::LengthUnit> unit = jk::parseLengthUnit(text);
    if (!unit) throw py::value_error(std::string(what) + ": unknown length unit '" + text + "'");
    return *unit;
}

jk::AngleUnit parseAngle(const std::string& text) {
    const std::optional<jk::AngleUnit> unit = jk::parseAngleUnit(text);
    if (!unit) throw py::value_error("unknown angle unit '" + text + "' (deg or rad)");
    return *unit;
}

int defaultThreads(int threads) {
    return threads > 0 ? threads : jk::countUsableCores();
}

// ---- trials -----------------------------------------------------------------

using TrialPtr = std::shared_ptr<jk::MarkerTrial>;

/// An (N, 3) view of one marker's positions: Matrix3Xd is column-major, so
/// frame f's x, y, z are contiguous and the memory is an (N, 3) C array.
/// No copy; `owner` (the Python Trial) keeps the memory alive.
py::array markerView(const jk::MarkerTrial& trial, int m, const py::object& owner) {
    const Eigen::Matrix3Xd& p = trial.positions[static_cast<size_t>(m)];
    return py::array_t<double>({static_cast<py::ssize_t>(p.cols()), py::ssize_t{3}},
                               {3 * sizeof(double), sizeof(double)}, p.data(), owner);
}

TrialPtr readTrialFile(const std::string& path, const std::optional<std::string>& units,
                       const std::optional<std::string>& labAxes, int threads) {
    return guarded("TrialError", [&] {
        jk::TrialReadOptions options;
        if (units) options.unit = parseLength(*units, "units");
        options.unitSource = "units= argument";
        options.threads = defaultThreads(threads);
        auto trial = std::make_shared<jk::MarkerTrial>();
        {
            py::gil_scoped_release release;
            *trial = jk::readTrial(path, options);
        }
        if (labAxes) {
            const std::optional<SimTK::Rotation> R_NewOld = jk::parseLabAxes(*labAxes);
            if (!R_NewOld) throw py::value_error("lab_axes: malformed spec '" + *labAxes + "'");
            jk::applyLabRotation(*trial, *R_NewOld);
        }
        return trial;
    });
}

/// A trial from arrays the user made: each (N, 3) in `units`, converted to
/// metres as the readers do (value * metresPer(unit)). Copies (MarkerTrial
/// owns its memory).
TrialPtr makeTrial(
    const std::vector<std::string>& labels,
    const std::vector<py::array_t<double, py::array::c_style | py::array::forcecast>>& arrays,
    const py::array_t<double, py::array::c_style | py::array::forcecast>& time_s,
    const std::string& units, const std::string& source) {
    const jk::LengthUnit unit = parseLength(units, "units");
    auto trial = std::make_shared<jk::MarkerTrial>();
    trial->sourceFile = source;
    trial->fileUnit = unit;
    trial->unitSource = "units= argument";
    if (time_s.ndim() != 1) throw py::value_error("time must be one-dimensional");
    trial->time_s.assign(time_s.data(), time_s.data() + time_s.shape(0));
    const double scale = jk::metresPer(unit);
    return guarded("TrialError", [&] {
        for (size_t m = 0; m < labels.size(); ++m) {
            const auto& a = arrays[m];
            if (a.ndim() != 2 || a.shape(1) != 3)
                throw py::value_error("marker '" + labels[m] + "': expected an (N, 3) array");
            Eigen::Matrix3Xd p_m(3, a.shape(0));
            const double* from = a.data();
            for (Eigen::Index i = 0; i < 3 * p_m.cols(); ++i) p_m.data()[i] = from[i] * scale;
            trial->addMarker(labels[m], std::move(p_m));
        }
        return trial;
    });
}

// ---- the model as plain data ------------------------------------------------

py::dict describeAxis(const jk::AxisDef& a) {
    py::dict d;
    d["label"] = std::string(1, "xyz"[static_cast<int>(a.label)]);
    d["from"] = a.from;
    d["to"] = a.to;
    if (a.isCross()) {
        d["from2"] = a.from2;
        d["to2"] = a.to2;
    }
    return d;
}

py::dict describeAngleSet(const jk::AngleSetDef& set) {
    py::dict d;
    d["name"] = set.name;
    py::dict convention;
    for (const auto& [key, value] : set.convention->describe()) convention[py::str(key)] = value;
    d["convention"] = convention;
    d["description"] = set.convention->describeBriefly();
    py::list angles;
    for (const jk::AngleDef& a : set.angles) {
        py::dict angle;
        angle["name"] = a.name;
        angle["rotation"] = a.rotation;
        angle["sign"] = a.sign;
        angle["offset_rad"] = a.offset_rad;
        angle["positive"] = a.positive;
        angles.append(angle);
    }
    d["angles"] = angles;
    d["gimbal_margin_rad"] = set.gimbalMargin_rad;
    d["continuous"] = set.continuous;
    return d;
}

py::dict describeModel(const jk::Model& model) {
    py::dict d;
    d["name"] = model.name;
    d["description"] = model.description;
    d["source_file"] = model.sourceFile;
    py::list segments;
    for (const jk::SegmentDef& s : model.segments) {
        py::dict seg;
        seg["name"] = s.name;
        seg["technical"] = py::dict(py::arg("type") = s.technical->typeName(),
                                    py::arg("markers") = s.technical->markerNames());
        seg["anatomical"] = py::dict(py::arg("origin") = s.anatomical.origin,
                                     py::arg("primary") = describeAxis(s.anatomical.primary),
                                     py::arg("secondary") = describeAxis(s.anatomical.secondary));
        segments.append(seg);
    }
    d["segments"] = segments;
    py::list landmarks;
    for (const jk::LandmarkDef& l : model.landmarks)
        landmarks.append(
            py::dict(py::arg("name") = l.name, py::arg("points") = l.points,
                     py::arg("segment") = l.segment >= 0
                                              ? py::object(py::str(model.segments[l.segment].name))
                                              : py::object(py::none())));
    d["landmarks"] = landmarks;
    py::list joints;
    for (const jk::JointDef& j : model.joints) {
        py::dict joint;
        joint["name"] = j.name;
        joint["proximal"] = model.segments[j.proximal].name;
        joint["distal"] = model.segments[j.distal].name;
        joint["side"] = jk::toString(j.side);
        py::list sets;
        for (const jk::AngleSetDef& s : j.angleSets) sets.append(describeAngleSet(s));
        joint["angle_sets"] = sets;
        joints.append(joint);
    }
    d["joints"] = joints;
    d["dynamic_markers"] = model.listDynamicMarkers();
    d["static_markers"] = model.listStaticMarkers();
    return d;
}

using ModelPtr = std::shared_ptr<const jk::Model>;

// ---- calibration and angles -------------------------------------------------

struct PyCalibration {
    ModelPtr model;
    jk::Calibration calibration;
};

PyCalibration calibrate(const ModelPtr& model, const jk::MarkerTrial& staticTrial) {
    return guarded("CalibrationError", [&] {
        py::gil_scoped_release release;
        // What a run does to a static trial (run/subject_pipeline.cpp).
        jk::checkLengthPlausibility(*model, staticTrial);
        return PyCalibration{model, jk::calcCalibration(*model, staticTrial)};
    });
}

/// Per joint: {"name", "side", "flags", "valid", "sets": [{"name", "columns",
/// "values"}]}. The arrays are allocated once, in numpy, and every finished
/// block of the stream lands in them (the copy a run makes into its file
/// buffer, no other).
py::list calcAngles(const PyCalibration& cal, const jk::MarkerTrial& trial,
                    const std::string& angleUnit, int threads) {
    const jk::Model& model = *cal.model;
    const double scale = 1 / jk::radiansPer(parseAngle(angleUnit));
    const py::ssize_t n = trial.frameCount();
    py::list out;
    std::vector<unsigned char*> flags;
    std::vector<bool*> valid;
    std::vector<std::vector<double*>> sets;
    for (const jk::JointDef& j : model.joints) {
        py::array_t<unsigned char> f(n);
        py::array_t<bool> v(n);
        flags.push_back(f.mutable_data());
        valid.push_back(v.mutable_data());
        py::list setList;
        std::vector<double*>& pointers = sets.emplace_back();
        for (const jk::AngleSetDef& s : j.angleSets) {
            py::array_t<double> values({n, py::ssize_t{3}});
            pointers.push_back(values.mutable_data());
            std::vector<std::string> columns;
            for (const jk::AngleDef& a : s.angles) columns.push_back(a.name);
            setList.append(py::dict(py::arg("name") = s.name, py::arg("columns") = columns,
                                    py::arg("values") = values));
        }
        out.append(py::dict(py::arg("name") = j.name, py::arg("side") = jk::toString(j.side),
                            py::arg("flags") = f, py::arg("valid") = v, py::arg("sets") = setList));
    }
    jk::StreamOptions options;
    options.threads = defaultThreads(threads);
    guarded("TrialError", [&] {
        py::gil_scoped_release release;
        jk::streamTrialKinematics(
            model, cal.calibration, trial, options, [&](const jk::KinematicsBlock& block) {
                for (size_t j = 0; j < block.joints.size(); ++j) {
                    const jk::KinematicsBlock::Joint& joint = block.joints[j];
                    std::memcpy(flags[j] + block.begin, joint.flags.data(),
                                static_cast<size_t>(block.count));
                    for (long i = 0; i < block.count; ++i)
                        valid[j][block.begin + i] = jk::isJointValid(joint.flags[i]);
                    for (size_t k = 0; k < joint.sets.size(); ++k) {
                        const double* from = joint.sets[k].data();
                        double* to = sets[j][k] + 3 * block.begin;
                        for (long i = 0; i < 3 * block.count; ++i) to[i] = from[i] * scale;
                    }
                }
            });
    });
    return out;
}

/// The static posture's angles, in the layout of calcAngles() with one frame.
py::list staticAngles(const PyCalibration& cal, const std::string& angleUnit) {
    const double scale = 1 / jk::radiansPer(parseAngle(angleUnit));
    py::list out;
    for (size_t j = 0; j < cal.model->joints.size(); ++j) {
        const jk::JointDef& def = cal.model->joints[j];
        const jk::JointAngles& angles = cal.calibration.staticAngles[j];
        py::list setList;
        for (size_t k = 0; k < def.angleSets.size(); ++k) {
            py::array_t<double> values({py::ssize_t{1}, py::ssize_t{3}});
            for (int c = 0; c < 3; ++c) values.mutable_at(0, c) = angles.sets[k](0, c) * scale;
            std::vector<std::string> columns;
            for (const jk::AngleDef& a : def.angleSets[k].angles) columns.push_back(a.name);
            setList.append(py::dict(py::arg("name") = def.angleSets[k].name,
                                    py::arg("columns") = columns, py::arg("values") = values));
        }
        py::array_t<unsigned char> flags(1);
        flags.mutable_at(0) = angles.flags[0];
        py::array_t<bool> valid(1);
        valid.mutable_at(0) = angles.isValid(0);
        out.append(py::dict(py::arg("name") = def.name, py::arg("side") = jk::toString(def.side),
                            py::arg("flags") = flags, py::arg("valid") = valid,
                            py::arg("sets") = setList));
    }
    return out;
}

/// Per segment: X_LcsAcs, X_GcsLcs, X_GcsAcs as 4 x 4 [R p; 0 0 0 1], metres.
py::dict calibrationPoses(const PyCalibration& cal) {
    auto toArray = [](const SimTK::Transform& X) {
        py::array_t<double> a({py::ssize_t{4}, py::ssize_t{4}});
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c)
                a.mutable_at(r, c) = r < 3 ? (c < 3 ? X.R()[r][c] : X.p()[r]) : (c < 3 ? 0.0 : 1.0);
        return a;
    };
    py::dict out;
    for (size_t s = 0; s < cal.model->segments.size(); ++s) {
        const jk::SegmentCalibration& seg = cal.calibration.segments[s];
        out[py::str(cal.model->segments[s].name)] =
            py::dict(py::arg("X_LcsAcs") = toArray(seg.X_LcsAcs),
                     py::arg("X_GcsLcs") = toArray(seg.X_GcsLcs),
                     py::arg("X_GcsAcs") = toArray(seg.X_GcsAcs));
    }
    return out;
}

// ---- a batch ----------------------------------------------------------------

/// Runs the setup at `path` as `jointkin run` does. The run goes on a thread
/// of its own while this one, holding no GIL, wakes every 100 ms to let
/// Python see Ctrl-C: then the run stops at its next block, keeping its
/// finished subjects for a resume, and KeyboardInterrupt is raised.
/// Callbacks (Python callables or None) are called with the GIL from the
/// run's threads; an exception in one stops the run and is raised here.
py::dict runSetupFile(const std::string& path, const std::optional<std::string>& out, int jobs,
                      int threads, bool redo, int shardIndex, int shardCount,
                      const py::object& onProgress, const py::object& onSubjects,
                      const py::object& onWarning) {
    jk::Setup setup = guarded("SetupError", [&] { return jk::readSetupFile(path); });
    if (out) setup.outputPath = *out;
    std::atomic<int> stop{0};
    std::exception_ptr callbackError;
    // Called with the GIL held; a raising callback stops the run.
    auto call = [&](const py::object& fn, auto&&... args) {
        if (stop.load() != 0) return;
        try {
            fn(args...);
        } catch (py::error_already_set&) {
            if (!callbackError) callbackError = std::current_exception();
            stop = SIGINT;
        }
    };
    jk::RunCallbacks callbacks;  // only those given: each takes the GIL
    if (!onProgress.is_none())
        callbacks.progress = [&](const std::string& subject, const std::string& trial, long done,
                                 long total) {
            py::gil_scoped_acquire gil;
            call(onProgress, subject, trial, done, total);
        };
    if (!onSubjects.is_none())
        callbacks.subjectsProgress = [&](int done, int total, long frames, double seconds) {
            py::gil_scoped_acquire gil;
            call(onSubjects, done, total, frames, seconds);
        };
    if (!onWarning.is_none())
        callbacks.warn = [&](const std::string& message) {
            py::gil_scoped_acquire gil;
            call(onWarning, message);
        };
    jk::RunOptions options;
    options.jobs = jobs;
    options.threads = defaultThreads(threads);
    options.redo = redo;
    options.shardIndex = shardIndex;
    options.shardCount = shardCount;
    options.stop = &stop;
    jk::RunReport report;
    std::exception_ptr runError;
    bool keyboardInterrupt = false;
    {
        py::gil_scoped_release release;
        std::atomic<bool> finished{false};
        std::thread worker([&] {
            try {
                report = jk::runSetup(setup, "jointkin.run(" + path + ")", callbacks, options);
            } catch (...) {
                runError = std::current_exception();
            }
            finished = true;
        });
        while (!finished.load()) {
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
            py::gil_scoped_acquire gil;
            if (PyErr_CheckSignals() != 0) {
                if (PyErr_ExceptionMatches(PyExc_KeyboardInterrupt)) keyboardInterrupt = true;
                if (callbackError)
                    PyErr_Clear();
                else
                    callbackError = std::make_exception_ptr(py::error_already_set());
                stop = SIGINT;
            }
        }
        worker.join();
    }
    if (runError) guarded("RunError", [&] { std::rethrow_exception(runError); });
    if (callbackError && !keyboardInterrupt) std::rethrow_exception(callbackError);
    py::list subjects;
    for (const jk::SubjectOutcome& s : report.subjects)
        subjects.append(py::dict(py::arg("id") = s.id, py::arg("ok") = s.ok,
                                 py::arg("resumed") = s.resumed, py::arg("error") = s.error,
                                 py::arg("not_resumed_because") = s.notResumedBecause));
    py::dict result(py::arg("output") = setup.outputPath, py::arg("subjects") = subjects,
                    py::arg("frames") = report.frames, py::arg("seconds") = report.seconds,
                    py::arg("interrupted") = report.interrupted,
                    py::arg("written") = report.written);
    if (callbackError) std::rethrow_exception(callbackError);
    return result;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
    m.doc() = "jointkin's compiled core; use the package `jointkin`, not this module.";
    m.attr("__version__") = jk::kVersion;

    py::class_<jk::MarkerTrial, TrialPtr>(m, "MarkerTrial")
        .def_readonly("source_file", &jk::MarkerTrial::sourceFile)
        .def_readonly("labels", &jk::MarkerTrial::labels)
        .def_property_readonly("units",
                               [](const jk::MarkerTrial& t) { return jk::toString(t.fileUnit); })
        .def_readonly("unit_source", &jk::MarkerTrial::unitSource)
        .def_property_readonly("rate", &jk::MarkerTrial::findSampleRate)
        .def_property_readonly("frame_count", &jk::MarkerTrial::frameCount)
        // Views, no copy: they keep the trial alive.
        .def_property_readonly("time",
                               [](const py::object& self) {
                                   const auto& t = self.cast<const jk::MarkerTrial&>();
                                   return py::array_t<double>(
                                       static_cast<py::ssize_t>(t.time_s.size()), t.time_s.data(),
                                       self);
                               })
        .def("marker_view", [](const py::object& self, int marker) {
            const auto& t = self.cast<const jk::MarkerTrial&>();
            if (marker < 0 || marker >= t.markerCount()) throw py::index_error("marker index");
            return markerView(t, marker, self);
        });

    m.def("read_trial", &readTrialFile, py::arg("path"), py::arg("units") = py::none(),
          py::arg("lab_axes") = py::none(), py::arg("threads") = 0);
    m.def("make_trial", &makeTrial, py::arg("labels"), py::arg("arrays"), py::arg("time"),
          py::arg("units"), py::arg("source"));

    py::class_<jk::Model, std::shared_ptr<jk::Model>>(m, "Model")
        .def_readonly("source_text", &jk::Model::sourceText)
        .def("describe", &describeModel);
    m.def("read_model", [](const std::string& path) {
        return guarded("ModelError",
                       [&] { return std::make_shared<jk::Model>(jk::readModelFile(path)); });
    });
    m.def("read_model_text", [](const std::string& text, const std::string& path) {
        return guarded("ModelError",
                       [&] { return std::make_shared<jk::Model>(jk::readModelText(text, path)); });
    });

    py::class_<PyCalibration>(m, "Calibration")
        .def("static_angles", &staticAngles, py::arg("unit"))
        .def("poses", &calibrationPoses)
        .def("angles", &calcAngles, py::arg("trial"), py::arg("unit"), py::arg("threads") = 0);
    m.def("calibrate", [](const std::shared_ptr<jk::Model>& model, const jk::MarkerTrial& trial) {
        return calibrate(model, trial);
    });

    m.def("run", &runSetupFile, py::arg("path"), py::arg("out"), py::arg("jobs"),
          py::arg("threads"), py::arg("redo"), py::arg("shard_index"), py::arg("shard_count"),
          py::arg("on_progress"), py::arg("on_subjects"), py::arg("on_warning"));
}
