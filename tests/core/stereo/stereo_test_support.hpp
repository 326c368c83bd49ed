#pragma once
/// Inputs and comparisons shared by the matcher tests (local and semi-global).
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <utility>

#include "stereo/disparity.hpp"

namespace parallax::test {

/// A textured pair with a known shift (plus noise), so matching is meaningful, at an odd size.
inline std::pair<cv::Mat, cv::Mat> shiftedPair(cv::Size size, int shift, int seed, int type = CV_8UC1, int maxValue = 255) {
    cv::RNG rng(static_cast<std::uint64_t>(seed));
    cv::Mat base(size.height, size.width + shift + 8, CV_32F);
    rng.fill(base, cv::RNG::UNIFORM, 0, maxValue);
    cv::GaussianBlur(base, base, {5, 5}, 1.2);
    cv::Mat noiseL(size, CV_32F), noiseR(size, CV_32F);
    rng.fill(noiseL, cv::RNG::NORMAL, 0, maxValue / 60.0);
    rng.fill(noiseR, cv::RNG::NORMAL, 0, maxValue / 60.0);
    // left(x) = base(x), right(x) = base(x + shift): left (x, y) matches right (x - shift, y).
    cv::Mat l = base(cv::Rect(0, 0, size.width, size.height)) + noiseL;
    cv::Mat r = base(cv::Rect(shift, 0, size.width, size.height)) + noiseR;
    cv::Mat l2, r2;
    l.convertTo(l2, type);
    r.convertTo(r2, type);
    return {l2, r2};
}

/// shiftedPair with a patch clipped at `white` and one at 0 seen by both views (at the pair's shift), each larger than
/// any window the tests use; `whiteCentre` and `blackCentre` are their centres in the left view.
struct ClippedPair {
    cv::Mat left, right;
    cv::Point whiteCentre, blackCentre;
};
inline ClippedPair clippedPair(cv::Size size, int shift, int seed, int type = CV_8UC1, int maxValue = 255) {
    auto [l, r] = shiftedPair(size, shift, seed, type, maxValue);
    const cv::Size patch(size.width / 4, size.height / 3);
    const cv::Point white(size.width / 2, size.height / 8), black(size.width / 2, size.height / 2 + size.height / 8);
    for (const auto& [at, value] : {std::pair{white, maxValue}, std::pair{black, 0}}) {
        l(cv::Rect(at, patch)).setTo(value);
        r(cv::Rect(at - cv::Point(shift, 0), patch)).setTo(value);
    }
    return {l, r, white + cv::Point(patch.width / 2, patch.height / 2), black + cv::Point(patch.width / 2, patch.height / 2)};
}

/// Pixels of a 1/16 px disparity image (CV_16S) that hold a disparity.
inline int countValid(const cv::Mat& disparity16) { return cv::countNonZero(disparity16 != stereo::kInvalidDisparity); }

/// Number of differing pixels; prints the first one.
inline int differences(const cv::Mat& fast, const cv::Mat& ref, const std::string& what) {
    int n = 0;
    for (int y = 0; y < ref.rows; ++y)
        for (int x = 0; x < ref.cols; ++x)
            if (fast.at<std::int16_t>(y, x) != ref.at<std::int16_t>(y, x)) {
                if (n == 0)
                    ADD_FAILURE() << what << ": first difference at (" << x << ", " << y << "): fast " << fast.at<std::int16_t>(y, x)
                                  << ", reference " << ref.at<std::int16_t>(y, x);
                ++n;
            }
    return n;
}

}  // namespace parallax::test
