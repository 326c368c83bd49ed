// stereo::rejectSelfOccluded: disparities that see the vehicle's own parts in either view are dropped.
#include <gtest/gtest.h>

#include "stereo/disparity.hpp"

using namespace parallax;
using namespace parallax::stereo;

namespace {

DisparityMap constantMap(cv::Size size, float disparityPx) {
    cv::Mat d(size, CV_32F, cv::Scalar(disparityPx));
    cv::Mat valid(size, CV_8U, cv::Scalar(255));
    return DisparityMap::fromFloat(d, valid, -16, 64);
}

}  // namespace

TEST(SelfOcclusion, DropsPixelsInTheLeftMaskAndThoseWhoseMatchIsInTheRightMask) {
    const cv::Size size(64, 8);
    DisparityMap map = constantMap(size, 10.25f);
    map.disparity16.at<std::int16_t>(0, 0) = kInvalidDisparity;
    map.valid.at<std::uint8_t>(0, 0) = 0;
    cv::Mat left = cv::Mat::zeros(size, CV_8U), right = cv::Mat::zeros(size, CV_8U);
    left(cv::Rect(60, 0, 4, 8)).setTo(255);   // columns 60-63 see the vehicle in the left view
    right(cv::Rect(30, 2, 5, 1)).setTo(255);  // row 2, columns 30-34 in the right view
    const int dropped = rejectSelfOccluded(map, left, right);
    // x - 10.25 to the nearest pixel lies in 30..34 for x = 40..44 (40 - 10.25 = 29.75 -> 30; 45 - 10.25 = 34.75 -> 35).
    EXPECT_EQ(dropped, 4 * 8 + 5);
    for (int y = 0; y < size.height; ++y)
        for (int x = 0; x < size.width; ++x) {
            const bool expectDropped = x >= 60 || (y == 2 && x >= 40 && x <= 44) || (x == 0 && y == 0);
            EXPECT_EQ(map.valid.at<std::uint8_t>(y, x) == 0, expectDropped) << x << "," << y;
            EXPECT_EQ(map.disparity16.at<std::int16_t>(y, x) == kInvalidDisparity, expectDropped) << x << "," << y;
        }
}

TEST(SelfOcclusion, MatchesOutsideTheRightViewAndNegativeDisparitiesAreKept) {
    const cv::Size size(32, 2);
    cv::Mat right = cv::Mat::zeros(size, CV_8U);
    right.col(0).setTo(255);
    right.col(31).setTo(255);
    DisparityMap near = constantMap(size, 5.0f);  // x < 5 match left of the image: kept; x = 5 matches column 0
    EXPECT_EQ(rejectSelfOccluded(near, cv::Mat(), right), 2);
    EXPECT_EQ(near.valid.at<std::uint8_t>(0, 5), 0);
    EXPECT_EQ(near.valid.at<std::uint8_t>(0, 4), 255);
    DisparityMap negative = constantMap(size, -3.0f);  // x = 28 matches column 31; x = 29..31 match beyond the image
    EXPECT_EQ(rejectSelfOccluded(negative, cv::Mat(), right), 2);
    EXPECT_EQ(negative.valid.at<std::uint8_t>(1, 28), 0);
    EXPECT_EQ(negative.valid.at<std::uint8_t>(1, 29), 255);
    DisparityMap untouched = constantMap(size, 5.0f);
    EXPECT_EQ(rejectSelfOccluded(untouched, cv::Mat(), cv::Mat()), 0);
}
