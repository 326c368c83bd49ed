#pragma once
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
};

}  // namespace parallax
