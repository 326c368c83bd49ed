#pragma once
/// How a 16-bit grey image's levels map onto 8-bit ones.
#include <opencv2/core.hpp>

namespace parallax {

/// 255 / (2^bits - 1) for a one-channel 16-bit image: cameras deliver 10- and 12-bit samples in 16-bit words, so the
/// bits are judged from its brightest pixel (10 below 1024, 12 below 4096, else 16), never fewer than `fewestBits`
/// (12 where reading a dark 12-bit frame as 10 bits would overstate its steps on the unsafe side).
inline double eightBitScaleOf(const cv::Mat& grey16, int fewestBits = 10) {
    double brightest = 0;
    cv::minMaxLoc(grey16, nullptr, &brightest);
    const int judged = brightest < 1024 ? 10 : brightest < 4096 ? 12 : 16;
    const int bits = judged < fewestBits ? fewestBits : judged;
    return 255.0 / ((1 << bits) - 1);
}

/// Whether `grey` is a one-channel 8- or 16-bit image of `size`: what the image-judged rules (an edge, a contrast)
/// can read; without one they leave their judgement out.
inline bool usableGreyImage(const cv::Mat& grey, cv::Size size) {
    return !grey.empty() && grey.channels() == 1 && (grey.depth() == CV_8U || grey.depth() == CV_16U) && grey.size() == size;
}

}  // namespace parallax
