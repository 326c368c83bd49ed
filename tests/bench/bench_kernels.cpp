// Google Benchmark micro-benchmarks of the matcher kernels (not part of ctest; run by hand):
//   build/release/bin/bench_kernels --benchmark_filter=Sad
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "base/allocator.hpp"
#include "stereo/local/local_kernels.hpp"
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
