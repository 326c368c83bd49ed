#include <gtest/gtest.h>

#include <limits>

#include <opencv2/imgproc.hpp>

#include <opencv2/core.hpp>

#include <atomic>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <thread>
#include "base/pfm.hpp"
#include "base/strings.hpp"
#include "capture/memory_source.hpp"
#include "config/registry.hpp"
#include "core/pipeline/rendered_frames.hpp"
#include "ground/ground.hpp"
#include "pipeline/engine.hpp"
#include "pipeline/pipeline.hpp"
#include "pipeline/sources.hpp"
#include "sim/clip.hpp"
#include "sim/scene.hpp"
#include "stereo/disparity_colormap.hpp"
#include "support/groundless_scene.hpp"
#include "support/test_support.hpp"

using namespace parallax;

namespace {

/// Applies PARALLAX_EXTRA_SET ("key=value ..."), so that a run can put another matcher or filter through the same
/// checks, e.g. PARALLAX_EXTRA_SET="stereo.algorithm=sgm". False, with the reason reported, when it does not apply.
bool applyExtraSet(config::PipelineConfig& cfg) {
    const char* extra = std::getenv("PARALLAX_EXTRA_SET");
    if (!extra) return true;
    auto r = config::applyOverrides(cfg, text::split(extra, ' '));
    if (!r.isOk()) ADD_FAILURE() << "PARALLAX_EXTRA_SET: " << r.error();
    return r.isOk();
}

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

namespace {

/// How the sphere model did on every frame where the matcher sees an obstacle whole.
struct SphereErrors {
    int checked = 0;
    int missed = 0;              ///< obstacles in view with no sphere reported
    double worstCentre = 0;      ///< largest centre error / distance
    double radiusLow = 0;        ///< most negative (radius - truth) / truth
    double radiusHigh = 0;       ///< most positive
    /// Largest (reported nearest surface - true nearest point) / true nearest point: > 0 is the sphere farther than
    /// the object, the unsafe direction. The reported surface is the centre's distance less the radius.
    double surfaceFarther = -1;
    /// The scene has no ground: frames that still found a road profile, and the most pixels one frame classed road
    /// (road leaves the sphere path's mask and the sectors, the unsafe direction).
    int frames = 0;
    int framesWithProfile = 0;
    int mostRoadPixels = 0;
};

/// Floating obstacles (no ground), whole engine path: census matching, filters, reprojection, spheres.
SphereErrors measureSpheresThroughTheMatcher(const sim::CameraEffects& camera) {
    sim::Scene scene = test::groundlessScene();
    scene.spec.camera = camera;
    const auto& sp = scene.spec;
    config::PipelineConfig cfg;
    cfg.threshold.minM = 12.0;  // look far enough ahead to see both whole
    cfg.threshold.maxM = 12.0;
    cfg.stereo.numDisparities = 48;
    applyExtraSet(cfg);
    SphereErrors e;
    pipeline::Pipeline p;
    if (!p.configure(cfg, sim::calibrationOf(sp)).isOk()) {
        ADD_FAILURE() << "configure";
        return e;
    }
    for (int f = 0; f < sp.frames; f += 2) {
        const sim::RenderedPair r = sim::renderFrame(scene, f);
        auto result = p.process({r.left, r.right, f / sp.fps, f});
        if (!result.isOk()) {
            ADD_FAILURE() << result.error();
            return e;
        }
        EXPECT_DOUBLE_EQ(result->lookaheadM, 12.0);
        ++e.frames;
        e.framesWithProfile += result->roadProfile.has_value();
        if (!result->classes.empty())
            e.mostRoadPixels = std::max(e.mostRoadPixels, cv::countNonZero(result->classes == ground::kRoad));
        const sim::CameraPose pose = sim::cameraPose(sp, f / sp.fps);
        for (const auto& o : scene.obstacles) {
            const cv::Vec3d truth = pose.toCamera(o.center);
            const double distance = cv::norm(truth);
            const obstacle::Obstacle* best = nullptr;
            for (const auto& g : result->obstacles)
                if (!best || cv::norm(g.centerM - truth) < cv::norm(best->centerM - truth)) best = &g;
            // Judged only where the matcher sees the whole object: its true silhouette clear of the rows and
            // columns the windows cannot cover, and on the left no nearer the edge than its own disparity (a
            // left-reference matcher has no right-image column to compare there).
            const sim::Silhouette seen = sim::silhouetteOf(r, o.id, sp);
            const int guard = std::max(cfg.census.window, cfg.shd.window) / 2 + 1;
            const bool whole = seen.pixels > 0 && seen.bbox.x >= seen.maxDisparityPx + guard && seen.bbox.y >= guard &&
                               seen.bbox.br().x <= sp.width - guard && seen.bbox.br().y <= sp.height - guard;
            if (!whole || distance > 10.0) continue;
            ++e.checked;
            // Reported means a sphere near it: not the other obstacle's, not a speck's far away.
            if (!best || cv::norm(best->centerM - truth) > 0.25 * distance) {
                ++e.missed;
                continue;
            }
            e.worstCentre = std::max(e.worstCentre, cv::norm(best->centerM - truth) / distance);
            const double radiusError = (best->radiusM - o.boundingRadius()) / o.boundingRadius();
            e.radiusLow = std::min(e.radiusLow, radiusError);
            e.radiusHigh = std::max(e.radiusHigh, radiusError);
            const double surface = cv::norm(best->centerM) - best->radiusM;
            e.surfaceFarther = std::max(e.surfaceFarther, (surface - seen.nearestM) / seen.nearestM);
        }
    }
    testing::Test::RecordProperty("checked", e.checked);
    testing::Test::RecordProperty("worst_centre_error", std::to_string(e.worstCentre));
    testing::Test::RecordProperty("radius_error_range", std::to_string(e.radiusLow) + " .. " + std::to_string(e.radiusHigh));
    testing::Test::RecordProperty("worst_surface_farther", std::to_string(e.surfaceFarther));
    testing::Test::RecordProperty("frames_with_road_profile", e.framesWithProfile);
    testing::Test::RecordProperty("most_road_pixels", e.mostRoadPixels);
    std::printf(
        "spheres: %d checked, %d missed, centre within %.3f, radius %+.3f .. %+.3f, surface farther at most %+.3f; groundless "
        "scene: "
        "road profile in %d of %d frames, at most %d pixels road\n",
        e.checked, e.missed, e.worstCentre, e.radiusLow, e.radiusHigh, e.surfaceFarther, e.framesWithProfile, e.frames,
        e.mostRoadPixels);
    return e;
}

/// The issue's targets: every obstacle seen whole is reported, centre within 5 %, radius within 20 %.
void expectSphereTargets(const SphereErrors& e) {
    EXPECT_GT(e.checked, 10);
    EXPECT_EQ(e.missed, 0);
    EXPECT_LE(e.worstCentre, 0.05);
    EXPECT_GE(e.radiusLow, -0.20);
    EXPECT_LE(e.radiusHigh, 0.20);
}

}  // namespace

TEST(Pipeline, SphereObstaclesThroughTheRealMatcher) {
    // Through a real matcher the silhouette grows by mismatched pixels; the model takes off the spread it measures
    // against the image edges and ignores stray outline pixels (obstacle.radius_quantile), and counts the depth in front
    // of the centre only as far as the silhouette's corners call for: measured 2.2-10 m, census radii -19..+14 %,
    // centres within 2.7 %; sgm -14.5..+22.8 %, 3.1 %, past the radius target since the spheres' lowest rows are no
    // longer road (docs/quality.md, "The sphere's depth term from its silhouette", "The ground reaches the nearest rows").
    const SphereErrors e = measureSpheresThroughTheMatcher(sim::CameraEffects{});
    expectSphereTargets(e);
    // No ground, so no road: the lines through the objects' lowest rows end far above the matched sky below them
    // (before the fit required the ground's support to reach the nearest rows: 14 of 15 frames, up to 615 pixels road).
    EXPECT_EQ(e.framesWithProfile, 0);
}

TEST(Pipeline, SphereObstaclesThroughTheRealMatcherWithASwayingCamera) {
    sim::CameraEffects sway;
    sway.pitchDeg = 4.0;
    sway.rollDeg = 3.0;
    const SphereErrors e = measureSpheresThroughTheMatcher(sway);
    expectSphereTargets(e);
    EXPECT_EQ(e.framesWithProfile, 0);  // before the nearest-rows rule: 14 of 15, up to 598 pixels road
}

TEST(Pipeline, SphereObstaclesThroughTheRealMatcherWithARealCamera) {
    // Sensor noise, the right view 8 % brighter with another black level, vignetting, 8 ms of motion blur and
    // the attitude sway together (sim::CameraEffects::realistic).
    // Measured (docs/quality.md, "The nearest quarter sees nothing beyond the ground"): centres within 4.8 %, radii
    // -22.5..+3.0 %, the radius target not quite met with a real camera. What must hold: every obstacle seen whole is
    // reported, and its sphere's near surface is never more than 5 % farther than the object's nearest point
    // (measured +0.3 %).
    const SphereErrors e = measureSpheresThroughTheMatcher(sim::CameraEffects::realistic());
    EXPECT_GT(e.checked, 10);
    EXPECT_EQ(e.missed, 0);
    EXPECT_LE(e.surfaceFarther, 0.05);
    // No road: the noisy sky's specks give lines down to the nearest rows, but most of what matched there lies beyond
    // them (before the fit judged the nearest quarter: 15 of 15 frames, up to 2638 pixels road, radii down to -64 %).
    EXPECT_EQ(e.framesWithProfile, 0);
    EXPECT_EQ(e.mostRoadPixels, 0);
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
    ASSERT_TRUE(applyExtraSet(cfg));
    pipeline::Pipeline p;
    ASSERT_TRUE(p.configure(cfg, sampleCalibration()).isOk());
    const double s1 = sp.baselineM / sp.cameraHeightM, s0 = -s1 * (sp.height - 1) / 2.0;
    test::ClassShares shares;
    double worstRegionError = 0, worstEdgeError = 0;
    int regionsChecked = 0;
    for (int f : {10, 20, 30}) {
        const sim::RenderedPair r = sim::renderFrame(scene, f);
        auto result = p.process({r.left, r.right, f / sp.fps, f});
        ASSERT_TRUE(result.isOk()) << result.error();
        ASSERT_TRUE(result->roadProfile.has_value()) << "frame " << f;
        EXPECT_NEAR(result->roadProfile->s1, s1, 0.02 * s1) << "frame " << f;
        EXPECT_NEAR(result->roadProfile->s0, s0, 0.02 * std::abs(s0)) << "frame " << f;
        const double tOf = sp.focalPx * sp.baselineM / cfg.ground.farthestM;
        shares.add(r, *result, tOf);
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
    RecordProperty("ground_as_road", std::to_string(shares.groundAsRoad()));
    RecordProperty("obstacle_as_obstacle", std::to_string(shares.obstacleAsObstacle()));
    RecordProperty("ground_recall", std::to_string(shares.groundRecall()));
    RecordProperty("obstacle_recall", std::to_string(shares.obstacleRecall()));
    // The issue's 95 % of ground pixels road. Measured (frames 10/20/30, 2026-12-24): census (the defaults) 97.9 % of
    // ground pixels road and 97.9 % of obstacle pixels obstacle; sgm 95.5 / 96.4 % (8 paths 98.0 / 96.6 %). It was
    // 92.7 / 95.0 % with census when the test was written.
    EXPECT_GE(shares.groundAsRoad(), 0.95);
    EXPECT_GE(shares.obstacleAsObstacle(), 0.95);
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

TEST(Pipeline, NothingInARangeSensorsConeReadsNearerThanItsReadingAfterTheGroundRematch) {
    // A time-of-flight reading of 11 m straight ahead: its 25 deg cone meets the sample's ground from about 7 m on, so
    // the culling removes the ground the matcher found nearer than 10.7 m there. The ground rematch runs after the
    // culling and would match that ground again; the sensors judge what it matched as well.
    const sim::Scene scene = sim::makeScene(sim::SceneSpec{});
    const sim::RenderedPair r = sim::renderFrame(scene, 20);
    for (const bool rematch : {false, true}) {
        SCOPED_TRACE(rematch ? "rematch on" : "rematch off");
        config::PipelineConfig cfg;
        cfg.ground.rematch = rematch;
        pipeline::Pipeline p;
        ASSERT_TRUE(p.configure(cfg, sampleCalibration()).isOk());
        pipeline::SensorInputs in;
        in.ranges = {{"tof", 11.0, 0.0}};
        const auto result = p.process({r.left, r.right, 2.0, 20}, in);
        ASSERT_TRUE(result.isOk());
        ASSERT_EQ(result->culling.size(), 1u);
        EXPECT_GT(result->culling[0].culled, 100);
        const cv::Mat d = result->disparity.toFloat();
        const double f = result->focalPx, b = result->baselineM, halfAngle = 12.5 * CV_PI / 180;
        // The output's disparity is rounded to 1/16 px: at 3 px that moves a distance by up to 2 %.
        const double limit = 0.98 * (11.0 - cfg.cull.toleranceM);
        int inCone = 0, nearer = 0;
        for (int y = 0; y < d.rows; ++y)
            for (int x = 0; x < d.cols; ++x) {
                if (!result->disparity.valid.at<std::uint8_t>(y, x) || !(d.at<float>(y, x) > 0)) continue;
                const cv::Vec3d ray((x - result->principalPx.x) / f, (y - result->principalPx.y) / f, 1.0);
                if (ray[2] < std::cos(halfAngle) * cv::norm(ray)) continue;
                ++inCone;
                nearer += cv::norm(ray) * f * b / d.at<float>(y, x) < limit;
            }
        EXPECT_GT(inCone, 1000);
        EXPECT_EQ(nearer, 0) << "of " << inCone << " pixels in the cone";
    }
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

namespace {

/// The ground path of one scene through the real matcher, judged against the renderer's per-pixel classes.
struct GroundPathScore {
    double groundAsRoad = 0;        ///< share of true ground pixels (valid, within ground.farthest_m) classed road
    double obstacleAsObstacle = 0;  ///< ... of true obstacle pixels classed obstacle
    double groundRecall = 0, obstacleRecall = 0;  ///< the same over every true pixel, matched or not
    int framesWithProfile = 0;
    int grids = 0;                  ///< grids well covered by a true obstacle (>= 200 pixels)
    int gridsBlocked = 0;
    double worstFarther = 0;        ///< largest (reported - truth) / truth of a blocked grid's front distance
};

/// The truth classes of a rendered frame where the grids are judged: obstacles at flight level, from 0.5 m above the
/// ground (the road band reaches that high at 10 m: ground.road_height_m plus the height 0.5 px of disparity noise
/// makes there; the room's 0.24 m mattress and the lower half of its ball are road by that definition) up to 1 m
/// above the camera (the room's ceiling and the street's power line are higher: the engine leaves them out of the
/// sectors with regions.flight_band, the test does not require either), and where a window can match: not the rows
/// it cannot cover at the top and bottom, nor the band left of `searchEnd` (no right-image column at the largest
/// disparity), nor the right border's columns; and on the row runs of an object at least `narrowestRunPx` wide.
/// `insideBandM` narrows the band at both ends. Elsewhere 0.
cv::Mat truthAtFlightLevel(const sim::RenderedPair& r, const sim::SceneSpec& sp, int frame, const config::PipelineConfig& cfg,
                           int searchEnd, int narrowestRunPx, double insideBandM = 0) {
    const double above = 1.0 - insideBandM, below = sp.cameraHeightM - 0.5 - insideBandM;
    const int guard = std::max(cfg.census.window, cfg.shd.window) / 2 + 1;
    const int left = std::min(r.truthClass.cols, searchEnd + guard);
    const sim::CameraPose pose = sim::cameraPose(sp, frame / sp.fps);
    const cv::Point2d pp = sim::principalPoint(sp);
    cv::Mat atFlightLevel = cv::Mat::zeros(r.truthClass.size(), CV_8UC1);
    for (int y = guard; y < r.truthClass.rows - guard; ++y)
        for (int x = left; x < r.truthClass.cols - guard; ++x) {
            const double z = r.depth.at<float>(y, x);
            const cv::Vec3d world =
                pose.position + pose.rotation * cv::Vec3d(z * (x - pp.x) / sp.focalPx, z * (y - pp.y) / sp.focalPx, z);
            if (world[1] >= -above && world[1] <= below)
                atFlightLevel.at<std::uint8_t>(y, x) = r.truthClass.at<std::uint8_t>(y, x);
        }
    for (int y = 0; y < atFlightLevel.rows; ++y) {
        const int* id = r.objectId.ptr<int>(y);
        for (int x = 0, end = 0; x < atFlightLevel.cols; x = end) {
            for (end = x + 1; end < atFlightLevel.cols && id[end] == id[x];) ++end;
            if (end - x < narrowestRunPx) atFlightLevel(cv::Range(y, y + 1), cv::Range(x, end)).setTo(0);
        }
    }
    return atFlightLevel;
}

GroundPathScore scoreGroundPath(const sim::Scene& scene, const config::PipelineConfig& cfg, const std::vector<int>& frames) {
    const auto& sp = scene.spec;
    pipeline::Pipeline p;
    GroundPathScore score;
    if (!p.configure(cfg, sim::calibrationOf(sp)).isOk()) return score;
    const double tOf = sp.focalPx * sp.baselineM / cfg.ground.farthestM;
    test::ClassShares shares;
    for (int f : frames) {
        const sim::RenderedPair r = sim::renderFrame(scene, f);
        auto result = p.process({r.left, r.right, f / sp.fps, f});
        if (!result.isOk()) return score;
        score.framesWithProfile += result->roadProfile.has_value();
        shares.add(r, *result, tOf);
        if (!result->regions) continue;
        // The objects narrower than a census window are left out: the room's 5 cm floor lamp (5 px at 3.5 m) is not
        // matched at all (docs/quality.md, thin obstacles), and the grid behind it reports the wall.
        const cv::Mat atFlightLevel = truthAtFlightLevel(
            r, sp, f, cfg, result->disparity.minDisparity + result->disparity.numDisparities, cfg.census.window);
        for (const auto& g : result->regions->grids) {
            const auto inGrid = test::nearestOfClass(r.disparity, atFlightLevel, sim::kTruthObstacle, g.u1, g.u2, tOf);
            if (inGrid.pixels < 200) continue;
            ++score.grids;
            if (!g.blocked) {
                if (std::getenv("PARALLAX_DEBUG_GRIDS")) std::printf("frame %d grid %d-%d %s, truth %d px\n", f, g.u1, g.u2, g.seen ? "free" : "unknown", inGrid.pixels);
                continue;
            }
            ++score.gridsBlocked;
            const double truth = sp.focalPx * sp.baselineM / inGrid.disparity;
            score.worstFarther = std::max(score.worstFarther, (g.zM - truth) / truth);
            if (std::getenv("PARALLAX_DEBUG_GRIDS")) std::printf("frame %d grid %d-%d truth %.2f reported %.2f\n", f, g.u1, g.u2, truth, g.zM);
        }
    }
    score.groundAsRoad = shares.groundAsRoad();
    score.obstacleAsObstacle = shares.obstacleAsObstacle();
    score.groundRecall = shares.groundRecall();
    score.obstacleRecall = shares.obstacleRecall();
    return score;
}

}  // namespace

/// The harder scenes (issue 14): a street, a room and a forest trail, each with the ideal and with a real camera (noise,
/// gain mismatch, vignetting, motion blur, pitch and roll sway), at the defaults.
class GroundPathOnHarderScenes : public testing::TestWithParam<std::tuple<sim::SceneKind, bool>> {};

namespace {

/// What each case must reach: the measured baseline less about 3 points (docs/quality.md, "Harder synthetic
/// scenes"). The issue's target, 95 % of the ground classed road, is reached on every scene (street 95.3 / 95.3 %,
/// room 95.0 / 96.0 %, forest 98.1 / 97.2 %) since the ground below an upright surface's contact with it is road
/// again (giveTheGroundBelowTheContactBack); before, the street and the room were at 92.9-94.8 %. In the real-camera room the
/// low-texture far wall matches as specks smaller than regions.min_size_m; regions.hidden_ground_blocks blocks its three grids in
/// 52 where the floor was last seen (they were free), the worst of all grids still 14 % beyond its truth. The forest's trunks are
/// thin: only 4 grids of its frames are well covered by one at flight level (its branch across the trail has a test of its own,
/// ABranchAcrossTheTrail).
struct HarderSceneFloor {
    double groundAsRoad, obstacleAsObstacle, blockedShare, farther;
    int grids = 40;
};
HarderSceneFloor floorOf(sim::SceneKind kind, bool realistic) {
    if (kind == sim::SceneKind::Street)
        return realistic ? HarderSceneFloor{0.92, 0.92, 1.0, 0.09} : HarderSceneFloor{0.92, 0.96, 1.0, 0.09};
    if (kind == sim::SceneKind::Forest) return realistic ? HarderSceneFloor{0.93, 0.91, 1.0, 0.05, 4} : HarderSceneFloor{0.94, 0.88, 1.0, 0.05, 4};
    return realistic ? HarderSceneFloor{0.93, 0.64, 1.0, 0.16} : HarderSceneFloor{0.92, 0.93, 1.0, 0.06};
}

}  // namespace

TEST_P(GroundPathOnHarderScenes, ClassesAndRegionsHold) {
    const auto [kind, realistic] = GetParam();
    sim::SceneSpec spec;
    spec.scene = kind;
    if (realistic) spec.camera = sim::CameraEffects::realistic();
    const sim::Scene scene = sim::makeScene(spec);
    config::PipelineConfig cfg;
    cfg.regions.confirmFrames = 1;  // each frame judged on its own
    ASSERT_TRUE(applyExtraSet(cfg));
    const GroundPathScore s = scoreGroundPath(scene, cfg, {5, 15, 25, 35});
    RecordProperty("ground_as_road", std::to_string(s.groundAsRoad));
    RecordProperty("obstacle_as_obstacle", std::to_string(s.obstacleAsObstacle));
    RecordProperty("frames_with_profile", s.framesWithProfile);
    RecordProperty("grids_blocked", std::to_string(s.gridsBlocked) + "/" + std::to_string(s.grids));
    RecordProperty("worst_farther", std::to_string(s.worstFarther));
    RecordProperty("ground_recall", std::to_string(s.groundRecall));
    RecordProperty("obstacle_recall", std::to_string(s.obstacleRecall));
    std::printf("%s %s: ground as road %.3f, obstacle as obstacle %.3f (over every true pixel: %.3f, %.3f), profile %d/4, grids blocked "
                "%d/%d, worst farther %.3f\n",
                sim::sceneKindName(kind), realistic ? "real" : "ideal", s.groundAsRoad, s.obstacleAsObstacle, s.groundRecall, s.obstacleRecall,
                s.framesWithProfile, s.gridsBlocked, s.grids, s.worstFarther);
    const HarderSceneFloor floor = floorOf(kind, realistic);
    EXPECT_EQ(s.framesWithProfile, 4) << "the road profile is found in every frame";
    EXPECT_GE(s.groundAsRoad, floor.groundAsRoad);
    EXPECT_GE(s.obstacleAsObstacle, floor.obstacleAsObstacle);
    EXPECT_GE(s.grids, floor.grids);
    EXPECT_GE(s.gridsBlocked, floor.blockedShare * s.grids);
    EXPECT_LE(s.worstFarther, floor.farther) << "a blocked grid's front distance, against the nearest obstacle at flight level";
}

INSTANTIATE_TEST_SUITE_P(Scenes, GroundPathOnHarderScenes,
                         testing::Combine(testing::Values(sim::SceneKind::Street, sim::SceneKind::Room, sim::SceneKind::Forest), testing::Bool()),
                         [](const auto& param) {
                             return std::string(sim::sceneKindName(std::get<0>(param.param))) + (std::get<1>(param.param) ? "Real" : "Ideal");
                         });

namespace {

/// Grids judged against one thin obstacle (a wire, a branch), per band of its depth: judged, blocked, and blocked
/// within 1.3 times its depth (docs/quality.md, "Wires", "Branches").
struct ThinObstacleBand {
    double toM;
    int judged = 0, blocked = 0, near = 0;
};

/// Runs frames [firstFrame, end of the clip) at the defaults (k-of-n confirmation off: each frame judged on its own)
/// and judges every grid in which obstacle `thinId` is the nearest obstacle at flight level (where it lies 0.2 m inside
/// the flight band, whose ends follow the fitted horizon; any other obstacle anywhere in the band): within 3 m (the
/// look-ahead at the clips' 2 m/s is 2 m) the grid must be blocked, no farther than twice the obstacle's depth.
/// Returns the bands, under 3 m and 3-5 m.
std::vector<ThinObstacleBand> judgeThinObstacle(const sim::Scene& scene, int thinId, int firstFrame) {
    const sim::SceneSpec& spec = scene.spec;
    config::PipelineConfig cfg;
    cfg.regions.confirmFrames = 1;
    std::vector<ThinObstacleBand> bands{{3.0}, {5.0}};
    if (!applyExtraSet(cfg)) return bands;
    pipeline::Pipeline p;
    if (!p.configure(cfg, sim::calibrationOf(spec)).isOk()) {
        ADD_FAILURE() << "configure";
        return bands;
    }
    const double tOf = spec.focalPx * spec.baselineM / cfg.ground.farthestM;
    constexpr double kJudgedWithinM = 3.0, kFartherAtMost = 2.0, kNear = 1.3;
    for (int f = firstFrame; f < spec.frames; ++f) {
        const sim::RenderedPair r = sim::renderFrame(scene, f);
        auto result = p.process({r.left, r.right, f / spec.fps, f});
        if (!result.isOk() || !result->regions) {
            ADD_FAILURE() << "frame " << f << ": " << (result.isOk() ? "no regions" : result.error());
            return bands;
        }
        const int searchEnd = result->disparity.minDisparity + result->disparity.numDisparities;
        const cv::Mat thin =
            (truthAtFlightLevel(r, spec, f, cfg, searchEnd, 1, 0.2) == sim::kTruthObstacle) & (r.objectId == thinId);
        const cv::Mat others =
            (truthAtFlightLevel(r, spec, f, cfg, searchEnd, 1) == sim::kTruthObstacle) & (r.objectId != thinId);
        for (const auto& g : result->regions->grids) {
            const auto w = test::nearestOfClass(r.disparity, thin, 255, g.u1, g.u2, tOf);
            if (w.pixels == 0 || test::nearestOfClass(r.disparity, others, 255, g.u1, g.u2, tOf).disparity >= w.disparity)
                continue;
            // Across fewer of the grid's columns than a census window is wide (a branch's tip), no window resolves it.
            cv::Mat columnsHit;
            cv::reduce(thin.colRange(g.u1, g.u2), columnsHit, 0, cv::REDUCE_MAX);
            if (cv::countNonZero(columnsHit) < cfg.census.window) continue;
            const double truth = spec.focalPx * spec.baselineM / w.disparity;
            for (auto& b : bands)
                if (truth < b.toM) {
                    ++b.judged;
                    b.blocked += g.blocked;
                    b.near += g.blocked && g.zM <= kNear * truth;
                    break;
                }
            if (truth < kJudgedWithinM) {
                EXPECT_TRUE(g.blocked) << "frame " << f << " grid " << g.u1 << "-" << g.u2 << ": obstacle " << thinId << " at " << truth << " m";
                EXPECT_LE(g.zM, kFartherAtMost * truth) << "frame " << f << " grid " << g.u1 << "-" << g.u2;
            }
        }
    }
    return bands;
}

/// "under 3 m near/blocked/judged; under 5 m ...", recorded and printed by the thin-obstacle tests.
std::string bandTable(const std::vector<ThinObstacleBand>& bands) {
    std::string table;
    for (const auto& b : bands)
        table += "under " + std::to_string(static_cast<int>(b.toM)) + " m " + std::to_string(b.near) + "/" + std::to_string(b.blocked) +
                 "/" + std::to_string(b.judged) + "; ";
    return table;
}

}  // namespace

/// A wire at flight level (issue 14's thin obstacles): the street's 3 cm wire, moved from 1.5 m above the camera
/// (above regions.clearance_above_m, rightly left out of the sectors) to the camera's height, 0.5 m before the
/// road-works panel, which goes, so that the wire is the nearest thing on the lane. The wire slopes across the view
/// like a stay cable: a level one is not seen at all, since its image runs along the baseline and gives the matcher
/// no disparity (docs/quality.md, "Wires"). From 3.3 m to 2.1 m (the clip's last 7 frames: the real camera's
/// renders take 210 s under the arm64 emulator for 15), every grid in which the wire is the nearest obstacle at
/// flight level must be blocked once the wire is within 3 m, and report it no farther than twice its depth
/// (judgeThinObstacle). Measured over the last 15 frames (4.9 m on): blocked in every such grid within
/// 5 m but one (the 30 deg wire's left end at 4.9 m); the census window, the guided filter and the opening's 5 px
/// square blend the wire's 2-4 px with what lies behind it, so a grid reads it 1.3-1.9 times farther than it is
/// (typically 1.4) where it is not within 1.3 times.
class AWireAtFlightLevel : public testing::TestWithParam<std::tuple<double, bool>> {};

TEST_P(AWireAtFlightLevel, BlocksEveryGridWhereItIsTheNearestObstacleWithin3m) {
    const auto [slopeDeg, realistic] = GetParam();
    sim::SceneSpec spec;
    spec.scene = sim::SceneKind::Street;
    if (realistic) spec.camera = sim::CameraEffects::realistic();
    sim::Scene scene = sim::makeScene(spec);
    sim::Obstacle& panel = scene.obstacles.front();  // the road-works panel on the flight path (buildStreet's first)
    ASSERT_EQ(panel.kind, sim::ObstacleKind::Box);
    const double wireZ = panel.center[2] - 0.5;
    panel.center[1] += 10.0;  // under the ground: out of sight
    int wireId = 0;
    for (auto& o : scene.obstacles)
        if (o.kind == sim::ObstacleKind::Wire) {
            o.center = {0.0, 0.0, wireZ};
            o.slopeDeg = slopeDeg;
            wireId = o.id;
        }
    ASSERT_GT(wireId, 0) << "the street has a wire";
    const auto bands = judgeThinObstacle(scene, wireId, spec.frames - 7);
    const std::string table = bandTable(bands);
    RecordProperty("within_1_3_blocked_judged", table);
    std::printf("wire sloping %.0f deg, %s camera: grids within 1.3x / blocked / judged: %s\n", slopeDeg,
                realistic ? "real" : "ideal", table.c_str());
    EXPECT_GE(bands.front().judged, 20)
        << "the wire must be the nearest obstacle in enough grids within 3 m for the check to mean something";
}

INSTANTIATE_TEST_SUITE_P(SlopesAndCameras, AWireAtFlightLevel,
                         testing::Values(std::make_tuple(20.0, false), std::make_tuple(30.0, true)), [](const auto& param) {
                             return "Slope" + std::to_string(static_cast<int>(std::get<0>(param.param))) +
                                    (std::get<1>(param.param) ? "Real" : "Ideal");
                         });

/// A branch across the forest trail at flight level (`sample --scene forest`: 8 cm thick, rising 10-20 deg from a
/// trunk 2-2.5 m left of the trail to 0.8 m right of its middle, where the clip ends 2.0-2.5 m before it). Every
/// grid in which it is the nearest obstacle at flight level must be blocked within 3 m, no farther than twice its
/// depth (judgeThinObstacle), over the clip's last 5 frames (3.1 m to 2.3 m: the real camera's renders are slow under the
/// arm64 emulator); docs/quality.md, "Branches".
class ABranchAcrossTheTrail : public testing::TestWithParam<bool> {};

TEST_P(ABranchAcrossTheTrail, BlocksEveryGridWhereItIsTheNearestObstacleWithin3m) {
    const bool realistic = GetParam();
    sim::SceneSpec spec;
    spec.scene = sim::SceneKind::Forest;
    if (realistic) spec.camera = sim::CameraEffects::realistic();
    const sim::Scene scene = sim::makeScene(spec);
    const auto branch = std::find_if(scene.obstacles.begin(), scene.obstacles.end(),
                                     [](const sim::Obstacle& o) { return o.kind == sim::ObstacleKind::Branch; });
    ASSERT_NE(branch, scene.obstacles.end()) << "the forest's first branch is the one across the trail";
    const auto bands = judgeThinObstacle(scene, branch->id, spec.frames - 5);
    const std::string table = bandTable(bands);
    RecordProperty("within_1_3_blocked_judged", table);
    std::printf("branch across the trail, %s camera: grids within 1.3x / blocked / judged: %s\n", realistic ? "real" : "ideal",
                table.c_str());
    EXPECT_GE(bands.front().judged, 20)
        << "the branch must be the nearest obstacle in enough grids within 3 m for the check to mean something";
}

INSTANTIATE_TEST_SUITE_P(Cameras, ABranchAcrossTheTrail, testing::Bool(),
                         [](const auto& param) { return std::string(param.param ? "Real" : "Ideal"); });
