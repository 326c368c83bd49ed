#include "pipeline/pipeline.hpp"

#include <chrono>
#include <cmath>
#include <opencv2/core.hpp>

#include "config/registry.hpp"

namespace parallax::pipeline {
namespace {

class StageTimer {
public:
    explicit StageTimer(std::vector<StageTime>& times) : m_times(times) {}
    void lap(const char* stage) {
        const auto now = std::chrono::steady_clock::now();
        m_times.push_back({stage, std::chrono::duration<double, std::milli>(now - m_last).count()});
        m_last = now;
    }
    double totalMs() const { return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - m_start).count(); }

private:
    std::vector<StageTime>& m_times;
    std::chrono::steady_clock::time_point m_start = std::chrono::steady_clock::now(), m_last = m_start;
};

bool sameCalibration(const calib::StereoCalibration& a, const calib::StereoCalibration& b) {
    auto eq = [](const cv::Mat& x, const cv::Mat& y) { return x.size() == y.size() && (x.empty() || cv::norm(x, y, cv::NORM_INF) == 0); };
    return a.imageSize == b.imageSize && eq(a.K1, b.K1) && eq(a.K2, b.K2) && eq(a.D1, b.D1) && eq(a.D2, b.D2) && eq(a.R, b.R) && eq(a.T, b.T);
}

/// How far the matcher's window spreads a near object's disparity over its outline, in px.
int matchingSpreadPx(const config::PipelineConfig& c, bool fastMode) {
    if (c.mode.enabled) return (fastMode ? c.mode.fastWindow : c.mode.slowWindow) / 2;
    switch (c.stereo.algorithm) {
        case stereo::Algorithm::Sad: return c.sad.window / 2;
        case stereo::Algorithm::Census: return c.shd.window / 2;
        case stereo::Algorithm::Bm: return c.bm.blockSize / 2;
        case stereo::Algorithm::Sgbm: return c.sgbm.blockSize / 2;
    }
    return 0;
}

}  // namespace

Status Pipeline::configure(const config::PipelineConfig& cfg, const calib::StereoCalibration& calibration) {
    calib::Rectifier rectifier = m_rectifier;
    const bool rectifyChanged = !m_rectifier.configured() || !sameCalibration(calibration, m_calibration) ||
                                cfg.rectify.enabled != m_config.rectify.enabled || cfg.rectify.alpha != m_config.rectify.alpha;
    if (rectifyChanged)
        if (Status s = rectifier.configure(calibration, cfg.rectify); !s) return s;
    // With mode switching, two matchers differ only in their window: slow (accurate) and fast.
    auto withWindow = [&](int window) {
        stereo::MatcherSettings s = cfg.matcher();
        s.sad.window = window;
        s.shd.window = window;
        s.bm.blockSize = std::max(5, window);
        s.sgbm.blockSize = std::min(11, window);
        return s;
    };
    auto matcher = stereo::createMatcher(cfg.mode.enabled ? withWindow(cfg.mode.slowWindow) : cfg.matcher());
    if (!matcher) return matcher.status();
    std::unique_ptr<stereo::Matcher> fast;
    if (cfg.mode.enabled) {
        auto f = stereo::createMatcher(withWindow(cfg.mode.fastWindow));
        if (!f) return f.status();
        fast = std::move(*f);
    }
    m_rectifier = std::move(rectifier);
    m_matcher = std::move(*matcher);
    m_fastMatcher = std::move(fast);
    m_calibration = calibration;
    m_config = cfg;
    ++m_generation;
    return Status::ok();
}

SensorInputs sensorInputsAt(const capture::SensorTracks& tracks, double t) {
    SensorInputs in;
    if (auto s = tracks.speedAt(t)) in.speedMps = s->value;
    for (const auto& [id, sample] : tracks.rangeAt(t)) in.ranges.push_back({id, sample.value, t - sample.timeS});
    return in;
}

Result<FrameResult> Pipeline::process(const StereoFrame& frame, const SensorInputs& inputs) {
    if (!m_matcher) return Status::error("pipeline is not configured");
    FrameResult r;
    r.index = frame.index;
    r.timestampS = frame.timestampS;
    r.configGeneration = m_generation;
    r.focalPx = m_rectifier.focalPx();
    r.baselineM = m_rectifier.baselineM();
    StageTimer timer(r.stageTimes);
    const std::string where = "frame " + std::to_string(frame.index) + ": ";
    if (frame.left.size() != frame.right.size()) return Status::error(where + "left and right views differ in size");
    if (Status s = m_rectifier.rectify(frame.left, frame.right, r.rectifiedLeft, r.rectifiedRight); !s)
        return Status::error(where + s.message());
    timer.lap("rectify");
    r.leftGray = stereo::toGray(r.rectifiedLeft);
    r.rightGray = stereo::toGray(r.rectifiedRight);
    timer.lap("grey");

    // Speed: telemetry when it has a finite value, else the manual one. Range: the track, else the manual value.
    r.speedFromTelemetry = std::isfinite(inputs.speedMps);
    r.speedMps = r.speedFromTelemetry ? inputs.speedMps : m_config.threshold.manualSpeedMps;
    std::vector<filter::RangeReading> ranges = inputs.ranges;
    if (ranges.empty() && m_config.cull.manualDistanceM > 0) ranges.push_back({"ultrasonic", m_config.cull.manualDistanceM, 0.0});
    double nearestRange = std::numeric_limits<double>::quiet_NaN();
    for (const auto& rr : ranges)
        if (std::isfinite(rr.distanceM) && rr.distanceM > 0 && rr.ageS >= 0 && rr.ageS <= m_config.cull.maxAgeS)
            nearestRange = std::isfinite(nearestRange) ? std::min(nearestRange, rr.distanceM) : rr.distanceM;

    stereo::Matcher* matcher = m_matcher.get();
    r.matcherMode = "fixed";
    if (m_fastMatcher) {
        const bool fast = m_mode.update(m_config.mode, r.speedMps, nearestRange) == filter::ModeSelector::Mode::Fast;
        r.matcherMode = fast ? "fast" : "slow";
        if (fast) matcher = m_fastMatcher.get();
    }
    if (Status s = matcher->compute(r.leftGray, r.rightGray, r.rawDisparity); !s) return Status::error(where + s.message());
    r.matcherName = matcher->name();
    timer.lap("match");

    // Filters work on float px + mask; the result goes back to the engine's fixed-point form.
    cv::Mat disparity = r.rawDisparity.toFloat();
    cv::Mat valid = r.rawDisparity.valid.clone();
    if (m_config.guided.enabled) filter::guidedFilter(r.leftGray, disparity, valid, m_config.guided.radius, m_config.guided.epsilon);
    if (m_config.opening.enabled) filter::openDisparity(disparity, valid, m_config.opening.size, m_config.opening.shape, m_scratch);
    if (m_config.cull.enabled)
        r.culling = filter::cullWithRangeSensors(disparity, valid, ranges, m_config.cull, r.focalPx, r.baselineM, m_rectifier.principalPoint());
    r.disparity = stereo::DisparityMap::fromFloat(disparity, valid, r.rawDisparity.minDisparity, r.rawDisparity.numDisparities);
    timer.lap("filter");

    obstacle::reproject(disparity, valid, m_rectifier.Q(), r.points, r.depth);
    timer.lap("reproject");
    r.lookaheadM = m_config.threshold.lookahead(r.speedMps);
    r.obstacleMask = obstacle::thresholdDepth(r.depth, r.lookaheadM);
    r.obstacles = obstacle::detectObstacles(r.obstacleMask, r.points, r.depth, m_config.obstacle, r.speedMps, r.labels,
                                            matchingSpreadPx(m_config, matcher == m_fastMatcher.get()), r.focalPx);
    const double dt = std::isfinite(m_lastTimestamp) ? frame.timestampS - m_lastTimestamp : 0.0;
    m_tracker.assign(r.obstacles, m_config.obstacle.trackGateM, dt > 0 ? r.speedMps * dt : 0.0);
    m_lastTimestamp = frame.timestampS;
    timer.lap("detect");
    r.totalMs = timer.totalMs();
    return r;
}

}  // namespace parallax::pipeline
