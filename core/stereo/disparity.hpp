#pragma once
/// The engine's disparity representation, shared by every matcher.
#include <cstdint>
#include <limits>

#include <opencv2/core/mat.hpp>

namespace parallax::stereo {

/// Fixed point: disparity16 = round(d * 16). Left-view disparity d: left (x, y) matches right (x - d, y).
inline constexpr int kDisparityScale = 16;
/// The one invalid value in disparity16 (also marked 0 in the validity mask).
inline constexpr std::int16_t kInvalidDisparity = std::numeric_limits<std::int16_t>::min();

struct DisparityMap {
    cv::Mat disparity16;  ///< CV_16S, 1/16 px; kInvalidDisparity where invalid
    cv::Mat valid;        ///< CV_8U, 255 where disparity16 is valid
    int minDisparity = 0;
    int numDisparities = 0;

    /// Disparity in px as float, +inf where invalid (the Middlebury PFM convention).
    cv::Mat toFloat() const;
    /// 16-bit PNG encoding: d * 16, 0 where invalid (and for d <= 0).
    cv::Mat toPng16() const;
    /// From float px and a mask (non-zero = valid), rounded to 1/16 px.
    static DisparityMap fromFloat(const cv::Mat& disparity, const cv::Mat& valid, int minDisparity, int numDisparities);
};

}  // namespace parallax::stereo
