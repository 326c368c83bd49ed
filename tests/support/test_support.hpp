#pragma once
/// Helpers shared by the tests: where ../shared/data is, scratch folders.
#include <string>

#include <opencv2/core/mat.hpp>

namespace parallax::test {

/// ../shared/data; empty when absent (tests then GTEST_SKIP with a message).
std::string sharedData();
/// sharedData()/relative, or empty when that file or folder is absent.
std::string sharedFile(const std::string& relative);
/// A fresh, empty scratch folder unique to the calling test.
std::string scratchDir();
/// A UDP port on 127.0.0.1 that was free a moment ago (for a listener the test then binds); -1 if none.
int freeLoopbackUdpPort();

/// The nearest obstacle surface in columns [u1, u2) of a rendered frame (clipped to the image): the largest
/// exact disparity (CV_32F) of obstacle pixels (objectId > 0) at or above minDisparity, and how many there are.
struct NearestSurface {
    float disparity = 0;
    int pixels = 0;
};
NearestSurface nearestObstacle(const cv::Mat& disparity, const cv::Mat& objectId, int u1, int u2, double minDisparity);
/// The same over the pixels of one truth class (CV_8U, a rendered frame's truthClass), e.g. sim::kTruthObstacle.
NearestSurface nearestOfClass(const cv::Mat& disparity, const cv::Mat& truthClass, int truthClassValue, int u1, int u2, double minDisparity);

}  // namespace parallax::test

#define PARALLAX_REQUIRE_SHARED(var, relative)                                                          \
    const std::string var = ::parallax::test::sharedFile(relative);                                     \
    if (var.empty()) GTEST_SKIP() << "shared data " << (relative) << " not found beside the checkout (../shared/data)"
