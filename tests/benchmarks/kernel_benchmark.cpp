// The per-frame kernel: markers of both clusters -> technical frames ->
// anatomical frames -> knee rotation -> both angle sets, on the bundled jump
// repeated to the requested length. Reports frames per second (items/s, and
// the frames/s counter of the 1 M-frame case). The whole process runs on one
// CPU (see main), so every case measures one core even where the library
// spreads work over threads.
#include <benchmark/benchmark.h>

#include <random>
#include <string>

#if defined(__linux__)
#include <sched.h>
#endif

#include "jointkin/kinematics.h"
#include "jointkin/kinematics_block.h"
#include "jointkin/model_xml.h"
#include "jointkin/trial_io.h"

namespace {

struct Fixture {
    jointkin::Model model;
    jointkin::Calibration calibration;
    jointkin::MarkerTrial jump;

    Fixture() {
        const std::string root = JOINTKIN_SOURCE_DIR;
        model = jointkin::readModelFile(root + "/models/knee_right.xml");
        const jointkin::TrialReadOptions options;
        calibration = jointkin::calcCalibration(
            model, jointkin::readTrial(root + "/examples/static_trial.mat", options));
        jump = jointkin::readTrial(root + "/examples/jump_dynamic.mat", options);
    }

    // The jump repeated to n frames.
    jointkin::MarkerTrial makeTrial(long n) const {
        jointkin::MarkerTrial t;
        t.sourceFile = "benchmark";
        std::vector<double> time_s(static_cast<size_t>(n));
        for (long f = 0; f < n; ++f) time_s[static_cast<size_t>(f)] = 0.01 * static_cast<double>(f);
        t.time_s = std::move(time_s);
        for (int m = 0; m < jump.markerCount(); ++m) {
            Eigen::Matrix3Xd p(3, n);
            for (long f = 0; f < n; ++f) p.col(f) = jump.positions[m].col(f % jump.frameCount());
            t.addMarker(jump.labels[m], p);
        }
        return t;
    }
};

const Fixture& getFixture() {
    static const Fixture fixture;
    return fixture;
}

void BM_KneeTrialKinematics(benchmark::State& state) {
    const Fixture& fx = getFixture();
    const jointkin::MarkerTrial trial = fx.makeTrial(state.range(0));
    jointkin::TrialKinematics k;  // reused: the kernel, not the allocator, is measured
    for (auto _ : state) {
        jointkin::calcTrialKinematics(fx.model, fx.calibration, trial, k);
        benchmark::DoNotOptimize(k.joints[0].sets[0].data());
    }
    state.SetItemsProcessed(state.iterations() * state.range(0));
    state.SetLabel("frames; knee, 2 segments, 2 angle sets");
}
BENCHMARK(BM_KneeTrialKinematics)->Arg(1 << 14)->Arg(1 << 20)->Unit(benchmark::kMillisecond);

#if defined(__linux__)
cpu_set_t gGivenCpus;  // the CPUs the process was started with
bool gPinned = false;
#endif

// For `threads` > 1, the calling thread (and the threads the kernel starts
// from it) may run on every CPU the process was started with until the end of
// the scope; then it is pinned again.
class ScopedCpus {
  public:
    explicit ScopedCpus(int threads) {
#if defined(__linux__)
        widened_ = threads > 1 && gPinned;
        if (!widened_) return;
        sched_getaffinity(0, sizeof pinned_, &pinned_);
        sched_setaffinity(0, sizeof gGivenCpus, &gGivenCpus);
#else
        (void)threads;
#endif
    }
    ~ScopedCpus() {
#if defined(__linux__)
        if (widened_) sched_setaffinity(0, sizeof pinned_, &pinned_);
#endif
    }
    ScopedCpus(const ScopedCpus&) = delete;
    ScopedCpus& operator=(const ScopedCpus&) = delete;

  private:
#if defined(__linux__)
    bool widened_ = false;
    cpu_set_t pinned_;
#endif
};

// Issue 10's kernel row: the knee model on one core, 1 M frames resident in
// memory (the trial is built once and the result reused, so neither the reader
// nor first touch of fresh memory is timed), through the public
// calcTrialKinematics. Reports wall-clock frames/s.
void BM_KneeKernelMillionFramesResident(benchmark::State& state) {
    constexpr long kFrames = 1000000;
    const Fixture& fx = getFixture();
    static const jointkin::MarkerTrial trial = fx.makeTrial(kFrames);
    jointkin::TrialKinematics k;
    jointkin::calcTrialKinematics(fx.model, fx.calibration, trial, k);  // touches k's buffers
    for (auto _ : state) {
        jointkin::calcTrialKinematics(fx.model, fx.calibration, trial, k);
        benchmark::DoNotOptimize(k.joints[0].sets[0].data());
    }
    state.counters["frames/s"] = benchmark::Counter(static_cast<double>(kFrames),
                                                    benchmark::Counter::kIsIterationInvariantRate);
    size_t angleSets = 0;
    for (const jointkin::JointAngles& joint : k.joints) angleSets += joint.sets.size();
    state.SetLabel(fx.model.name + ": " + std::to_string(fx.model.segments.size()) + " segments, " +
                   std::to_string(angleSets) + " angle sets");
}
BENCHMARK(BM_KneeKernelMillionFramesResident)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same 1 M frames as a run computes them: streamed in blocks that a sink
// takes as they are finished (here it only reads one value of each), so no
// whole-trial output array is filled. Arguments: threads, and 1 to fill the
// blocks' poses (--poses) or 0 to leave them out (the default lean output).
void BM_KneeKernelMillionFramesStreamed(benchmark::State& state) {
    constexpr long kFrames = 1000000;
    // A row of several threads runs on every CPU the process was given; the
    // one-thread rows stay on the one CPU main() pinned it to.
    const ScopedCpus cpus(static_cast<int>(state.range(0)));
    const Fixture& fx = getFixture();
    static const jointkin::MarkerTrial trial = fx.makeTrial(kFrames);
    jointkin::StreamOptions options;
    options.threads = static_cast<int>(state.range(0));
    options.storePoses = state.range(1) != 0;
    double sum = 0;
    auto sink = [&](const jointkin::KinematicsBlock& block) { sum += block.joints[0].sets[0][0]; };
    jointkin::streamTrialKinematics(fx.model, fx.calibration, trial, options, sink);
    for (auto _ : state) {
        jointkin::streamTrialKinematics(fx.model, fx.calibration, trial, options, sink);
        benchmark::DoNotOptimize(sum);
    }
    state.counters["frames/s"] = benchmark::Counter(static_cast<double>(kFrames),
                                                    benchmark::Counter::kIsIterationInvariantRate);
    state.SetLabel(options.storePoses ? "with poses" : "lean (no poses)");
}
BENCHMARK(BM_KneeKernelMillionFramesStreamed)
    ->ArgNames({"threads", "poses"})
    ->Args({1, 0})
    ->Args({1, 1})
    ->Args({2, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_SequenceAnglesBatch(benchmark::State& state) {
    const long n = state.range(0);
    std::mt19937_64 rng(1);
    std::normal_distribution<double> normal;
    std::vector<SimTK::Mat33> R(n);
    for (SimTK::Mat33& r : R) {
        SimTK::Vec4 q(normal(rng), normal(rng), normal(rng), normal(rng));
        r = SimTK::Rotation(SimTK::Quaternion(q / q.norm())).asMat33();
    }
    const jointkin::RotationSequence xyz = *jointkin::RotationSequence::parse("XYZ", "body-fixed");
    std::vector<double> q(3 * n), scratch;
    for (auto _ : state) {
        jointkin::calcSequenceAnglesBatch(R.data(), n, xyz, q.data(), scratch);
        benchmark::DoNotOptimize(q.data());
    }
    state.SetItemsProcessed(state.iterations() * n);
    state.SetLabel("rotations");
}
BENCHMARK(BM_SequenceAnglesBatch)->Arg(1 << 14);

void BM_ThreeMarkerFrame(benchmark::State& state) {
    const Fixture& fx = getFixture();
    const long n = state.range(0);
    const jointkin::MarkerTrial trial = fx.makeTrial(n);
    const jointkin::TechnicalFrameRule& rule = *fx.model.segments[0].technical;
    std::vector<const double*> markers;
    for (const std::string& name : rule.markerNames())
        markers.push_back(trial.positions[trial.findMarker(name)].data());
    std::vector<SimTK::Transform> X(n);
    std::vector<unsigned char> flags(n);
    for (auto _ : state) {
        rule.calcPoses(markers.data(), n, X.data(), flags.data());
        benchmark::DoNotOptimize(X.data());
    }
    state.SetItemsProcessed(state.iterations() * n);
    state.SetLabel("frames");
}
BENCHMARK(BM_ThreeMarkerFrame)->Arg(1 << 14);

// Restricts this process, and every thread it starts from now on, to the CPU it
// runs on. Returns that CPU, or -1 where it cannot (then the cases may use more).
int pinToOneCpu() {
#if defined(__linux__)
    if (sched_getaffinity(0, sizeof gGivenCpus, &gGivenCpus) != 0) return -1;
    const int cpu = sched_getcpu();
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(cpu, &one);
    if (cpu >= 0 && sched_setaffinity(0, sizeof one, &one) == 0) {
        gPinned = true;
        return cpu;
    }
#endif
    return -1;
}

}  // namespace

int main(int argc, char** argv) {
    const int cpu = pinToOneCpu();
    benchmark::AddCustomContext("cpu", cpu >= 0 ? "pinned to CPU " + std::to_string(cpu) +
                                                      " (rows of threads:2 and more: every CPU)"
                                                : "not pinned (may use several cores)");
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
