#include "stereo/disparity_colormap.hpp"

#include <opencv2/imgproc.hpp>

namespace parallax::stereo {

cv::Mat colorizeDisparity(const DisparityMap& d) {
    cv::Mat scaled(d.disparity16.size(), CV_8U);
    const double lo = d.minDisparity * kDisparityScale;
    const double range = std::max(1, d.numDisparities - 1) * kDisparityScale;
    d.disparity16.convertTo(scaled, CV_8U, 255.0 / range, -lo * 255.0 / range);
    cv::Mat colour;
    cv::applyColorMap(scaled, colour, cv::COLORMAP_TURBO);
    colour.setTo(cv::Scalar::all(0), d.valid == 0);
    return colour;
}

}  // namespace parallax::stereo
