// The per-frame kernel: markers of both clusters -> technical frames ->
// anatomical frames -> knee rotation -> both angle sets, on the bundled jump
// repeated to the requested length. Reports frames per second (items/s).
#include <benchmark/benchmark.h>

#include <random>

#include "jointkin/kinematics.h"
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
        t.time_s.resize(n);
        for (long f = 0; f < n; ++f) t.time_s[f] = 0.01 * static_cast<double>(f);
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

}  // namespace

BENCHMARK_MAIN();
