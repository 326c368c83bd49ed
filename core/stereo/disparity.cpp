#include "stereo/disparity.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/core.hpp>

#include "stereo/stereo_params.hpp"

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

DisparityMap DisparityMap::fromFloat(const cv::Mat& disparity, const cv::Mat& valid, int minDisparity, int numDisparities) {
    DisparityMap m;
    m.minDisparity = minDisparity;
    m.numDisparities = numDisparities;
    m.disparity16.create(disparity.size(), CV_16S);
    m.valid.create(disparity.size(), CV_8U);
    for (int y = 0; y < disparity.rows; ++y) {
        const float* d = disparity.ptr<float>(y);
        const std::uint8_t* v = valid.ptr<std::uint8_t>(y);
        auto* o = m.disparity16.ptr<std::int16_t>(y);
        auto* ov = m.valid.ptr<std::uint8_t>(y);
        for (int x = 0; x < disparity.cols; ++x) {
            const bool ok = v[x] && std::isfinite(d[x]) && std::abs(d[x]) < 2000.f;
            // std::lround (half away from zero) without its libm call: the sum is exact in double and the
            // conversion truncates towards zero, so this is floor(s + 1/2) above zero and ceil(s - 1/2) below.
            const double scaled = static_cast<double>(d[x] * kDisparityScale);
            o[x] = ok ? static_cast<std::int16_t>(static_cast<int>(scaled >= 0 ? scaled + 0.5 : scaled - 0.5)) : kInvalidDisparity;
            ov[x] = ok ? 255 : 0;
        }
    }
    return m;
}

int rejectSelfOccluded(DisparityMap& map, const cv::Mat& leftMask, const cv::Mat& rightMask) {
    const cv::Size size = map.disparity16.size();
    for (const cv::Mat* m : {&leftMask, &rightMask})
        CV_Assert(m->empty() || (m->size() == size && m->type() == CV_8UC1));
    if (leftMask.empty() && rightMask.empty()) return 0;
    int dropped = 0;
    for (int y = 0; y < size.height; ++y) {
        auto* d = map.disparity16.ptr<std::int16_t>(y);
        auto* v = map.valid.ptr<std::uint8_t>(y);
        // A row the masks do not touch is left alone (a vehicle is seldom in more than a band of rows).
        const bool leftRow = !leftMask.empty() && cv::countNonZero(leftMask.row(y)) > 0;
        const bool rightRow = !rightMask.empty() && cv::countNonZero(rightMask.row(y)) > 0;
        if (!leftRow && !rightRow) continue;
        const std::uint8_t* left = leftRow ? leftMask.ptr<std::uint8_t>(y) : nullptr;
        const std::uint8_t* right = rightRow ? rightMask.ptr<std::uint8_t>(y) : nullptr;
        for (int x = 0; x < size.width; ++x) {
            if (d[x] == kInvalidDisparity) continue;
            bool occluded = left && left[x];
            if (!occluded && right) {
                // x - d to the nearest pixel, in 1/16 px: floor((16 x - d16 + 8) / 16).
                const int xr16 = x * kDisparityScale - d[x] + kDisparityScale / 2;
                const int xr = xr16 >= 0 ? xr16 / kDisparityScale : -1;
                occluded = xr >= 0 && xr < size.width && right[xr];
            }
            if (occluded) {
                d[x] = kInvalidDisparity;
                v[x] = 0;
                ++dropped;
            }
        }
    }
    return dropped;
}

int StereoParams::disparitiesFor(double focalBaselinePxM) const {
    int count = numDisparities;
    if (minRangeM > 0 && focalBaselinePxM > 0 && std::isfinite(focalBaselinePxM)) {
        // The largest disparity to search is f B / min range; the count runs from min_disparity up to it.
        const double needed = std::ceil(focalBaselinePxM / minRangeM) - minDisparity + 1;
        if (needed > count) count = needed >= kMaxDisparities ? kMaxDisparities : (static_cast<int>(needed) + 15) / 16 * 16;
    }
    return count;
}

}  // namespace parallax::stereo
