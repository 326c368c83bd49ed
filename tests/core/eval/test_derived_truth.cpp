// Truth derived from a ground-truth disparity: a level ground seen from 1.5 m and a box 8 m ahead, built by hand.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "eval/derived_truth.hpp"
#include "ground/ground.hpp"

using namespace parallax;

namespace {
constexpr double kF = 500, kB = 0.1, kCx = 160, kCy = 120, kHeight = 1.5, kBoxZ = 8;
constexpr int kW = 320, kH = 240, kBoxU1 = 140, kBoxU2 = 180;

/// The ground below the horizon (d = B (v - cy) / h) and a box 1 m tall at 8 m over columns [140, 180).
cv::Mat scene(bool withBox = true) {
    cv::Mat d(kH, kW, CV_32F, cv::Scalar(std::numeric_limits<float>::infinity()));
    for (int v = static_cast<int>(kCy) + 2; v < kH; ++v) d.row(v).setTo(kB * (v - kCy) / kHeight);
    if (withBox) {
        const int top = static_cast<int>(kCy + kF * (kHeight - 1.0) / kBoxZ), bottom = static_cast<int>(kCy + kF * kHeight / kBoxZ);
        d(cv::Range(top, bottom), cv::Range(kBoxU1, kBoxU2)).setTo(kF * kB / kBoxZ);
    }
    return d;
}
ground::ViewGeometry view() { return {kW, kF, kB, kCx, 20.0}; }
}  // namespace

TEST(DerivedTruth, FitsTheGroundAndClassesTheBoxAsObstacle) {
    const auto truth = eval::deriveTruth(scene(), view(), kCy, {}, {});
    ASSERT_TRUE(truth.isOk()) << truth.error();
    EXPECT_NEAR(truth->plane.offset, kHeight, 0.01);  // the camera's height above the ground
    EXPECT_NEAR(truth->plane.normal[1], -1.0, 1e-3);
    EXPECT_EQ(truth->classes.at<std::uint8_t>(200, 60), ground::kRoad);
    EXPECT_EQ(truth->classes.at<std::uint8_t>(170, 160), ground::kObstacle);  // the box, 0.6 m above the ground
    EXPECT_EQ(truth->classes.at<std::uint8_t>(50, 60), eval::kNoTruth);      // the sky has no truth
    EXPECT_GT(cv::countNonZero(truth->classes == ground::kObstacle), 1000);
    // The sectors ahead hold the box's distance; the truth's own classes score perfectly.
    const auto& sectors = truth->regions.sectorsCm;
    ASSERT_NE(sectors[0], ground::kSectorUnknown);
    EXPECT_NEAR(sectors[0], 100 * kBoxZ, 30);
    const auto perfect = eval::scoreClasses(truth->classes, truth->classes);
    EXPECT_DOUBLE_EQ(perfect.groundRecall, 1.0);
    EXPECT_DOUBLE_EQ(perfect.obstaclePrecision, 1.0);
    const auto same = eval::sectorError(sectors, sectors, truth->regions.maxDistanceCm);
    EXPECT_GT(same.compared, 0);
    EXPECT_GT(same.truthBlocked, 0);
    EXPECT_DOUBLE_EQ(same.medianPct, 0.0);
    EXPECT_DOUBLE_EQ(same.freeWhereBlocked, 0.0);
}

TEST(DerivedTruth, ScoresWhatAPipelineGotWrong) {
    const auto truth = eval::deriveTruth(scene(), view(), kCy, {}, {});
    ASSERT_TRUE(truth.isOk()) << truth.error();
    // Everything called road: the box is missed (obstacle recall 0) and road precision drops below 1.
    const cv::Mat allRoad(truth->classes.size(), CV_8U, cv::Scalar(ground::kRoad));
    const auto scores = eval::scoreClasses(allRoad, truth->classes);
    EXPECT_DOUBLE_EQ(scores.groundRecall, 1.0);
    EXPECT_LT(scores.groundPrecision, 0.99);
    EXPECT_DOUBLE_EQ(scores.obstacleRecall, 0.0);
    // Every sector sent free: each sector the truth has blocked is flown into.
    ground::SectorsCm free{};
    free.fill(static_cast<std::uint16_t>(truth->regions.maxDistanceCm + 1));
    const auto error = eval::sectorError(free, truth->regions.sectorsCm, truth->regions.maxDistanceCm);
    EXPECT_DOUBLE_EQ(error.freeWhereBlocked, 1.0);
    // The error in % of z_f (2000 cm): a box at 8 m sent at 10 m is 10 %; one sent free is 60 %.
    ground::SectorsCm truthOne{}, sentOne{};
    truthOne.fill(ground::kSectorUnknown);
    sentOne.fill(ground::kSectorUnknown);
    truthOne[0] = 800, truthOne[1] = 800;
    sentOne[0] = 1000, sentOne[1] = 2001;
    const auto two = eval::sectorError(sentOne, truthOne, 2000);
    EXPECT_EQ(two.compared, 2);
    EXPECT_DOUBLE_EQ(two.p95Pct, 60.0);
    EXPECT_DOUBLE_EQ(two.freeWhereBlocked, 0.5);
    // Sent unknown is never counted free.
    ground::SectorsCm unknown{};
    unknown.fill(ground::kSectorUnknown);
    const auto none = eval::sectorError(unknown, truth->regions.sectorsCm, truth->regions.maxDistanceCm);
    EXPECT_EQ(none.sentUnknown, none.compared);
    EXPECT_DOUBLE_EQ(none.freeWhereBlocked, 0.0);
}

TEST(DerivedTruth, RefusesTooLittleTruthOrNoLevelGround) {
    cv::Mat empty(kH, kW, CV_32F, cv::Scalar(0));
    const auto none = eval::deriveTruth(empty, view(), kCy, {}, {});
    ASSERT_FALSE(none.isOk());
    EXPECT_NE(none.error().find("50 needed"), std::string::npos) << none.error();
    // A wall facing the camera fills the lower half: no plane within 30 deg of level.
    cv::Mat wall(kH, kW, CV_32F, cv::Scalar(5.0f));
    const auto tilted = eval::deriveTruth(wall, view(), kCy, {}, {});
    EXPECT_FALSE(tilted.isOk());
}

TEST(DerivedTruth, KnownClassesReplaceTheHeightTest) {
    // A pavement 0.4 m above the ground over columns [0, 60): by height it is obstacle, by the renderer's classes
    // ground; the box stays obstacle either way.
    cv::Mat d = scene();
    const double pavement = 0.4;
    for (int v = static_cast<int>(kCy) + 2; v < kH; ++v) d(cv::Range(v, v + 1), cv::Range(0, 60)).setTo(kB * (v - kCy) / (kHeight - pavement));
    const auto byHeight = eval::deriveTruth(d, view(), kCy, {}, {});
    ASSERT_TRUE(byHeight.isOk()) << byHeight.error();
    EXPECT_EQ(byHeight->classes.at<std::uint8_t>(200, 30), ground::kObstacle);
    cv::Mat known(d.size(), CV_8U, cv::Scalar(ground::kRoad));
    const int top = static_cast<int>(kCy + kF * (kHeight - 1.0) / kBoxZ), bottom = static_cast<int>(kCy + kF * kHeight / kBoxZ);
    known(cv::Range(top, bottom), cv::Range(kBoxU1, kBoxU2)).setTo(ground::kObstacle);
    const auto byClasses = eval::deriveTruth(d, view(), kCy, {}, {}, known);
    ASSERT_TRUE(byClasses.isOk()) << byClasses.error();
    EXPECT_EQ(byClasses->classes.at<std::uint8_t>(200, 30), ground::kRoad);
    EXPECT_EQ(byClasses->classes.at<std::uint8_t>(170, 160), ground::kObstacle);
    EXPECT_EQ(byClasses->classes.at<std::uint8_t>(50, 60), eval::kNoTruth);  // classes do not make truth where no disparity is
    EXPECT_NEAR(byClasses->regions.sectorsCm[0], 100 * kBoxZ, 30);
    EXPECT_FALSE(eval::deriveTruth(d, view(), kCy, {}, {}, cv::Mat(10, 10, CV_8U, cv::Scalar(1))).isOk()) << "a size mismatch is refused";
}
