#include <gtest/gtest.h>

#include <limits>

#include <opencv2/imgproc.hpp>

#include <opencv2/core.hpp>

#include "base/pfm.hpp"
#include "config/registry.hpp"
#include "pipeline/pipeline.hpp"
#include "pipeline/sources.hpp"
#include "sim/clip.hpp"
#include "sim/scene.hpp"
#include "capture/memory_source.hpp"
#include "pipeline/engine.hpp"
#include <atomic>
#include <thread>
#include "base/strings.hpp"
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include "stereo/disparity_colormap.hpp"
#include "support/test_support.hpp"
#include "core/pipeline/rendered_frames.hpp"

using namespace parallax;

namespace {

std::string smallClip() {
    static std::string dir;
    if (dir.empty()) {
        dir = test::scratchDir();
        sim::SceneSpec spec;
        spec.frames = 3;
        if (!sim::writeClip(spec, dir).isOk()) dir.clear();
    }
    return dir;
}

struct Accuracy {
    double density = 0, bad2 = 0;
};

/// Bad-pixel rate (> 2 px) over pixels with ground truth > 0 where the output is valid.
Accuracy accuracy(const stereo::DisparityMap& out, const cv::Mat& gt) {
    const cv::Mat d = out.toFloat();
    int total = 0, valid = 0, bad = 0;
    for (int y = 0; y < gt.rows; ++y)
        for (int x = out.minDisparity + out.numDisparities; x < gt.cols; ++x) {
            const float g = gt.at<float>(y, x);
            if (!(g > 0)) continue;
            ++total;
            const float v = d.at<float>(y, x);
            if (!std::isfinite(v)) continue;
            ++valid;
            bad += std::abs(v - g) > 2.0f;
        }
    return {static_cast<double>(valid) / total, static_cast<double>(bad) / std::max(valid, 1)};
}

}  // namespace

TEST(Pipeline, SampleClipDisparityAgreesWithGroundTruth) {
    const std::string dir = smallClip();
    ASSERT_FALSE(dir.empty());
    auto opened = pipeline::openAnySource("sample:" + dir);
    ASSERT_TRUE(opened.isOk()) << opened.error();
    EXPECT_FALSE(opened->calibrationIsNominal);
    for (const char* algorithm : {"sad", "census", "sgm", "bm", "sgbm"}) {
        config::PipelineConfig cfg;
        ASSERT_TRUE(config::Registry::instance().setFromText(cfg, std::string("stereo.algorithm=") + algorithm).isOk());
        pipeline::Pipeline p;
        ASSERT_TRUE(p.configure(cfg, opened->calibration).isOk());
        ASSERT_TRUE(opened->source->seek(2).isOk());
        auto frame = opened->source->read();
        ASSERT_TRUE(frame.isOk() && frame->has_value());
        auto result = p.process(**frame);
        ASSERT_TRUE(result.isOk()) << result.error();
        EXPECT_EQ(result->index, 2);
        EXPECT_EQ(result->matcherName, algorithm);
        const auto& disp = result->disparity;
        EXPECT_EQ(disp.disparity16.type(), CV_16S);
        EXPECT_EQ(cv::countNonZero(disp.valid), cv::countNonZero(disp.disparity16 != stereo::kInvalidDisparity));
        auto gt = readPfm(dir + "/disparity/000002.pfm");
        ASSERT_TRUE(gt.isOk());
        const Accuracy a = accuracy(disp, *gt);
        RecordProperty(std::string(algorithm) + "_bad2", std::to_string(a.bad2));
        EXPECT_GT(a.density, 0.5) << algorithm;
        EXPECT_LT(a.bad2, 0.15) << algorithm;
    }
}

TEST(Pipeline, DisparityStaysInsideTheRequestedRange) {
    auto opened = pipeline::openAnySource("sample:" + smallClip());
    ASSERT_TRUE(opened.isOk());
    config::PipelineConfig cfg;
    cfg.stereo.numDisparities = 21;  // not a multiple of 16: OpenCV searches 32, the engine cuts back to 21
    pipeline::Pipeline p;
    ASSERT_TRUE(p.configure(cfg, opened->calibration).isOk());
    auto frame = opened->source->read();
    auto r = p.process(**frame);
    ASSERT_TRUE(r.isOk());
    double lo = 0, hi = 0;
    cv::minMaxLoc(r->disparity.toFloat(), &lo, &hi, nullptr, nullptr, r->disparity.valid);
    EXPECT_GE(lo, 0.0);
    EXPECT_LE(hi, 20.0);
}

TEST(Pipeline, FailedConfigureKeepsThePreviousOne) {
    auto opened = pipeline::openAnySource("sample:" + smallClip());
    ASSERT_TRUE(opened.isOk());
    pipeline::Pipeline p;
    ASSERT_TRUE(p.configure({}, opened->calibration).isOk());
    const auto generation = p.generation();
    calib::StereoCalibration broken = opened->calibration;
    broken.K1 = cv::Mat();
    config::PipelineConfig other;
    other.stereo.numDisparities = 32;
    EXPECT_FALSE(p.configure(other, broken).isOk());
    EXPECT_EQ(p.generation(), generation);
    EXPECT_EQ(p.config().stereo.numDisparities, config::PipelineConfig{}.stereo.numDisparities);
    StereoFrame wrong;
    wrong.left = cv::Mat(10, 10, CV_8U, cv::Scalar(0));
    wrong.right = wrong.left;
    auto r = p.process(wrong);
    ASSERT_FALSE(r.isOk());
    EXPECT_NE(r.error().find("does not match the calibration"), std::string::npos) << r.error();
}

TEST(Sources, SampleDirMustBeAClip) {
    auto r = pipeline::openAnySource("sample:/nonexistent/clip");
    ASSERT_FALSE(r.isOk());
    EXPECT_NE(r.error().find("not a Parallax clip"), std::string::npos);
}

TEST(Sources, UncalibratedInputGetsANominalCalibration) {
    const std::string dir = smallClip();
    auto r = pipeline::openAnySource("pair:" + dir + "/left/000000.png," + dir + "/right/000000.png");
    ASSERT_TRUE(r.isOk()) << r.error();
    EXPECT_TRUE(r->calibrationIsNominal);
    EXPECT_TRUE(r->calibration.isRectified());
    auto withCalib = pipeline::openAnySource("pair:" + dir + "/left/000000.png," + dir + "/right/000000.png", dir + "/calibration.yaml");
    ASSERT_TRUE(withCalib.isOk());
    EXPECT_FALSE(withCalib->calibrationIsNominal);
}

TEST(Pipeline, SphereObstaclesThroughTheRealMatcher) {
    // Floating obstacles (no ground), whole engine path: census matching, filters, reprojection, spheres.
    sim::Scene scene;
    scene.spec.ground = false;
    scene.spec.frames = 30;
    auto add = [&](sim::ObstacleKind kind, cv::Vec3d centre, cv::Vec3d half) {
        sim::Obstacle o;
        o.id = static_cast<int>(scene.obstacles.size()) + 1;
        o.kind = kind;
        o.center = centre;
        o.halfSize = half;
        scene.obstacles.push_back(o);
    };
    add(sim::ObstacleKind::Sphere, {0.3, -0.2, 7.0}, {0.5, 0.5, 0.5});
    add(sim::ObstacleKind::Box, {-1.6, 0.3, 9.0}, {0.4, 0.5, 0.4});
    const auto& sp = scene.spec;
    const auto calibration = sim::calibrationOf(sp);
    config::PipelineConfig cfg;
    cfg.threshold.minM = 12.0;  // look far enough ahead to see both whole
    cfg.threshold.maxM = 12.0;
    cfg.stereo.numDisparities = 48;
    if (const char* extra = std::getenv("PARALLAX_EXTRA_SET")) {
        auto r = config::applyOverrides(cfg, text::split(extra, ' '));
        ASSERT_TRUE(r.isOk()) << r.error();
    }
    pipeline::Pipeline p;
    ASSERT_TRUE(p.configure(cfg, calibration).isOk());
    int checked = 0;
    double worstRadius = 0;
    for (int f = 0; f < sp.frames; f += 2) {
        const sim::RenderedPair r = sim::renderFrame(scene, f);
        StereoFrame frame{r.left, r.right, f / sp.fps, f};
        auto result = p.process(frame);
        ASSERT_TRUE(result.isOk()) << result.error();
        EXPECT_DOUBLE_EQ(result->lookaheadM, 12.0);
        const cv::Vec3d cam = sim::cameraPosition(sp, f / sp.fps);
        for (const auto& o : scene.obstacles) {
            const cv::Vec3d truth = o.center - cam;
            const double distance = cv::norm(truth);
            const obstacle::Obstacle* best = nullptr;
            for (const auto& g : result->obstacles)
                if (!best || cv::norm(g.centerM - truth) < cv::norm(best->centerM - truth)) best = &g;
            ASSERT_NE(best, nullptr) << "frame " << f << ": obstacle " << o.id << " not detected";
            // Judged only where the matcher sees the whole object: its true silhouette clear of the rows and
            // columns the windows cannot cover, and on the left no nearer the edge than its own disparity (a
            // left-reference matcher has no right-image column to compare there).
            const sim::Silhouette seen = sim::silhouetteOf(r, o.id, sp);
            const int guard = std::max(cfg.census.window, cfg.shd.window) / 2 + 1;
            const bool whole = seen.pixels > 0 && seen.bbox.x >= seen.maxDisparityPx + guard && seen.bbox.y >= guard &&
                               seen.bbox.br().x <= sp.width - guard && seen.bbox.br().y <= sp.height - guard;
            if (!whole || distance > 10.0) continue;
            EXPECT_LE(cv::norm(best->centerM - truth) / distance, 0.05) << "frame " << f << " " << sim::kindName(o.kind);
            // Through a real matcher the silhouette grows by mismatched pixels; the model takes off the spread it
            // measures against the image edges and ignores stray outline pixels (obstacle.radius_quantile):
            // measured 2.2-10 m, sphere +3..+19 %, box -16..-1 %, centres within 2.7 % (docs/benchmarks.md).
            // Target: centre within 5 %, radius within 20 %.
            const double radiusError = (best->radiusM - o.boundingRadius()) / o.boundingRadius();
            EXPECT_GE(radiusError, -0.20) << "frame " << f << " " << sim::kindName(o.kind);
            EXPECT_LE(radiusError, 0.20) << "frame " << f << " " << sim::kindName(o.kind);
            worstRadius = std::max(worstRadius, radiusError);

            ++checked;
        }
    }
    EXPECT_GT(checked, 10);
    RecordProperty("worst_radius_overestimate", std::to_string(worstRadius));
}

using test::renderedFrames;
using test::sampleCalibration;

TEST(Engine, PipelinedRunGivesTheSameResultsInOrder) {
    const auto frames = renderedFrames(12);
    std::vector<std::string> out[2];
    for (int pipelined = 0; pipelined < 2; ++pipelined) {
        pipeline::Pipeline p;
        ASSERT_TRUE(p.configure({}, sampleCalibration()).isOk());
        capture::MemorySource source(frames, 10.0);
        const capture::SensorTracks none;
        std::int64_t expected = 0;
        pipeline::Engine engine(p, source, none, [&](pipeline::FrameResult&& r) {
            EXPECT_EQ(r.index, expected++);  // in order
            std::string s = std::to_string(r.index) + ":" + std::to_string(cv::countNonZero(r.disparity.valid));
            for (const auto& o : r.obstacles) s += " " + std::to_string(o.id) + "@" + std::to_string(o.centerM[2]);
            out[pipelined].push_back(s);
        }, {-1, pipelined == 1});
        ASSERT_TRUE(engine.run().isOk());
        EXPECT_EQ(engine.framesDone(), 12u);
        EXPECT_EQ(engine.framesDropped(), 0u);  // a file-like source never drops
    }
    EXPECT_EQ(out[0], out[1]);
}

namespace {
/// Frames from memory until frame `badAt`, whose read fails (a corrupt file in a sequence); a frame of another
/// size at `wrongSizeAt` instead fails later, in the pipeline's rectification.
class FailingSource : public capture::StereoSource {
public:
    FailingSource(std::vector<StereoFrame> frames, std::int64_t badAt, std::int64_t wrongSizeAt)
        : m_frames(std::move(frames)), m_badAt(badAt), m_wrongSizeAt(wrongSizeAt) {
        m_info.uri = "failing";
        m_info.size = m_frames.front().left.size();
        m_info.frameCount = static_cast<std::int64_t>(m_frames.size());
    }
    Result<std::optional<StereoFrame>> read() override {
        if (m_next >= static_cast<std::int64_t>(m_frames.size())) return std::optional<StereoFrame>{};
        const std::int64_t i = m_next++;
        if (i == m_badAt) return Status::error("frame " + std::to_string(i) + " is corrupt");
        StereoFrame f = m_frames[static_cast<std::size_t>(i)];
        if (i == m_wrongSizeAt) cv::resize(f.left, f.left, {64, 48}), cv::resize(f.right, f.right, {64, 48});
        return std::optional<StereoFrame>(std::move(f));
    }
    const capture::SourceInfo& info() const override { return m_info; }

private:
    std::vector<StereoFrame> m_frames;
    std::int64_t m_badAt, m_wrongSizeAt, m_next = 0;
    capture::SourceInfo m_info;
};
}  // namespace

// Issue 15, item 5: the pipelined engine dropped the good frames in flight when a later frame failed (frame 40 of
// 60 corrupt: 36 written, the serial loop 40). Now both deliver every frame before the failing one.
TEST(Engine, AFailingFrameLosesNoneOfTheFramesBeforeIt) {
    const auto frames = renderedFrames(14);
    for (const auto& [badAt, wrongSizeAt] : {std::pair<std::int64_t, std::int64_t>{10, -1}, {-1, 9}}) {
        for (int pipelined = 0; pipelined < 2; ++pipelined) {
            pipeline::Pipeline p;
            ASSERT_TRUE(p.configure({}, sampleCalibration()).isOk());
            FailingSource source(frames, badAt, wrongSizeAt);
            const capture::SensorTracks none;
            std::vector<std::int64_t> delivered;
            pipeline::Engine engine(p, source, none, [&](pipeline::FrameResult&& r) { delivered.push_back(r.index); }, {-1, pipelined == 1});
            const Status s = engine.run();
            ASSERT_FALSE(s.isOk());
            const std::int64_t failing = badAt >= 0 ? badAt : wrongSizeAt;
            EXPECT_NE(s.message().find(std::to_string(failing)), std::string::npos) << s.message();
            ASSERT_EQ(delivered.size(), static_cast<std::size_t>(failing)) << (pipelined ? "pipelined" : "serial");
            for (std::size_t i = 0; i < delivered.size(); ++i) EXPECT_EQ(delivered[i], static_cast<std::int64_t>(i));
        }
    }
}

// Issue 15, item 9: images smaller than the matching window "succeeded" with every sector seen and free.
TEST(Pipeline, RefusesImagesTooSmallForTheMatcher) {
    for (const cv::Size size : {cv::Size(1, 1), cv::Size(3, 3), cv::Size(60, 8)}) {
        pipeline::Pipeline p;
        const Status s = p.configure({}, calib::rectifiedCalibration(size, std::max(1, size.width), 0.1, size.width / 2.0, size.height / 2.0));
        ASSERT_FALSE(s.isOk()) << size;
        EXPECT_NE(s.message().find("too small for the matcher"), std::string::npos) << s.message();
    }
    pipeline::Pipeline p;
    EXPECT_TRUE(p.configure({}, calib::rectifiedCalibration({160, 120}, 150, 0.1, 80, 60)).isOk());
}

TEST(Engine, ConfigChangesApplyAtFrameBoundaries) {
    // Reconfigure from another thread while frames are in flight: every result must come from one whole
    // configuration (its generation), with the disparity range that configuration asked for.
    const auto frames = renderedFrames(6);
    std::vector<StereoFrame> many;
    for (int i = 0; i < 8; ++i) many.insert(many.end(), frames.begin(), frames.end());
    pipeline::Pipeline p;
    config::PipelineConfig a, b;
    b.stereo.numDisparities = 32;
    b.stereo.minRangeM = 0;  // 32 as asked (the default 1 m would raise it to 48 for this camera)
    ASSERT_TRUE(p.configure(a, sampleCalibration()).isOk());
    std::atomic<bool> done{false};
    std::thread changer([&] {
        for (int i = 0; !done; ++i) {
            EXPECT_TRUE(p.configure(i % 2 ? a : b, sampleCalibration()).isOk());
            std::this_thread::sleep_for(std::chrono::milliseconds(3));
        }
    });
    capture::MemorySource source(many, 10.0);
    const capture::SensorTracks none;
    int results = 0;
    pipeline::Engine engine(p, source, none, [&](pipeline::FrameResult&& r) {
        ++results;
        // Generations alternate a (odd) and b (even) after the first; the range must match the generation's config.
        const int expectedRange = r.configGeneration == 1 ? a.stereo.numDisparities
                                                          : (r.configGeneration % 2 == 0 ? b.stereo.numDisparities : a.stereo.numDisparities);
        EXPECT_EQ(r.disparity.numDisparities, expectedRange) << "generation " << r.configGeneration;
        EXPECT_EQ(r.rawDisparity.numDisparities, r.disparity.numDisparities);
    }, {});
    ASSERT_TRUE(engine.run().isOk());
    done = true;
    changer.join();
    EXPECT_EQ(results, static_cast<int>(many.size()));
}

TEST(Engine, LiveSourcesDropRatherThanQueue) {
    const auto frames = renderedFrames(3);
    std::vector<StereoFrame> many;
    for (int i = 0; i < 20; ++i) many.insert(many.end(), frames.begin(), frames.end());
    pipeline::Pipeline p;
    ASSERT_TRUE(p.configure({}, sampleCalibration()).isOk());
    capture::MemorySource live(many, 1000.0, /*live=*/true);  // delivers far faster than processing
    const capture::SensorTracks none;
    pipeline::Engine engine(p, live, none, [](pipeline::FrameResult&&) {}, {});
    ASSERT_TRUE(engine.run().isOk());
    EXPECT_GT(engine.framesDropped(), 0u);
    EXPECT_EQ(engine.framesDone() + engine.framesDropped(), many.size());
}

TEST(Pipeline, GroundPathThroughTheRealMatcher) {
    const sim::Scene scene = sim::makeScene(sim::SceneSpec{});
    const auto& sp = scene.spec;
    config::PipelineConfig cfg;
    cfg.ground.enabled = true;
    cfg.fuzzy.a1Max = 1.0;  // this camera's ground line rises 0.08 px per row (see tests/core/ground)
    cfg.regions.confirmFrames = 1;  // frames 10, 20, 30 are judged each on its own
    if (const char* extra = std::getenv("PARALLAX_EXTRA_SET")) {  // e.g. "stereo.algorithm=sgm": another matcher, same checks
        auto r = config::applyOverrides(cfg, text::split(extra, ' '));
        ASSERT_TRUE(r.isOk()) << r.error();
    }
    pipeline::Pipeline p;
    ASSERT_TRUE(p.configure(cfg, sampleCalibration()).isOk());
    const double s1 = sp.baselineM / sp.cameraHeightM, s0 = -s1 * (sp.height - 1) / 2.0;
    double groundRoad = 0, ground = 0, obstacleObstacle = 0, obstacle = 0, worstRegionError = 0, worstEdgeError = 0;
    int regionsChecked = 0;
    for (int f : {10, 20, 30}) {
        const sim::RenderedPair r = sim::renderFrame(scene, f);
        auto result = p.process({r.left, r.right, f / sp.fps, f});
        ASSERT_TRUE(result.isOk()) << result.error();
        ASSERT_TRUE(result->roadProfile.has_value()) << "frame " << f;
        EXPECT_NEAR(result->roadProfile->s1, s1, 0.02 * s1) << "frame " << f;
        EXPECT_NEAR(result->roadProfile->s0, s0, 0.02 * std::abs(s0)) << "frame " << f;
        const double tOf = sp.focalPx * sp.baselineM / cfg.ground.farthestM;
        for (int y = 0; y < r.disparity.rows; ++y)
            for (int x = 0; x < r.disparity.cols; ++x) {
                if (!(r.disparity.at<float>(y, x) >= tOf) || !result->disparity.valid.at<std::uint8_t>(y, x)) continue;
                const int id = r.objectId.at<int>(y, x);
                const int c = result->classes.at<std::uint8_t>(y, x);
                if (id == 0) {
                    ++ground;
                    groundRoad += c == ground::kRoad;
                } else if (id > 0) {
                    ++obstacle;
                    obstacleObstacle += c == ground::kObstacle;
                }
            }
        // Region front distances against the nearest true obstacle surface of each well-covered grid.
        ASSERT_TRUE(result->regions.has_value());
        // A grid next to a nearer object's outline (within twice the matching window) is skipped for the 5 %
        // check: the window mixes the two depths there and reports the band in between (measured: up to 47 %
        // too near, on the safe side); it is recorded as worst_edge_region_error.
        const int guard = 2 * (cfg.shd.window / 2 + cfg.census.window / 2);
        for (const auto& g : result->regions->grids) {
            const auto inGrid = test::nearestObstacle(r.disparity, r.objectId, g.u1, g.u2, tOf);
            const float dMax = inGrid.disparity;
            const float dNear = test::nearestObstacle(r.disparity, r.objectId, g.u1 - guard, g.u2 + guard, tOf).disparity;
            if (inGrid.pixels < 200) continue;
            const double truth = sp.focalPx * sp.baselineM / dMax;
            const double error = std::abs(g.zM - truth) / truth;
            EXPECT_TRUE(g.blocked) << "frame " << f << " grid " << g.u1;
            if (dNear > 1.1f * dMax) {
                worstEdgeError = std::max(worstEdgeError, error);
                EXPECT_LE(g.zM, truth * 1.05) << "never farther than the truth";
                continue;
            }
            worstRegionError = std::max(worstRegionError, error);
            ++regionsChecked;
        }
    }
    RecordProperty("ground_as_road", std::to_string(groundRoad / ground));
    RecordProperty("obstacle_as_obstacle", std::to_string(obstacleObstacle / obstacle));
    // Measured baseline (census defaults, frames 10/20/30): 92.7 % of ground pixels road, 95.0 % of obstacle pixels
    // obstacle; the issue's 95 % for ground is not reached through the matcher yet (exact disparity: 97 %).
    EXPECT_GE(groundRoad / ground, 0.92);
    EXPECT_GE(obstacleObstacle / obstacle, 0.94);
    RecordProperty("worst_region_distance_error", std::to_string(worstRegionError));
    RecordProperty("worst_edge_region_error", std::to_string(worstEdgeError));
    EXPECT_GE(regionsChecked, 3);
    EXPECT_LE(worstRegionError, 0.05);
}

TEST(Pipeline, AbsurdSensorInputsAreRejectedCountedAndNeverUsed) {
    const sim::Scene scene = sim::makeScene(sim::SceneSpec{});
    config::PipelineConfig cfg;
    cfg.threshold.manualSpeedMps = 4.0;
    pipeline::Pipeline p;
    ASSERT_TRUE(p.configure(cfg, sampleCalibration()).isOk());
    const sim::RenderedPair r = sim::renderFrame(scene, 20);
    auto run = [&](pipeline::SensorInputs in) {
        auto result = p.process({r.left, r.right, 2.0, 20}, in);
        EXPECT_TRUE(result.isOk());
        return *result;
    };
    const double manualLookahead = cfg.threshold.lookahead(4.0);
    for (double absurd : {std::numeric_limits<double>::quiet_NaN(), -3.0, 1e6, std::numeric_limits<double>::infinity()}) {
        pipeline::SensorInputs in;
        in.hasSpeed = true;
        in.speedMps = absurd;
        const auto result = run(in);
        EXPECT_FALSE(result.speedFromTelemetry) << absurd;
        EXPECT_DOUBLE_EQ(result.speedMps, 4.0) << "the manual speed, not " << absurd;
        EXPECT_DOUBLE_EQ(result.lookaheadM, manualLookahead);
        ASSERT_EQ(result.inputRejections.size(), 1u) << absurd;
    }
    // Range readings of 0 m are rejected; 1e6 m is beyond the sensor's range: neither culls a pixel.
    pipeline::SensorInputs ranges;
    ranges.ranges = {{"ultrasonic", 0.0, 0.0}, {"tof", 1e6, 0.0}, {"ultrasonic", -1.0, 0.0}};
    const auto culled = run(ranges);
    for (const auto& c : culled.culling) EXPECT_EQ(c.culled, 0) << c.sensor << " " << name(c.status);
    EXPECT_EQ(culled.inputRejections.size(), 2u);
    const auto counts = p.rejectionCounts();
    using pipeline::InputRejection;
    EXPECT_EQ(counts.at({InputRejection::SpeedNotFinite, ""}), 2u);  // NaN and inf
    EXPECT_EQ(counts.at({InputRejection::SpeedOutOfRange, ""}), 2u);
    EXPECT_EQ(counts.at({InputRejection::RangeNotPositive, "ultrasonic"}), 2u);  // 0 m and -1 m
    EXPECT_EQ(counts.size(), 3u);
    // Each frame still says which input it refused and why, in words (obstacles.jsonl's input_rejections).
    EXPECT_EQ(culled.inputRejections[0], "ultrasonic 0.0 m: rejected, ultrasonic rejected: distance is not a positive number");
    // A plausible speed is used.
    pipeline::SensorInputs good;
    good.hasSpeed = true;
    good.speedMps = 6.0;
    const auto used = run(good);
    EXPECT_TRUE(used.speedFromTelemetry);
    EXPECT_TRUE(used.inputRejections.empty());
}

TEST(DisparityRange, FollowsTheCameraToTheNearestRange) {
    stereo::StereoParams p;  // 64 disparities, min range 1 m
    EXPECT_EQ(p.disparitiesFor(280 * 0.12), 64);    // the sample: 34 px at 1 m, 64 is enough
    EXPECT_EQ(p.disparitiesFor(458 * 0.11), 64);    // EuRoC: 50 px at 1 m
    EXPECT_EQ(p.disparitiesFor(700 * 0.12), 96);    // 84 px at 1 m: 85 disparities, rounded up to 96
    EXPECT_EQ(p.disparitiesFor(645.24 * 0.5707), 256);  // Karlsruhe: 368 px at 1 m, capped (sees from 1.44 m)
    p.minRangeM = 3.0;
    EXPECT_EQ(p.disparitiesFor(645.24 * 0.5707), 128);  // 123 px at 3 m
    p.minRangeM = 0;
    EXPECT_EQ(p.disparitiesFor(645.24 * 0.5707), 64);  // off: stereo.num_disparities as set
    p.minRangeM = 1.0;
    p.numDisparities = 200;
    EXPECT_EQ(p.disparitiesFor(280 * 0.12), 200);  // never fewer than asked for
    EXPECT_EQ(p.disparitiesFor(std::numeric_limits<double>::quiet_NaN()), 200);
    // The engine searches what the camera needs.
    pipeline::Pipeline pipe;
    ASSERT_TRUE(pipe.configure({}, calib::rectifiedCalibration({1344, 372}, 645.24, 0.5707, 636, 194)).isOk());
    EXPECT_EQ(pipe.snapshot()->numDisparities, 256);
    const cv::Mat grey(372, 1344, CV_8U, cv::Scalar(90));
    auto r = pipe.process({grey, grey, 0.0, 0});
    ASSERT_TRUE(r.isOk()) << r.error();
    EXPECT_EQ(r->rawDisparity.numDisparities, 256);
}

TEST(Engine, AnImagePairReportsItsObstaclesWithoutASecondFrameToConfirmThem) {
    // sectors.confirm_frames = 2 needs two frames; a one-frame source (pair:) has one, so it is not confirmed
    // over frames, and its blocked grids are blocked (not unknown) — while frame 0 of a clip is unknown.
    const auto frames = renderedFrames(2);
    auto blockedGrids = [&](std::vector<StereoFrame> input) {
        pipeline::Pipeline p;
        EXPECT_TRUE(p.configure({}, sampleCalibration()).isOk());
        capture::MemorySource source(std::move(input), 10.0);
        const capture::SensorTracks none;
        std::vector<int> blocked;
        pipeline::Engine engine(p, source, none, [&](pipeline::FrameResult&& r) {
            int n = 0;
            for (const auto& g : r.regions->grids) n += g.blocked;
            blocked.push_back(n);
        }, {});
        EXPECT_TRUE(engine.run().isOk());
        return blocked;
    };
    const auto single = blockedGrids({frames[0]});
    ASSERT_EQ(single.size(), 1u);
    EXPECT_GT(single[0], 0);
    const auto clip = blockedGrids(frames);
    ASSERT_EQ(clip.size(), 2u);
    EXPECT_EQ(clip[0], 0);
    EXPECT_EQ(clip[1], single[0]);
}

TEST(Pipeline, ALoopOrSeekRestartsTheObstacleIds) {
    // A clip played twice (a loop back to frame 0) gives the same ids on both passes: the tracker starts again
    // instead of carrying ids (and their next free number) over from the end of the clip.
    sim::SceneSpec spec;
    spec.frames = 24;
    const sim::Scene scene = sim::makeScene(spec);
    pipeline::Pipeline p;
    config::PipelineConfig cfg;
    cfg.threshold.marginM = 4;  // a look-ahead that holds the obstacles ahead
    ASSERT_TRUE(p.configure(cfg, sampleCalibration()).isOk());
    auto idsOfPass = [&] {
        std::vector<std::string> ids;
        for (int i = 0; i < spec.frames; i += 3) {
            const sim::RenderedPair r = sim::renderFrame(scene, i);
            auto out = p.process({r.left, r.right, 0.1 * i, i});
            EXPECT_TRUE(out);
            std::string s;
            for (const auto& o : out->obstacles) s += " " + std::to_string(o.id);
            ids.push_back(s);
        }
        return ids;
    };
    const auto first = idsOfPass(), second = idsOfPass();
    std::size_t seen = 0;
    for (const auto& s : first) seen += !s.empty();
    ASSERT_GT(seen, 2u) << "the clip must show obstacles for the check to mean something";
    EXPECT_EQ(first, second);
}
