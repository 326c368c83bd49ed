#pragma once
/// Pipeline: the stages in order (rectify -> grey -> match). configure() rebuilds only what the new
/// config changes; process() is plain and synchronous, so tests and the CLI call it directly.
#include <memory>

#include "base/frame.hpp"
#include "capture/sensor_tracks.hpp"
#include <limits>

#include "calib/calibration.hpp"
#include "calib/rectifier.hpp"
#include "config/pipeline_config.hpp"
#include "pipeline/frame_result.hpp"
#include "stereo/matcher.hpp"

namespace parallax::pipeline {

/// What the drone's other sensors say at the frame's time.
struct SensorInputs {
    double speedMps = std::numeric_limits<double>::quiet_NaN();  ///< NaN: no telemetry (threshold.manual_speed_mps is used)
    std::vector<filter::RangeReading> ranges;                    ///< empty: no track (cull.manual_distance_m is used)
};

/// Sensor inputs at time t from a clip's tracks (readings carry their age).
SensorInputs sensorInputsAt(const capture::SensorTracks& tracks, double t);

class Pipeline {
public:
    /// Applies config and calibration. On failure the previous configuration stays in force.
    Status configure(const config::PipelineConfig& config, const calib::StereoCalibration& calibration);
    Result<FrameResult> process(const StereoFrame& frame, const SensorInputs& inputs = {});

    const config::PipelineConfig& config() const { return m_config; }
    const calib::Rectifier& rectifier() const { return m_rectifier; }
    std::uint64_t generation() const { return m_generation; }

private:
    config::PipelineConfig m_config;
    calib::StereoCalibration m_calibration;
    calib::Rectifier m_rectifier;
    std::unique_ptr<stereo::Matcher> m_matcher;      ///< fixed mode, or the slow one
    std::unique_ptr<stereo::Matcher> m_fastMatcher;  ///< mode.enabled only
    filter::ModeSelector m_mode;
    obstacle::ObstacleTracker m_tracker;
    double m_lastTimestamp = std::numeric_limits<double>::quiet_NaN();
    cv::Mat m_scratch;
    std::uint64_t m_generation = 0;
};

}  // namespace parallax::pipeline
