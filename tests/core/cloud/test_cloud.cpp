// Point clouds for the 3D view: which points are kept, their colours, PCL's voxel downsampling, the files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "cloud/cloud.hpp"
#include "support/test_support.hpp"

using namespace parallax;

namespace {

/// A 40 x 30 point image: a plane at z = 2 m, 1 cm between neighbours, with some missing points.
cv::Mat planePoints() {
    cv::Mat points(30, 40, CV_32FC3);
    for (int y = 0; y < points.rows; ++y)
        for (int x = 0; x < points.cols; ++x) points.at<cv::Vec3f>(y, x) = {0.01f * x, 0.01f * y, 2.0f};
    const float nan = std::numeric_limits<float>::quiet_NaN();
    points.at<cv::Vec3f>(0, 0) = {nan, nan, nan};
    points.at<cv::Vec3f>(0, 1) = {0, 0, 10000.0f};  // reprojectImageTo3D's "missing"
    points.at<cv::Vec3f>(0, 2) = {0, 0, std::numeric_limits<float>::infinity()};
    points.at<cv::Vec3f>(0, 3) = {0, 0, 50.0f};     // beyond maxRangeM
    return points;
}

}  // namespace

TEST(Cloud, KeepsTheValidPointsInRangeWithTheirImageColour) {
    const cv::Mat points = planePoints();
    cv::Mat image(points.size(), CV_8UC3, cv::Scalar(10, 20, 30));  // BGR
    image.at<cv::Vec3b>(29, 39) = {1, 2, 3};
    cloud::CloudOptions options;
    options.voxelLeafM = 0;
    options.maxRangeM = 30;
    const auto c = cloud::buildCloud(points, image, options);
    ASSERT_EQ(c.size(), points.total() - 4);
    EXPECT_EQ(c.back().x, 0.39f);
    EXPECT_EQ(c.back().z, 2.0f);
    EXPECT_EQ(c.back().r, 3);  // RGB out of BGR in
    EXPECT_EQ(c.back().b, 1);
    EXPECT_EQ(c.front().r, 30);
}

TEST(Cloud, DepthColoursAreWarmNearAndCoolFar) {
    const cv::Vec3b nearBgr = cloud::depthColor(0.5f, 20.0f), farBgr = cloud::depthColor(19.5f, 20.0f);
    EXPECT_GT(nearBgr[2], nearBgr[0]);  // red over blue
    EXPECT_GT(farBgr[0], farBgr[2]);    // blue over red
    cloud::CloudOptions options;
    options.voxelLeafM = 0;
    options.colorBy = cloud::ColorBy::Depth;
    const auto c = cloud::buildCloud(planePoints(), cv::Mat(), options);
    ASSERT_FALSE(c.empty());
    const float range = std::sqrt(c[0].x * c[0].x + c[0].y * c[0].y + c[0].z * c[0].z);
    const cv::Vec3b expected = cloud::depthColor(range, options.maxRangeM);
    EXPECT_EQ(c[0].r, expected[2]);
    EXPECT_EQ(c[0].b, expected[0]);
}

TEST(Cloud, VoxelGridKeepsOnePointPerOccupiedVoxelAtTheMean) {
    const cv::Mat points = planePoints();
    cloud::CloudOptions options;
    options.voxelLeafM = 0.1f;  // 10 x 10 points of the 1 cm grid per voxel: 4 x 3 voxels
    const auto c = cloud::buildCloud(points, cv::Mat(points.size(), CV_8UC1, cv::Scalar(100)), options);
    ASSERT_EQ(c.size(), 12u);
    for (const auto& p : c) {
        EXPECT_NEAR(p.z, 2.0f, 1e-5f);
        EXPECT_EQ(p.r, 100);
        // Each voxel's mean lies at the centre of its 10 x 10 block (4.5 cm in), give or take the missing points.
        const float inX = std::fmod(p.x, 0.1f), inY = std::fmod(p.y, 0.1f);
        EXPECT_NEAR(inX, 0.045f, 0.01f);
        EXPECT_NEAR(inY, 0.045f, 0.01f);
    }
}

TEST(Cloud, SavesPcdAndPlyAndRefusesOtherNames) {
    cloud::CloudOptions options;
    options.voxelLeafM = 0;
    const auto c = cloud::buildCloud(planePoints(), cv::Mat(), options);
    const std::filesystem::path dir = test::scratchDir();
    ASSERT_TRUE(cloud::saveCloud(c, (dir / "a.pcd").string()).isOk());
    ASSERT_TRUE(cloud::saveCloud(c, (dir / "a.ply").string()).isOk());
    std::string pcd, ply;
    std::getline(std::ifstream(dir / "a.pcd"), pcd);
    std::getline(std::ifstream(dir / "a.ply"), ply);
    EXPECT_NE(pcd.find(".PCD"), std::string::npos);
    EXPECT_EQ(ply, "ply");
    // Binary payload: 16 bytes per point in PCD (x y z rgb floats) at least.
    EXPECT_GE(std::filesystem::file_size(dir / "a.pcd"), c.size() * 16);
    const Status bad = cloud::saveCloud(c, (dir / "a.txt").string());
    ASSERT_FALSE(bad.isOk());
    EXPECT_NE(bad.message().find("a.txt"), std::string::npos);
    EXPECT_FALSE(cloud::saveCloud({}, (dir / "empty.pcd").string()).isOk());
}
