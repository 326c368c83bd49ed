// Google Benchmark micro-benchmarks of the matcher kernels (not part of ctest; run by hand):
//   build/release/bin/bench_kernels --benchmark_filter=Sad
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "base/allocator.hpp"
#include "stereo/local/local_kernels.hpp"
#include "filter/filters.hpp"
#include "ground/ground.hpp"
#include "ground/regions.hpp"
#include "sim/scene.hpp"
#include "stereo/disparity.hpp"
#include "stereo/matcher.hpp"

using namespace parallax;

namespace {

std::pair<cv::Mat, cv::Mat> texturedPair(int w, int h) {
    cv::Mat base(h, w + 64, CV_32F);
    cv::RNG rng(7);
    rng.fill(base, cv::RNG::UNIFORM, 0, 255);
    cv::GaussianBlur(base, base, {5, 5}, 1.0);
    cv::Mat l, r;
    base(cv::Rect(0, 0, w, h)).convertTo(l, CV_8U);
    base(cv::Rect(24, 0, w, h)).convertTo(r, CV_8U);
    return {l, r};
}

void setCounters(benchmark::State& state, int w, int h, int d) {
    state.counters["Mpd/s"] =
        benchmark::Counter(static_cast<double>(w) * h * d * static_cast<double>(state.iterations()) / 1e6, benchmark::Counter::kIsRate);
}

}  // namespace

/// Whole SAD matcher, one thread: args = window, disparities.
static void BM_SadMatcher(benchmark::State& state) {
    const auto [l, r] = texturedPair(640, 480);
    stereo::StereoParams sp;
    sp.numDisparities = static_cast<int>(state.range(1));
    sp.threads = 1;
    auto m = stereo::createSadMatcher(sp, {static_cast<int>(state.range(0))}, {});
    stereo::DisparityMap out;
    for (auto _ : state) benchmark::DoNotOptimize(m->compute(l, r, out));
    setCounters(state, l.cols, l.rows, sp.numDisparities);
}
BENCHMARK(BM_SadMatcher)->Args({5, 128})->Args({7, 128})->Args({21, 128})->Args({7, 64})->Unit(benchmark::kMillisecond);

/// Whole census matcher, one thread: args = census window, SHD window, disparities.
static void BM_CensusMatcher(benchmark::State& state) {
    const auto [l, r] = texturedPair(640, 480);
    stereo::StereoParams sp;
    sp.numDisparities = static_cast<int>(state.range(2));
    sp.threads = 1;
    auto m = stereo::createCensusMatcher(sp, {static_cast<int>(state.range(0)), 1}, {static_cast<int>(state.range(1))}, {});
    stereo::DisparityMap out;
    for (auto _ : state) benchmark::DoNotOptimize(m->compute(l, r, out));
    setCounters(state, l.cols, l.rows, sp.numDisparities);
}
BENCHMARK(BM_CensusMatcher)->Args({9, 11, 128})->Args({11, 13, 101})->Args({7, 5, 64})->Unit(benchmark::kMillisecond);

/// Census transform alone: arg = window side.
static void BM_CensusTransform(benchmark::State& state) {
    const auto [l, r] = texturedPair(640, 480);
    cv::Mat wide;
    l.convertTo(wide, CV_16U);
    const int radius = static_cast<int>(state.range(0)) / 2;
    std::vector<std::uint16_t> planes(l.total() * stereo::local::censusWordCount(radius));
    for (auto _ : state) {
        stereo::local::censusTransform(wide.ptr<std::uint16_t>(0), wide.step1(), wide.cols, wide.rows, radius, planes.data(), l.total());
        benchmark::DoNotOptimize(planes.data());
    }
}
BENCHMARK(BM_CensusTransform)->Arg(5)->Arg(9)->Arg(11)->Unit(benchmark::kMillisecond);

/// OpenCV StereoBM for reference, one thread.
static void BM_OpenCvBm(benchmark::State& state) {
    const auto [l, r] = texturedPair(640, 480);
    stereo::StereoParams sp;
    sp.numDisparities = 128;
    sp.threads = 1;
    stereo::BmParams bm;
    bm.blockSize = static_cast<int>(state.range(0));
    bm.speckleWindow = 0;
    auto m = stereo::createBmMatcher(sp, bm);
    stereo::DisparityMap out;
    for (auto _ : state) benchmark::DoNotOptimize(m->compute(l, r, out));
    setCounters(state, l.cols, l.rows, 128);
}
BENCHMARK(BM_OpenCvBm)->Arg(7)->Arg(21)->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
    parallax::keepFrameBuffersInHeap();
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}

// ---- Ground path at 640x480 on the census disparity of a rendered frame of the synthetic scene ----

namespace {

struct GroundInput {
    cv::Mat disparity, valid, vdisp;
    double focalPx = 0, baselineM = 0;
};

const GroundInput& groundInput() {
    static const GroundInput in = [] {
        sim::SceneSpec spec;
        spec.width = 640;
        spec.height = 480;
        spec.focalPx *= 2;
        const sim::Scene scene = sim::makeScene(spec);
        const sim::RenderedPair pair = sim::renderFrame(scene, 30);
        cv::Mat l, r;
        cv::cvtColor(pair.left, l, cv::COLOR_BGR2GRAY);
        cv::cvtColor(pair.right, r, cv::COLOR_BGR2GRAY);
        stereo::StereoParams sp;
        sp.numDisparities = 128;
        auto m = stereo::createCensusMatcher(sp, {9}, {11}, {});
        stereo::DisparityMap d;
        (void)m->compute(l, r, d);
        GroundInput g;
        g.disparity = d.toFloat();
        g.valid = d.valid.clone();
        g.vdisp = ground::vDisparity(g.disparity, g.valid, 127);
        g.focalPx = spec.focalPx;
        g.baselineM = spec.baselineM;
        return g;
    }();
    return in;
}

}  // namespace

static void BM_VDisparity(benchmark::State& state) {
    keepFrameBuffersInHeap();
    const auto& in = groundInput();
    for (auto _ : state) benchmark::DoNotOptimize(ground::vDisparity(in.disparity, in.valid, 127));
}
BENCHMARK(BM_VDisparity)->Unit(benchmark::kMillisecond);

static void BM_FitRoadProfile(benchmark::State& state) {
    const auto& in = groundInput();
    for (auto _ : state) benchmark::DoNotOptimize(ground::fitRoadProfile(in.vdisp, in.disparity, in.valid, {}));
}
BENCHMARK(BM_FitRoadProfile)->Unit(benchmark::kMillisecond);

static void BM_ClassifyAndRegions(benchmark::State& state) {
    keepFrameBuffersInHeap();
    const auto& in = groundInput();
    const auto profile = ground::fitRoadProfile(in.vdisp, in.disparity, in.valid, {});
    ground::FuzzyParams fuzzy;
    fuzzy.a1Max = 1.0;
    ground::FuzzyRoadTable table;
    table.build(fuzzy, 128, in.disparity.rows);
    const double tOf = in.focalPx * in.baselineM / 20.0;
    const ground::ViewGeometry view{in.disparity.cols, in.focalPx, in.baselineM, 319.5, 20.0};
    for (auto _ : state) {
        const cv::Mat classes = ground::classify(in.disparity, in.valid, profile, table, fuzzy, tOf);
        benchmark::DoNotOptimize(ground::buildRegions(classes, in.disparity, view, {}, 5));
    }
}
BENCHMARK(BM_ClassifyAndRegions)->Unit(benchmark::kMillisecond);

static void BM_FuzzyTableBuild(benchmark::State& state) {
    ground::FuzzyParams fuzzy;
    for (auto _ : state) {
        ground::FuzzyRoadTable table;
        table.build(fuzzy, 128, 480);
        benchmark::DoNotOptimize(table.table().data);
    }
}
BENCHMARK(BM_FuzzyTableBuild)->Unit(benchmark::kMillisecond);

/// The filter stage at 640x480: guided filter (r = 4) on a float disparity with the grey guide.
static void BM_GuidedFilter(benchmark::State& state) {
    keepFrameBuffersInHeap();
    const auto [guide, unused] = texturedPair(640, 480);
    cv::Mat disparity(480, 640, CV_32F);
    cv::RNG rng(3);
    rng.fill(disparity, cv::RNG::UNIFORM, 1.0f, 60.0f);
    cv::Mat valid = cv::Mat(480, 640, CV_8U, cv::Scalar(255));
    valid(cv::Rect(0, 0, 40, 480)).setTo(0);
    for (auto _ : state) {
        cv::Mat d = disparity.clone();
        filter::guidedFilter(guide, d, valid, static_cast<int>(state.range(0)), 4.0);
        benchmark::DoNotOptimize(d.data);
    }
}
BENCHMARK(BM_GuidedFilter)->Arg(4)->Arg(8)->Unit(benchmark::kMillisecond);

static void BM_Opening(benchmark::State& state) {
    keepFrameBuffersInHeap();
    cv::Mat disparity(480, 640, CV_32F), scratch, count;
    cv::RNG rng(3);
    rng.fill(disparity, cv::RNG::UNIFORM, 1.0f, 60.0f);
    const cv::Mat valid(480, 640, CV_8U, cv::Scalar(255));
    for (auto _ : state) {
        cv::Mat d = disparity.clone();
        filter::openDisparity(d, valid, static_cast<int>(state.range(0)), filter::KernelShape::Square, state.range(1) / 100.0, scratch, count);
        benchmark::DoNotOptimize(d.data);
    }
}
BENCHMARK(BM_Opening)->Args({5, 100})->Args({5, 80})->Unit(benchmark::kMillisecond);  // size, opening.min_valid_share in %

/// Range-sensor culling at 640x480 (f 320 px, B 0.12 m): an ultrasonic (15 deg) and a ToF (25 deg) reading, both
/// applied, over a disparity whose every pixel is valid and farther than the readings (each is tested, none culled).
static void BM_CullWithRangeSensors(benchmark::State& state) {
    keepFrameBuffersInHeap();
    cv::Mat disparity(480, 640, CV_32F);
    cv::RNG rng(3);
    rng.fill(disparity, cv::RNG::UNIFORM, 1.0f, 10.0f);  // 3.8 m and farther
    const cv::Mat allValid(480, 640, CV_8U, cv::Scalar(255));
    const std::vector<filter::RangeReading> readings = {{"ultrasonic", 2.0, 0.0}, {"tof", 2.5, 0.0}};
    const filter::CullParams params;
    for (auto _ : state) {
        cv::Mat d = disparity.clone(), v = allValid.clone();
        benchmark::DoNotOptimize(filter::cullWithRangeSensors(d, v, readings, params, 320.0, 0.12, {320.0, 240.0}));
    }
}
BENCHMARK(BM_CullWithRangeSensors)->Unit(benchmark::kMillisecond);

/// The self mask's drop (stereo::rejectSelfOccluded) on EuRoC's 752x480: a band of 10 % along the right view's
/// bottom and a corner of the left's, every pixel valid (the worst case: each is looked up).
static void BM_RejectSelfOccluded(benchmark::State& state) {
    const cv::Size size(752, 480);
    cv::Mat d(size, CV_32F);
    cv::RNG rng(3);
    rng.fill(d, cv::RNG::UNIFORM, 1.0, 60.0);
    const stereo::DisparityMap input = stereo::DisparityMap::fromFloat(d, cv::Mat(size, CV_8U, cv::Scalar(255)), 0, 64);
    cv::Mat left = cv::Mat::zeros(size, CV_8U), right = cv::Mat::zeros(size, CV_8U);
    right(cv::Rect(0, 432, 752, 48)).setTo(255);
    left(cv::Rect(700, 440, 52, 40)).setTo(255);
    stereo::DisparityMap map;
    for (auto _ : state) {
        state.PauseTiming();
        input.disparity16.copyTo(map.disparity16);
        input.valid.copyTo(map.valid);
        state.ResumeTiming();
        benchmark::DoNotOptimize(stereo::rejectSelfOccluded(map, left, right));
    }
}
BENCHMARK(BM_RejectSelfOccluded)->Unit(benchmark::kMillisecond);
