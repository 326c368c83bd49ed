#pragma once
/// Pipeline: the stages in order (rectify -> grey -> match). configure() rebuilds only what the new
/// config changes; process() is plain and synchronous, so tests and the CLI call it directly.
#include <memory>

#include "base/frame.hpp"

#include "calib/calibration.hpp"
#include "calib/rectifier.hpp"
#include "config/pipeline_config.hpp"
#include "pipeline/frame_result.hpp"
#include "stereo/matcher.hpp"

namespace parallax::pipeline {

class Pipeline {
public:
    /// Applies config and calibration. On failure the previous configuration stays in force.
    Status configure(const config::PipelineConfig& config, const calib::StereoCalibration& calibration);
    Result<FrameResult> process(const StereoFrame& frame);

    const config::PipelineConfig& config() const { return m_config; }
    const calib::Rectifier& rectifier() const { return m_rectifier; }
    std::uint64_t generation() const { return m_generation; }

private:
    config::PipelineConfig m_config;
    calib::StereoCalibration m_calibration;
    calib::Rectifier m_rectifier;
    std::unique_ptr<stereo::Matcher> m_matcher;
    std::uint64_t m_generation = 0;
};

}  // namespace parallax::pipeline
