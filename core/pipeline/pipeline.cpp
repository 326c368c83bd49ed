#include "pipeline/pipeline.hpp"

#include <chrono>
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

}  // namespace

Status Pipeline::configure(const config::PipelineConfig& cfg, const calib::StereoCalibration& calibration) {
    calib::Rectifier rectifier = m_rectifier;
    const bool rectifyChanged = !m_rectifier.configured() || !sameCalibration(calibration, m_calibration) ||
                                cfg.rectify.enabled != m_config.rectify.enabled || cfg.rectify.alpha != m_config.rectify.alpha;
    if (rectifyChanged)
        if (Status s = rectifier.configure(calibration, cfg.rectify); !s) return s;
    auto matcher = stereo::createMatcher(cfg.matcher());
    if (!matcher) return matcher.status();
    m_rectifier = std::move(rectifier);
    m_matcher = std::move(*matcher);
    m_calibration = calibration;
    m_config = cfg;
    ++m_generation;
    return Status::ok();
}

Result<FrameResult> Pipeline::process(const StereoFrame& frame) {
    if (!m_matcher) return Status::error("pipeline is not configured");
    FrameResult r;
    r.index = frame.index;
    r.timestampS = frame.timestampS;
    r.configGeneration = m_generation;
    r.focalPx = m_rectifier.focalPx();
    r.baselineM = m_rectifier.baselineM();
    StageTimer timer(r.stageTimes);
    if (frame.left.size() != frame.right.size())
        return Status::error("frame " + std::to_string(frame.index) + ": left and right views differ in size");
    if (Status s = m_rectifier.rectify(frame.left, frame.right, r.rectifiedLeft, r.rectifiedRight); !s)
        return Status::error("frame " + std::to_string(frame.index) + ": " + s.message());
    timer.lap("rectify");
    r.leftGray = stereo::toGray(r.rectifiedLeft);
    r.rightGray = stereo::toGray(r.rectifiedRight);
    timer.lap("grey");
    if (Status s = m_matcher->compute(r.leftGray, r.rightGray, r.disparity); !s)
        return Status::error("frame " + std::to_string(frame.index) + ": " + s.message());
    timer.lap("match");
    r.matcherName = m_matcher->name();
    r.totalMs = timer.totalMs();
    return r;
}

}  // namespace parallax::pipeline
