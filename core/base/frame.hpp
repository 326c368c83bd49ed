#pragma once
#include <chrono>
#include <cstdint>
#include <opencv2/core/mat.hpp>

namespace parallax {

/// One synchronized stereo pair as delivered by a source (not yet rectified). Images are 8-bit
/// or 16-bit, grey or BGR, exactly as the source decoded them.
struct StereoFrame {
    cv::Mat left;
    cv::Mat right;
    double timestampS = 0.0;  ///< seconds since the start of the clip or stream
    std::int64_t index = 0;   ///< 0-based frame number within the source
    /// When the light was captured, on this process's steady clock (CLOCK_MONOTONIC on Linux), in ns: the
    /// driver's buffer timestamp for V4L2, the release time of a paced recording; 0 = not known (the engine
    /// then takes the time the frame was read). The start of the glass-to-MAVLink latency.
    std::int64_t captureNs = 0;
};

/// The steady clock in the unit of StereoFrame::captureNs.
inline std::int64_t steadyNowNs() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace parallax
