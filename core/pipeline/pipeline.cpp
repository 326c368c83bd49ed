#include "pipeline/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <tuple>
#include <cmath>
#include <opencv2/core.hpp>

#include "base/strings.hpp"
#include "config/registry.hpp"

namespace parallax::pipeline {
namespace {

class StageTimer {
public:
    explicit StageTimer(std::vector<StageTime>& times) : m_times(times) {}
    void lap(Stage stage) {
        const auto now = std::chrono::steady_clock::now();
        m_times.push_back({stage, std::chrono::duration<double, std::milli>(now - m_last).count()});
        m_last = now;
    }

private:
    std::vector<StageTime>& m_times;
    std::chrono::steady_clock::time_point m_last = std::chrono::steady_clock::now();
};

/// How far the matcher's window spreads a near object's disparity over its outline, in px.
int matchingSpreadPx(const config::PipelineConfig& c, bool fastMode) {
    if (c.mode.enabled) return (fastMode ? c.mode.fastWindow : c.mode.slowWindow) / 2;
    switch (c.stereo.algorithm) {
        case stereo::Algorithm::Sad: return c.sad.window / 2;
        case stereo::Algorithm::Census: return c.shd.window / 2;
        case stereo::Algorithm::Bm: return c.bm.blockSize / 2;
        case stereo::Algorithm::Sgbm: return c.sgbm.blockSize / 2;
        case stereo::Algorithm::Sgm: return c.census.window / 2;  // its only window is the census descriptor's
    }
    return 0;
}

/// The sections the matchers are built from: MatcherSettings, and mode's slow and fast windows.
constexpr auto kMatcherSections = std::tuple{&config::PipelineConfig::stereo, &config::PipelineConfig::sad,  &config::PipelineConfig::census,
                                             &config::PipelineConfig::shd,    &config::PipelineConfig::refine, &config::PipelineConfig::bm,
                                             &config::PipelineConfig::sgbm,   &config::PipelineConfig::sgm,    &config::PipelineConfig::mode};

bool sameMatcherSections(const config::PipelineConfig& a, const config::PipelineConfig& b) {
    return std::apply([&](auto... section) { return (param::sameSection(a.*section, b.*section) && ...); }, kMatcherSections);
}

}  // namespace

Status Pipeline::configure(const config::PipelineConfig& cfg, const calib::StereoCalibration& calibration) {
    std::lock_guard configuring(m_configureMutex);
    const std::shared_ptr<const Snapshot> old = snapshot();
    auto next = std::make_shared<Snapshot>();
    Rebuilt rebuilt;
    rebuilt.rectifier = !old || !calib::sameCalibration(calibration, old->calibration) || !param::sameSection(cfg.rectify, old->config.rectify);
    if (rebuilt.rectifier) {
        if (Status s = next->rectifier.configure(calibration, cfg.rectify); !s) return s;
    } else {
        next->rectifier = old->rectifier;  // maps are kept: only parameters of later stages changed
    }
    // A new rectification can change f B, and with it the disparity count stereo.min_range_m asks for.
    rebuilt.matchers = rebuilt.rectifier || !sameMatcherSections(cfg, old->config);
    if (!rebuilt.matchers) {
        next->matcher = old->matcher;
        next->fastMatcher = old->fastMatcher;
        next->numDisparities = old->numDisparities;
    } else {
        // With mode switching, two matchers differ only in their window: slow (accurate) and fast.
        stereo::MatcherSettings base = cfg.matcher();
        // Each matcher's window key takes the mode's window as an interactive set would: the nearest value its
        // registry range allows (BM's blocks start at 5, SGBM's end at 11).
        auto withWindow = [&](int window) {
            config::PipelineConfig c = cfg;
            for (const char* key : {"sad.window", "shd.window", "bm.block_size", "sgbm.block_size"})
                (void)config::Registry::instance().setCoerced(c, key, param::Value(static_cast<long long>(window)));
            return c.matcher();
        };
        // What will match: the configured settings or, with mode switching, the slow and the fast window's (the
        // matchers' own window keys then do nothing, and the panel greys them: they are not checked either). The
        // disparity count follows the camera (stereo.min_range_m) once its rectified f B is known, and must fit the
        // image with every one of them.
        std::vector<stereo::MatcherSettings> used{base};
        if (cfg.mode.enabled) used = {withWindow(cfg.mode.slowWindow), withWindow(cfg.mode.fastWindow)};
        const double focalBaseline = next->rectifier.focalPx() * next->rectifier.baselineM();
        int count = std::numeric_limits<int>::max();
        for (const auto& s : used) count = std::min(count, stereo::searchedDisparities(s, calibration.imageSize, focalBaseline));
        for (auto& s : used) {
            s.stereo.numDisparities = count;
            if (Status st = stereo::checkImageFitsMatcher(calibration.imageSize, s, calibration.origin); !st) return st;
        }
        // One pool of band threads for every matcher of this pipeline, made again only for another thread count.
        stereo::SharedPool pool = m_pool;
        rebuilt.threads = !pool || m_poolThreads != cfg.stereo.threads;
        if (rebuilt.threads) pool = std::make_shared<ThreadPool>(cfg.stereo.threads);
        auto matcher = stereo::createMatcher(used[0], pool);
        if (!matcher) return matcher.status();
        next->matcher = std::move(*matcher);
        if (cfg.mode.enabled) {
            auto f = stereo::createMatcher(used[1], pool);
            if (!f) return f.status();
            next->fastMatcher = std::move(*f);
        }
        next->numDisparities = count;
        m_pool = std::move(pool);
        m_poolThreads = cfg.stereo.threads;
    }
    next->config = cfg;
    next->calibration = calibration;
    next->generation = old ? old->generation + 1 : 1;  // unique: configure() calls are serialised
    std::lock_guard lock(m_mutex);
    m_snapshot = std::move(next);
    m_rebuilt = rebuilt;
    return Status::ok();
}

Pipeline::Rebuilt Pipeline::lastRebuilt() const {
    std::lock_guard lock(m_mutex);
    return m_rebuilt;
}

std::shared_ptr<const Snapshot> Pipeline::snapshot() const {
    std::lock_guard lock(m_mutex);
    return m_snapshot;
}

config::PipelineConfig Pipeline::config() const {
    const auto s = snapshot();
    return s ? s->config : config::PipelineConfig{};
}

void Pipeline::reject(FrameResult& r, const RejectedInput& reason, const std::string& input, const std::string& why) {
    r.inputRejections.push_back(input + ": rejected, " + why);
    std::lock_guard lock(m_rejectMutex);
    ++m_rejections[reason];
}

std::map<RejectedInput, std::uint64_t> Pipeline::rejectionCounts() const {
    std::lock_guard lock(m_rejectMutex);
    return m_rejections;
}

int Pipeline::historyFrames() const {
    const auto s = snapshot();
    if (!s || m_singleFrameSource || !s->config.ground.enabled) return 0;
    const auto& regions = s->config.regions;
    return regions.confirmFrames <= 1 ? 0 : std::max(regions.confirmWindow, regions.confirmFrames) - 1;
}

std::uint64_t Pipeline::generation() const {
    const auto s = snapshot();
    return s ? s->generation : 0;
}

SensorInputs sensorInputsAt(const capture::SensorTracks& tracks, double t) {
    SensorInputs in;
    if (auto s = tracks.speedAt(t)) {
        in.hasSpeed = true;
        in.speedMps = s->value;
    }
    for (const auto& [id, sample] : tracks.rangeAt(t)) in.ranges.push_back({id, sample.value, t - sample.timeS});
    return in;
}

SensorInputs liveOrRecorded(SensorInputs live, const capture::SensorTracks& tracks, double t) {
    if (live.hasSpeed && !live.ranges.empty()) return live;
    SensorInputs recorded = sensorInputsAt(tracks, t);
    if (!live.hasSpeed) {
        live.hasSpeed = recorded.hasSpeed;
        live.speedMps = recorded.speedMps;
    }
    if (live.ranges.empty()) live.ranges = std::move(recorded.ranges);
    return live;
}

Result<FrameResult> Pipeline::process(const StereoFrame& frame, const SensorInputs& inputs) {
    auto matched = match(frame, inputs);
    if (!matched) return matched.status();
    return finish(std::move(*matched));
}

Result<MatchedFrame> Pipeline::match(const StereoFrame& frame, const SensorInputs& inputs, const cv::Mat* givenDisparityPx) {
    MatchedFrame m;
    m.snapshot = snapshot();
    if (!m.snapshot) return Status::error("pipeline is not configured");
    const Snapshot& snap = *m.snapshot;
    const config::PipelineConfig& cfg = snap.config;
    FrameResult& r = m.result;
    r.index = frame.index;
    r.timestampS = frame.timestampS;
    r.captureNs = frame.captureNs;
    r.configGeneration = snap.generation;
    r.focalPx = snap.rectifier.focalPx();
    r.baselineM = snap.rectifier.baselineM();
    r.principalPx = snap.rectifier.principalPoint();
    StageTimer timer(r.stageTimes);
    const std::string where = "frame " + std::to_string(frame.index) + ": ";
    if (frame.left.size() != frame.right.size()) return Status::error(where + "left and right views differ in size");
    if (Status s = snap.rectifier.rectify(frame.left, frame.right, r.rectifiedLeft, r.rectifiedRight); !s)
        return Status::error(where + s.message());
    timer.lap(Stage::Rectify);
    r.selfMaskLeft = snap.rectifier.selfMask(0);
    r.selfMaskRight = snap.rectifier.selfMask(1);
    r.leftGray = stereo::toGray(r.rectifiedLeft);
    r.rightGray = stereo::toGray(r.rectifiedRight);
    timer.lap(Stage::Grey);

    // Speed: telemetry when it is plausible, else the manual one (never a NaN or absurd look-ahead).
    // Range: the track, else the manual value.
    r.speedFromTelemetry = false;
    if (inputs.hasSpeed) {
        const double v = inputs.speedMps;
        if (!std::isfinite(v)) reject(r, {InputRejection::SpeedNotFinite, {}}, "speed " + text::formatDouble(v), "speed is not a finite number");
        else if (v < 0 || v > cfg.threshold.maxSpeedMps)
            reject(r, {InputRejection::SpeedOutOfRange, {}}, "speed " + text::formatDouble(v) + " m/s",
                   "speed outside 0.." + text::formatDouble(cfg.threshold.maxSpeedMps) + " m/s");
        else r.speedFromTelemetry = true;
    }
    r.speedMps = r.speedFromTelemetry ? inputs.speedMps : cfg.threshold.manualSpeedMps;
    m.ranges = inputs.ranges;
    if (m.ranges.empty() && cfg.cull.manualDistanceM > 0) m.ranges.push_back({name(filter::RangeSensor::Ultrasonic), cfg.cull.manualDistanceM, 0.0});
    double nearestRange = std::numeric_limits<double>::quiet_NaN();
    for (const auto& rr : m.ranges)
        if (!filter::readingProblem(rr, cfg.cull.maxAgeS))
            nearestRange = std::isfinite(nearestRange) ? std::min(nearestRange, rr.distanceM) : rr.distanceM;

    stereo::Matcher* matcher = snap.matcher.get();
    r.matcherMode = MatcherMode::Fixed;
    bool fast = false;
    if (snap.fastMatcher) {
        fast = m_mode.update(cfg.mode, r.speedMps, nearestRange) == filter::ModeSelector::Mode::Fast;
        r.matcherMode = fast ? MatcherMode::Fast : MatcherMode::Slow;
        if (fast) matcher = snap.fastMatcher.get();
    }
    if (givenDisparityPx) {
        if (givenDisparityPx->size() != r.leftGray.size() || givenDisparityPx->type() != CV_32FC1)
            return Status::error(where + "the given disparity must be CV_32F and the size of the rectified view");
        cv::Mat valid = (*givenDisparityPx > 0) & (*givenDisparityPx < std::numeric_limits<float>::infinity());
        r.rawDisparity = stereo::DisparityMap::fromFloat(*givenDisparityPx, valid, 0, snap.numDisparities);
        r.matcherName = "given disparity";
        m.spreadPx = 0;  // exact outlines
        timer.lap(Stage::Match);
        return m;
    }
    m.spreadPx = matchingSpreadPx(cfg, fast);
    if (Status s = matcher->compute(r.leftGray, r.rightGray, r.rawDisparity); !s) return Status::error(where + s.message());
    r.matcherName = matcher->name();
    stereo::rejectSelfOccluded(r.rawDisparity, r.selfMaskLeft, r.selfMaskRight);
    timer.lap(Stage::Match);
    return m;
}

Result<FrameResult> Pipeline::finish(MatchedFrame&& m) {
    const Snapshot& snap = *m.snapshot;
    const config::PipelineConfig& cfg = snap.config;
    FrameResult r = std::move(m.result);
    StageTimer timer(r.stageTimes);
    // Filters work on float px + mask; the result goes back to the engine's fixed-point form.
    cv::Mat disparity = r.rawDisparity.toFloat();
    cv::Mat valid = r.rawDisparity.valid.clone();
    if (cfg.guided.enabled) filter::guidedFilter(r.leftGray, disparity, valid, cfg.guided.radius, cfg.guided.epsilon);
    if (cfg.opening.enabled) filter::openDisparity(disparity, valid, cfg.opening.size, cfg.opening.shape, cfg.opening.minValidShare, m_scratch,
                                                         m_openingCount);
    if (cfg.cull.enabled) {
        r.culling = filter::cullWithRangeSensors(disparity, valid, m.ranges, cfg.cull, r.focalPx, r.baselineM, r.principalPx);
        for (const auto& c : r.culling) {
            if (!filter::isRejected(c.status)) continue;
            const InputRejection reason = c.status == filter::CullStatus::RejectedNotPositive     ? InputRejection::RangeNotPositive
                                          : c.status == filter::CullStatus::RejectedFromTheFuture ? InputRejection::RangeFromTheFuture
                                                                                                   : InputRejection::RangeUnknownSensor;
            reject(r, {reason, c.sensor}, c.sensor + " " + text::formatDouble(c.distanceM) + " m", c.sensor + " " + name(c.status));
        }
    }
    timer.lap(Stage::Filter);

    const int maxDisparity = std::max(1, r.rawDisparity.minDisparity + r.rawDisparity.numDisparities - 1);
    const double tOf = r.focalPx * r.baselineM / cfg.ground.farthestM;
    if (cfg.ground.enabled) {
        r.vDisparity = ground::vDisparity(disparity, valid, maxDisparity);
        timer.lap(Stage::VDisparity);
        r.roadProfile = ground::fitRoadProfile(r.vDisparity, disparity, valid, cfg.ground, r.baselineM);
        // The ground the matcher left unmatched, matched once more along the fitted ground (before the depth: what
        // it matches is measured like any other pixel).
        if (cfg.ground.rematch && r.roadProfile) {
            r.groundRematch = ground::rematchGround(r.leftGray, r.rightGray, *r.roadProfile, tOf, maxDisparity, r.baselineM,
                                                    cfg.ground, disparity, valid);
            // The range sensors judge what it matched as they judged the matcher's pixels, which they culled before it
            // ran: else it would match again the ground a reading says is not that near.
            if (cfg.cull.enabled && r.groundRematch.accepted > 0) {
                cv::Mat kept = r.groundRematch.matched.clone();
                const auto again =
                    filter::cullWithRangeSensors(disparity, kept, m.ranges, cfg.cull, r.focalPx, r.baselineM, r.principalPx);
                for (std::size_t i = 0; i < again.size() && i < r.culling.size(); ++i) r.culling[i].culled += again[i].culled;
                valid.setTo(0, r.groundRematch.matched & (kept == 0));
                r.groundRematch.matched = kept;
                r.groundRematch.accepted = cv::countNonZero(kept);
            }
        }
        timer.lap(Stage::RoadProfile);
    }
    // Back to the engine's fixed-point form once, with what the rematch added.
    r.disparity = stereo::DisparityMap::fromFloat(disparity, valid, r.rawDisparity.minDisparity, r.rawDisparity.numDisparities);
    obstacle::reproject(disparity, valid, snap.rectifier.Q(), r.points, r.depth);
    timer.lap(Stage::Reproject);
    r.lookaheadM = cfg.threshold.lookahead(r.speedMps);
    r.obstacleMask = obstacle::thresholdDepth(r.depth, r.lookaheadM);
    if (!r.groundRematch.matched.empty()) r.obstacleMask.setTo(0, r.groundRematch.matched);
    if (cfg.ground.enabled) {
        if (cfg.ground.judge == ground::GroundJudge::Height) {
            r.classes = ground::classifyByHeight(disparity, valid, r.roadProfile, r.baselineM, tOf, cfg.ground, r.leftGray);
        } else {
            m_fuzzy.build(cfg.fuzzy, maxDisparity + 1, disparity.rows);
            r.classes = ground::classify(disparity, valid, r.roadProfile, m_fuzzy, cfg.fuzzy, tOf);
        }
        if (cfg.ground.removeRoadFromThreshold) r.obstacleMask.setTo(0, r.classes == ground::kRoad);
        timer.lap(Stage::Classify);
        const ground::ViewGeometry view{disparity.cols, r.focalPx, r.baselineM, r.principalPx.x, cfg.ground.farthestM};
        const auto level = r.roadProfile ? ground::flightLevelOf(r.roadProfile->s0, r.roadProfile->s1, r.principalPx.y, r.focalPx,
                                                                 cfg.ground.disparityNoisePx, r.roadProfile->s2, r.roadProfile->x0)
                                         : std::nullopt;
        r.regions = ground::buildRegions(r.classes, disparity, view, cfg.regions, m.spreadPx, valid, level, r.leftGray);
        if (!m_singleFrameSource) m_gridConfirmation.apply(*r.regions, view, cfg.regions, r.index, r.timestampS);
        timer.lap(Stage::Regions);
    }
    r.obstacles = obstacle::detectObstacles(r.obstacleMask, r.points, r.depth, cfg.obstacle, r.speedMps, r.labels, m.spreadPx, r.focalPx, r.leftGray);
    // A seek or a loop back: ids and motion from another part of the clip mean nothing here (the drone would see one
    // obstacle's id carried onto another, and times since first seen from before the jump).
    const FrameSequence::Step step = m_trackSequence.advance(r.index, r.timestampS);
    if (step == FrameSequence::Step::Restart) m_tracker.reset();
    const double dt = step == FrameSequence::Step::Next && std::isfinite(m_lastTimestamp) ? r.timestampS - m_lastTimestamp : 0.0;
    m_tracker.assign(r.obstacles, cfg.obstacle.trackGateM, dt > 0 ? r.speedMps * dt : 0.0);
    m_lastTimestamp = r.timestampS;
    timer.lap(Stage::Detect);
    r.totalMs = 0;
    for (const auto& st : r.stageTimes) r.totalMs += st.ms;
    return r;
}

}  // namespace parallax::pipeline
