#include "eval/score_images.hpp"

#include <cmath>
#include <cstdint>
#include <opencv2/core.hpp>

#include "eval/derived_truth.hpp"
#include "eval/metrics.hpp"
#include "ground/ground.hpp"

namespace parallax::eval {
namespace {

// BGR.
const cv::Vec3b kRight{0, 160, 0}, kNone{255, 64, 0}, kWrong{0, 0, 255};
const cv::Vec3b kRoadAsObstacle{0, 200, 255}, kObstacleRight{160, 160, 0}, kObstacleUnclassed{255, 0, 255};

/// The left image's pixels dimmed to a third, as BGR (a 16-bit view shows its top 8 bits).
cv::Mat dimmedBackground(const cv::Mat& leftGrey) {
    cv::Mat grey = leftGrey;
    if (grey.depth() == CV_16U) leftGrey.convertTo(grey, CV_8U, 1.0 / 256);
    cv::Mat out(grey.size(), CV_8UC3);
    for (int y = 0; y < out.rows; ++y) {
        const std::uint8_t* g = grey.ptr<std::uint8_t>(y);
        auto* o = out.ptr<cv::Vec3b>(y);
        for (int x = 0; x < out.cols; ++x) o[x] = cv::Vec3b::all(static_cast<std::uint8_t>(g[x] / 3));
    }
    return out;
}

}  // namespace

cv::Mat disparityErrorImage(const cv::Mat& disparity, const cv::Mat& groundTruth, const cv::Mat& leftGrey) {
    cv::Mat out = dimmedBackground(leftGrey);
    for (int y = 0; y < out.rows; ++y) {
        const float* d = disparity.ptr<float>(y);
        const float* t = groundTruth.ptr<float>(y);
        auto* o = out.ptr<cv::Vec3b>(y);
        for (int x = 0; x < out.cols; ++x) {
            if (!std::isfinite(t[x])) continue;
            o[x] = !std::isfinite(d[x]) ? kNone : std::abs(d[x] - t[x]) > kBadThresholds[2] ? kWrong : kRight;
        }
    }
    return out;
}

cv::Mat classErrorImage(const cv::Mat& predicted, const cv::Mat& truth, const cv::Mat& leftGrey) {
    cv::Mat out = dimmedBackground(leftGrey);
    for (int y = 0; y < out.rows; ++y) {
        const std::uint8_t* t = truth.ptr<std::uint8_t>(y);
        const std::uint8_t* p = predicted.ptr<std::uint8_t>(y);
        auto* o = out.ptr<cv::Vec3b>(y);
        for (int x = 0; x < out.cols; ++x) {
            if (t[x] == ground::kRoad) o[x] = p[x] == ground::kRoad ? kRight : p[x] == ground::kObstacle ? kRoadAsObstacle : kNone;
            else if (t[x] == ground::kObstacle) o[x] = p[x] == ground::kObstacle ? kObstacleRight : p[x] == ground::kRoad ? kWrong : kObstacleUnclassed;
        }
    }
    return out;
}

}  // namespace parallax::eval
