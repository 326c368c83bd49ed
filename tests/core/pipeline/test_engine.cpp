// The one frame loop in its interactive use (the desk app's controls) and its exception boundary.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <opencv2/core.hpp>

#include "capture/memory_source.hpp"
#include "pipeline/engine.hpp"
#include "pipeline/runner.hpp"
#include "core/pipeline/rendered_frames.hpp"

using namespace parallax;

namespace {

using test::renderedFrames;
using test::sampleCalibration;

/// What an interactive engine delivered, for a test thread to wait on.
struct Delivered {
    std::mutex mutex;
    std::vector<std::pair<std::int64_t, std::uint64_t>> frames;  ///< index, config generation
    std::vector<std::string> errors;
    std::atomic<int> ends{0};

    std::size_t count() {
        std::lock_guard lock(mutex);
        return frames.size();
    }
    std::pair<std::int64_t, std::uint64_t> last() {
        std::lock_guard lock(mutex);
        return frames.back();
    }
};

/// Waits up to 20 s (sanitizers are slow) for `done`.
template <class F>
bool waitFor(F done) {
    for (int i = 0; i < 2000 && !done(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return done();
}

/// Settles: nothing more arrives for 300 ms.
void settle(Delivered& d) {
    std::size_t before = d.count();
    for (;;) {
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        const std::size_t now = d.count();
        if (now == before) return;
        before = now;
    }
}

/// Declared after the thread that runs an interactive engine: stops it on every way out of the test (a failed
/// ASSERT returns early, and the thread's join would otherwise wait for an engine that runs until stop()).
struct StopOnExit {
    pipeline::Engine& engine;
    ~StopOnExit() { engine.stop(); }
};

pipeline::Engine::Options interactiveOptions(Delivered& d) {
    pipeline::Engine::Options o;
    o.interactive = true;
    o.onError = [&d](const std::string& e) {
        std::lock_guard lock(d.mutex);
        d.errors.push_back(e);
    };
    o.onEnd = [&d] { ++d.ends; };
    return o;
}

pipeline::Engine::Sink collect(Delivered& d) {
    return [&d](pipeline::FrameResult&& r) {
        std::lock_guard lock(d.mutex);
        d.frames.emplace_back(r.index, r.configGeneration);
    };
}

/// Frames whose read throws at `throwAt` (a decoder that raises instead of returning an error).
class ThrowingSource : public capture::StereoSource {
public:
    ThrowingSource(std::vector<StereoFrame> frames, std::int64_t throwAt) : m_frames(std::move(frames)), m_throwAt(throwAt) {
        m_info.uri = "throwing";
        m_info.size = m_frames.front().left.size();
        m_info.frameCount = static_cast<std::int64_t>(m_frames.size());
        m_info.seekable = true;
        m_info.fps = 1000;
    }
    Result<std::optional<StereoFrame>> read() override {
        if (m_next >= static_cast<std::int64_t>(m_frames.size())) return std::optional<StereoFrame>{};
        const std::int64_t i = m_next++;
        if (i == m_throwAt) throw std::runtime_error("decoder exploded");
        return std::optional<StereoFrame>(m_frames[static_cast<std::size_t>(i)]);
    }
    Status seek(std::int64_t index) override {
        m_next = index;
        return Status::ok();
    }
    const capture::SourceInfo& info() const override { return m_info; }

private:
    std::vector<StereoFrame> m_frames;
    std::int64_t m_throwAt, m_next = 0;
    capture::SourceInfo m_info;
};

}  // namespace

TEST(Engine, PausedItStepsSeeksAndRefreshesTheFrameOnShow) {
    pipeline::Pipeline p;
    ASSERT_TRUE(p.configure({}, sampleCalibration()).isOk());
    capture::MemorySource source(renderedFrames(8), 10.0);
    const capture::SensorTracks none;
    Delivered d;
    pipeline::Engine engine(p, source, none, collect(d), interactiveOptions(d));
    engine.setPlaying(false);
    std::jthread thread([&] { EXPECT_TRUE(engine.run().isOk()); });
    const StopOnExit stopOnExit{engine};

    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    EXPECT_EQ(d.count(), 0u) << "paused: nothing is read";
    engine.step();
    ASSERT_TRUE(waitFor([&] { return d.count() == 1; }));
    EXPECT_EQ(d.last().first, 0);
    engine.seek(5);
    ASSERT_TRUE(waitFor([&] { return d.count() == 2; }));
    EXPECT_EQ(d.last().first, 5);
    // A parameter change on a paused frame: the same frame again, with the new configuration.
    config::PipelineConfig changed;
    changed.guided.epsilon *= 2;
    ASSERT_TRUE(p.configure(changed, sampleCalibration()).isOk());
    engine.refresh();
    ASSERT_TRUE(waitFor([&] { return d.count() == 3; }));
    EXPECT_EQ(d.last(), (std::pair<std::int64_t, std::uint64_t>{5, 2}));
    // Then once more, after the frames before it again (the k-of-n confirmation's history under the new configuration).
    ASSERT_TRUE(waitFor([&] { return d.count() == 4; }));
    EXPECT_EQ(d.last(), (std::pair<std::int64_t, std::uint64_t>{5, 2}));
    engine.step();
    ASSERT_TRUE(waitFor([&] { return d.count() == 5; }));
    EXPECT_EQ(d.last().first, 6);
    settle(d);
    EXPECT_EQ(d.count(), 5u) << "paused: only what was asked for";
    engine.stop();
    thread.join();
    EXPECT_TRUE(d.errors.empty());
}

namespace {
/// A frame's confirmed grids: "B" blocked (with its distance), "?" unknown, "." free.
std::string gridsOf(const pipeline::FrameResult& r) {
    std::string s;
    if (r.regions)
        for (const auto& g : r.regions->grids)
            s += g.blocked ? "B" + std::to_string(std::lround(g.zM * 100)) + " " : g.seen ? ". " : "? ";
    return s;
}

/// Each frame's confirmed grids in a run through the clip from its start.
std::vector<std::string> gridsThroughTheClip(const std::vector<StereoFrame>& frames, const config::PipelineConfig& cfg) {
    pipeline::Pipeline p;
    EXPECT_TRUE(p.configure(cfg, sampleCalibration()).isOk());
    capture::MemorySource source(frames, 10.0);
    const capture::SensorTracks none;
    std::vector<std::string> grids;
    pipeline::Engine batch(p, source, none, [&](pipeline::FrameResult&& r) { grids.push_back(gridsOf(r)); }, {});
    EXPECT_TRUE(batch.run().isOk());
    return grids;
}

/// What an interactive engine delivered, with each frame's grids.
struct ShownGrids {
    std::mutex mutex;
    std::vector<std::pair<std::int64_t, std::string>> shown;
    Delivered delivered;
    pipeline::Engine::Sink sink() {
        return [this](pipeline::FrameResult&& r) {
            {
                std::lock_guard lock(mutex);
                shown.emplace_back(r.index, gridsOf(r));
            }
            collect(delivered)(std::move(r));
        };
    }
};

/// `frames` in an interactive engine at the default configuration, paused, its thread running until finish() or the
/// end of the test; each delivered frame's grids kept.
struct PausedOnTheClip {
    pipeline::Pipeline pipeline;
    capture::MemorySource source;
    const capture::SensorTracks none;
    ShownGrids grids;
    pipeline::Engine engine;
    std::jthread thread;  // last: started once the engine is built, joined first

    explicit PausedOnTheClip(const std::vector<StereoFrame>& frames)
        : source(frames, 10.0), engine(pipeline, source, none, grids.sink(), interactiveOptions(grids.delivered)) {
        EXPECT_TRUE(pipeline.configure({}, sampleCalibration()).isOk());
        engine.setPlaying(false);
        thread = std::jthread([this] { EXPECT_TRUE(engine.run().isOk()); });
    }
    ~PausedOnTheClip() { engine.stop(); }  // a failed ASSERT returns early: the thread's join must not wait forever
    /// Waits until nothing more arrives, then stops the engine and joins its thread.
    void finish() {
        settle(grids.delivered);
        engine.stop();
        thread.join();
    }
};
}  // namespace

TEST(Engine, ASeekShowsTheFrameAsARunThroughTheClipDoes) {
    // The k-of-n confirmation makes a frame's sectors depend on the frames before it: after a jump the engine reads
    // those first (without delivering them), so the frame's grids are what the run from the start gives them, not
    // unknown until confirmed.
    const auto frames = renderedFrames(8);
    const auto throughTheClip = gridsThroughTheClip(frames, {});
    ASSERT_EQ(throughTheClip.size(), 8u);
    ASSERT_NE(throughTheClip[6].find('B'), std::string::npos) << "the test needs a blocked grid at frame 6";

    PausedOnTheClip run(frames);
    ASSERT_EQ(run.pipeline.historyFrames(), 2);  // the defaults: 2 of the last 3 frames
    auto& d = run.grids.delivered;
    const auto& shown = run.grids.shown;
    run.engine.seek(6);
    ASSERT_TRUE(waitFor([&] { return d.count() == 1; }));
    run.engine.seek(1);  // nearer the start than the history: what there is of it
    ASSERT_TRUE(waitFor([&] { return d.count() == 2; }));
    run.finish();
    ASSERT_EQ(shown.size(), 2u) << "only the frames sought are delivered";
    EXPECT_EQ(shown[0], (std::pair<std::int64_t, std::string>{6, throughTheClip[6]}));
    EXPECT_EQ(shown[1], (std::pair<std::int64_t, std::string>{1, throughTheClip[1]}));
    EXPECT_TRUE(d.errors.empty());
}

TEST(Engine, AFrameBeforeTheOneSoughtThatCannotBeReadDoesNotMoveTheTarget) {
    // The source moves past a frame it cannot read: counted as read, the frame delivered is still the one sought.
    pipeline::Pipeline p;
    ASSERT_TRUE(p.configure({}, sampleCalibration()).isOk());
    ASSERT_EQ(p.historyFrames(), 2);
    ThrowingSource source(renderedFrames(8), 5);
    const capture::SensorTracks none;
    Delivered d;
    pipeline::Engine engine(p, source, none, collect(d), interactiveOptions(d));
    engine.setPlaying(false);
    std::jthread thread([&] { EXPECT_TRUE(engine.run().isOk()); });
    const StopOnExit stopOnExit{engine};
    engine.seek(6);  // reads 4, 5 (fails), then 6
    ASSERT_TRUE(waitFor([&] { return d.count() == 1; }));
    settle(d);
    engine.stop();
    thread.join();
    EXPECT_EQ(d.frames.size(), 1u);
    EXPECT_EQ(d.last().first, 6);
    ASSERT_EQ(d.errors.size(), 1u);
    EXPECT_NE(d.errors[0].find("decoder exploded"), std::string::npos) << d.errors[0];
}

TEST(Engine, AChangeOnAPausedFrameEndsAsARunThroughTheClipWithItGives) {
    // The confirmation of a paused frame counts the frames before it: after a change they are processed again,
    // so the frame ends as a run with the new configuration gives it. Here z_f comes in from 20 to 5 m: a grid
    // blocked at 14 m in the frames before stayed blocked (2 of 3) until they were judged again.
    const auto frames = renderedFrames(8);
    config::PipelineConfig nearer;
    nearer.ground.farthestM = 5.0;
    const auto before = gridsThroughTheClip(frames, {}), after = gridsThroughTheClip(frames, nearer);
    ASSERT_EQ(after.size(), 8u);
    ASSERT_NE(before[6], after[6]) << "the change must change frame 6's grids for the test to mean something";

    PausedOnTheClip run(frames);
    auto& d = run.grids.delivered;
    const auto& shown = run.grids.shown;
    run.engine.seek(6);
    ASSERT_TRUE(waitFor([&] { return d.count() == 1; }));
    ASSERT_TRUE(run.pipeline.configure(nearer, sampleCalibration()).isOk());
    run.engine.refresh();
    ASSERT_TRUE(waitFor([&] { return d.count() == 3; }));
    run.finish();
    ASSERT_EQ(shown.size(), 3u) << "the frame, the change at once, the change with its history";
    EXPECT_EQ(shown[0], (std::pair<std::int64_t, std::string>{6, before[6]}));
    EXPECT_EQ(shown[2], (std::pair<std::int64_t, std::string>{6, after[6]}));
    EXPECT_TRUE(d.errors.empty());
}

TEST(Engine, PlayingToTheEndPausesOrLoops) {
    pipeline::Pipeline p;
    ASSERT_TRUE(p.configure({}, sampleCalibration()).isOk());
    capture::MemorySource source(renderedFrames(4), 10.0);
    const capture::SensorTracks none;
    Delivered d;
    pipeline::Engine engine(p, source, none, collect(d), interactiveOptions(d));
    engine.setSpeed(0);  // as fast as processing allows
    std::jthread thread([&] { EXPECT_TRUE(engine.run().isOk()); });
    const StopOnExit stopOnExit{engine};
    ASSERT_TRUE(waitFor([&] { return d.ends == 1; }));
    EXPECT_FALSE(engine.playing());
    // The end is read while the last frames are still in flight (slow under the sanitizers): wait for them.
    ASSERT_TRUE(waitFor([&] { return d.count() >= 4; }));
    settle(d);
    ASSERT_EQ(d.count(), 4u);
    for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(d.frames[i].first, static_cast<std::int64_t>(i));
    // Looping: it plays on from frame 0.
    engine.setLoop(true);
    engine.seek(2);
    engine.setPlaying(true);
    ASSERT_TRUE(waitFor([&] { return d.count() >= 9; }));
    engine.stop();
    thread.join();
    std::lock_guard lock(d.mutex);
    EXPECT_EQ(d.frames[4].first, 2);
    EXPECT_EQ(d.frames[5].first, 3);
    EXPECT_EQ(d.frames[6].first, 0);
    EXPECT_EQ(d.ends, 1);
}

// Issue 17: a single image pair was processed again and again (22 frames/s and 135 % CPU for one frame).
TEST(Engine, AOneFrameSourceIsProcessedOnceEvenWhenLooping) {
    pipeline::Pipeline p;
    ASSERT_TRUE(p.configure({}, sampleCalibration()).isOk());
    capture::MemorySource source(renderedFrames(1), 10.0);
    const capture::SensorTracks none;
    Delivered d;
    pipeline::Engine engine(p, source, none, collect(d), interactiveOptions(d));
    engine.setLoop(true);
    engine.setSpeed(0);
    std::jthread thread([&] { EXPECT_TRUE(engine.run().isOk()); });
    const StopOnExit stopOnExit{engine};
    ASSERT_TRUE(waitFor([&] { return d.ends == 1; }));
    ASSERT_TRUE(waitFor([&] { return d.count() >= 1; }));  // the end is read while the frame is in flight
    settle(d);
    EXPECT_EQ(d.count(), 1u);
    EXPECT_FALSE(engine.playing());
    engine.stop();
}

TEST(Engine, AThrowingReadIsAnErrorOfThatFrameNotATermination) {
    const auto frames = renderedFrames(6);
    for (const bool pipelined : {false, true}) {
        pipeline::Pipeline p;
        ASSERT_TRUE(p.configure({}, sampleCalibration()).isOk());
        ThrowingSource source(frames, 3);
        const capture::SensorTracks none;
        std::vector<std::int64_t> delivered;
        pipeline::Engine engine(p, source, none, [&](pipeline::FrameResult&& r) { delivered.push_back(r.index); }, {-1, pipelined});
        const Status s = engine.run();
        ASSERT_FALSE(s.isOk());
        EXPECT_NE(s.message().find("decoder exploded"), std::string::npos) << s.message();
        EXPECT_EQ(delivered, (std::vector<std::int64_t>{0, 1, 2})) << (pipelined ? "pipelined" : "serial");
    }
}

TEST(Engine, AThrowingSinkEndsABatchRunWithItsMessage) {
    pipeline::Pipeline p;
    ASSERT_TRUE(p.configure({}, sampleCalibration()).isOk());
    capture::MemorySource source(renderedFrames(6), 10.0);
    const capture::SensorTracks none;
    int calls = 0;
    pipeline::Engine engine(p, source, none, [&](pipeline::FrameResult&& r) {
        ++calls;
        if (r.index == 2) throw std::runtime_error("disk full");
    }, {});
    const Status s = engine.run();
    ASSERT_FALSE(s.isOk());
    EXPECT_NE(s.message().find("frame 2"), std::string::npos) << s.message();
    EXPECT_NE(s.message().find("disk full"), std::string::npos) << s.message();
    EXPECT_EQ(calls, 3);
    EXPECT_EQ(engine.framesDone(), 2u);
}

TEST(Engine, AnInteractiveRunReportsAFailedFrameAndGoesOn) {
    pipeline::Pipeline p;
    ASSERT_TRUE(p.configure({}, sampleCalibration()).isOk());
    ThrowingSource source(renderedFrames(6), 2);
    const capture::SensorTracks none;
    Delivered d;
    pipeline::Engine engine(p, source, none, collect(d), interactiveOptions(d));
    engine.setSpeed(0);
    std::jthread thread([&] { EXPECT_TRUE(engine.run().isOk()); });
    const StopOnExit stopOnExit{engine};
    ASSERT_TRUE(waitFor([&] { return d.ends == 1; }));
    ASSERT_TRUE(waitFor([&] { return d.count() >= 5; }));  // the end is read while the last frames are in flight
    settle(d);
    engine.stop();
    thread.join();
    ASSERT_EQ(d.errors.size(), 1u);
    EXPECT_NE(d.errors[0].find("decoder exploded"), std::string::npos) << d.errors[0];
    std::vector<std::int64_t> indices;
    for (const auto& f : d.frames) indices.push_back(f.first);
    EXPECT_EQ(indices, (std::vector<std::int64_t>{0, 1, 3, 4, 5}));
}

TEST(Runner, ANewSourceStartsInTheGivenPlaybackState) {
    pipeline::OpenedSource opened;
    opened.source = std::make_unique<capture::MemorySource>(renderedFrames(3), 10.0);
    opened.calibration = sampleCalibration();
    std::atomic<int> told{0};
    pipeline::Runner runner(std::move(opened), {}, [&] { ++told; }, {false, true, 1.0});
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    EXPECT_EQ(runner.takeLatest(), nullptr) << "opened paused: nothing processed";
    EXPECT_FALSE(runner.playing());
    runner.step();
    ASSERT_TRUE(waitFor([&] { return told > 0; }));
    ASSERT_TRUE(waitFor([&] { return runner.framesDone() == 1; }));
    const auto r = runner.takeLatest();
    ASSERT_NE(r, nullptr);
    EXPECT_EQ(r->index, 0);
}

// fly on a recorded clip with no flight controller: the clip's tracks stand in, input by input, for what the link
// has not given (before, fly replayed a recording with no range readings at all: no culling, unlike run and the desk).
TEST(SensorInputs, LiveInputsWinAndARecordingFillsWhatIsMissing) {
    const std::string dir = ::testing::TempDir() + "/live_or_recorded";
    std::filesystem::create_directories(dir);
    std::ofstream(dir + "/telemetry.csv") << "time_s,speed_mps\n0.0,3.0\n";
    std::ofstream(dir + "/range.csv") << "time_s,sensor_id,distance_m\n0.0,tof,6.5\n";
    auto tracks = capture::SensorTracks::load(dir + "/telemetry.csv", dir + "/range.csv");
    ASSERT_TRUE(tracks) << tracks.error();

    const pipeline::SensorInputs none = pipeline::liveOrRecorded({}, *tracks, 0.5);
    EXPECT_TRUE(none.hasSpeed);
    EXPECT_EQ(none.speedMps, 3.0);
    ASSERT_EQ(none.ranges.size(), 1u);
    EXPECT_EQ(none.ranges[0].distanceM, 6.5);

    pipeline::SensorInputs live;
    live.hasSpeed = true;
    live.speedMps = 1.0;
    const pipeline::SensorInputs speedOnly = pipeline::liveOrRecorded(live, *tracks, 0.5);
    EXPECT_EQ(speedOnly.speedMps, 1.0);
    ASSERT_EQ(speedOnly.ranges.size(), 1u);  // the recording's range: the link gave none
    live.ranges.push_back({"ultrasonic", 2.0, 0.0});
    const pipeline::SensorInputs both = pipeline::liveOrRecorded(live, *tracks, 0.5);
    ASSERT_EQ(both.ranges.size(), 1u);
    EXPECT_EQ(both.ranges[0].distanceM, 2.0);

    const pipeline::SensorInputs noTracks = pipeline::liveOrRecorded({}, capture::SensorTracks{}, 0.5);
    EXPECT_FALSE(noTracks.hasSpeed);
    EXPECT_TRUE(noTracks.ranges.empty());
}

// Reconfiguration by difference: a filter key takes a new snapshot and nothing else; a matcher key rebuilds the
// matchers on the same band threads; stereo.threads makes new threads; a calibration change redoes everything.
TEST(Pipeline, ConfigureRebuildsOnlyWhatTheChangedSectionsNeed) {
    pipeline::Pipeline p;
    config::PipelineConfig cfg;
    ASSERT_TRUE(p.configure(cfg, sampleCalibration()).isOk());
    const auto first = p.snapshot();
    EXPECT_TRUE(p.lastRebuilt().rectifier && p.lastRebuilt().matchers && p.lastRebuilt().threads);

    cfg.guided.epsilon *= 2;  // a Live filter key
    cfg.threshold.manualSpeedMps += 1;
    ASSERT_TRUE(p.configure(cfg, sampleCalibration()).isOk());
    auto r = p.lastRebuilt();
    EXPECT_FALSE(r.rectifier || r.matchers || r.threads);
    EXPECT_EQ(p.snapshot()->matcher, first->matcher) << "the same matcher object";
    EXPECT_EQ(p.snapshot()->generation, first->generation + 1);
    EXPECT_EQ(p.config().guided.epsilon, cfg.guided.epsilon);

    cfg.census.window = 7;  // a matcher key
    ASSERT_TRUE(p.configure(cfg, sampleCalibration()).isOk());
    r = p.lastRebuilt();
    EXPECT_TRUE(r.matchers);
    EXPECT_FALSE(r.rectifier || r.threads);
    EXPECT_NE(p.snapshot()->matcher, first->matcher);

    cfg.stereo.threads = 3;
    ASSERT_TRUE(p.configure(cfg, sampleCalibration()).isOk());
    EXPECT_TRUE(p.lastRebuilt().threads);

    cfg.rectify.alpha = 0.5;
    ASSERT_TRUE(p.configure(cfg, sampleCalibration()).isOk());
    EXPECT_TRUE(p.lastRebuilt().rectifier && p.lastRebuilt().matchers);
    EXPECT_FALSE(p.lastRebuilt().threads);

    // A refused change rebuilds nothing and keeps what ran.
    const auto before = p.snapshot();
    config::PipelineConfig bad = cfg;
    bad.stereo.numDisparities = 4096;
    EXPECT_FALSE(p.configure(bad, sampleCalibration()).isOk());
    EXPECT_EQ(p.snapshot(), before);

    // Frames keep coming out identical to a pipeline configured from scratch with the final config.
    pipeline::Pipeline fresh;
    ASSERT_TRUE(fresh.configure(cfg, sampleCalibration()).isOk());
    const auto frames = renderedFrames(1);
    auto a = p.process(frames[0]), b = fresh.process(frames[0]);
    ASSERT_TRUE(a && b);
    EXPECT_EQ(cv::norm(a->disparity.toFloat(), b->disparity.toFloat(), cv::NORM_INF), 0.0);
}

// Before, configure() read the generation without a lock: two callers at once could both get old + 1.
TEST(Pipeline, ConcurrentConfiguresGetOneGenerationEach) {
    pipeline::Pipeline p;
    ASSERT_TRUE(p.configure({}, sampleCalibration()).isOk());
    constexpr int kThreads = 4, kEach = 25;
    {
        std::vector<std::jthread> callers;
        for (int t = 0; t < kThreads; ++t)
            callers.emplace_back([&, t] {
                for (int i = 0; i < kEach; ++i) {
                    config::PipelineConfig c;
                    c.guided.epsilon = 1.0 + t;
                    if (i % 5 == 0) c.census.window = 7;  // now and then a rebuild too
                    EXPECT_TRUE(p.configure(c, sampleCalibration()).isOk());
                }
            });
    }
    EXPECT_EQ(p.generation(), 1u + kThreads * kEach);
}
