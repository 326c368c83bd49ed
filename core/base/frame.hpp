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

/// A frame whose source does not know when it was captured is taken as captured now (when it was read).
inline void stampCaptureIfUnknown(StereoFrame& f) {
    if (f.captureNs == 0) f.captureNs = steadyNowNs();
}

/// Milliseconds from a steady-clock time (captureNs) to now.
inline double msSince(std::int64_t steadyNs) { return static_cast<double>(steadyNowNs() - steadyNs) / 1e6; }

}  // namespace parallax
