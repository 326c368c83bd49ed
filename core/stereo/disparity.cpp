#include "stereo/disparity.hpp"

#include <limits>

namespace parallax::stereo {

cv::Mat DisparityMap::toFloat() const {
    cv::Mat out(disparity16.size(), CV_32FC1);
    for (int y = 0; y < out.rows; ++y) {
        const auto* d = disparity16.ptr<std::int16_t>(y);
        auto* o = out.ptr<float>(y);
        for (int x = 0; x < out.cols; ++x)
            o[x] = d[x] == kInvalidDisparity ? std::numeric_limits<float>::infinity() : static_cast<float>(d[x]) / kDisparityScale;
    }
    return out;
}

cv::Mat DisparityMap::toPng16() const {
    cv::Mat out(disparity16.size(), CV_16UC1);
    for (int y = 0; y < out.rows; ++y) {
        const auto* d = disparity16.ptr<std::int16_t>(y);
        auto* o = out.ptr<std::uint16_t>(y);
        for (int x = 0; x < out.cols; ++x) o[x] = d[x] == kInvalidDisparity || d[x] <= 0 ? 0 : static_cast<std::uint16_t>(d[x]);
    }
    return out;
}

}  // namespace parallax::stereo
