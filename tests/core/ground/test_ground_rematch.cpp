#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "ground/ground.hpp"
#include "ground/ground_rematch.hpp"
#include "sim/scene.hpp"

using namespace parallax;

namespace {

/// A rendered frame as the matcher would leave it if it had matched nothing: every pixel unmatched, and the road
/// profile fitted to the frame's exact disparity (what the rematch starts from).
struct Unmatched {
    sim::Scene scene;
    sim::RenderedPair pair;
    cv::Mat leftGray, rightGray, disparity, valid;
    ground::RoadProfile profile;
    double tOf = 0;
};

Unmatched unmatchedFrame(sim::SceneKind kind, bool realCamera, int frame) {
    Unmatched u;
    sim::SceneSpec spec;
    spec.scene = kind;
    if (realCamera) spec.camera = sim::CameraEffects::realistic();
    u.scene = sim::makeScene(spec);
    u.pair = sim::renderFrame(u.scene, frame);
    cv::cvtColor(u.pair.left, u.leftGray, cv::COLOR_BGR2GRAY);
    cv::cvtColor(u.pair.right, u.rightGray, cv::COLOR_BGR2GRAY);
    const cv::Mat exact = u.pair.disparity;
    const cv::Mat exactValid = exact > 0;
    const auto profile = ground::fitRoadProfile(ground::vDisparity(exact, exactValid, 63), exact, exactValid,
                                                ground::GroundParams{}, spec.baselineM);
    EXPECT_TRUE(profile.has_value());
    if (profile) u.profile = *profile;
    u.disparity = cv::Mat(exact.size(), CV_32F, cv::Scalar(0));
    u.valid = cv::Mat(exact.size(), CV_8U, cv::Scalar(0));
    u.tOf = spec.focalPx * spec.baselineM / 20.0;
    return u;
}

ground::GroundParams rematchOn() {
    ground::GroundParams p;
    p.rematch = true;
    p.rematchDistinctPct = 90;
    return p;
}

/// Counts over the frame's pixels: ground the rematch could reach (its exact disparity at least tOf and the right
/// view seeing it), of it matched and matched within 1 px; obstacles clearly above the road band (twice its height:
/// nearer the band the ground and an obstacle differ by a fraction of a pixel far off), and of them matched, beyond
/// the window's reach of the ground (9 px: census radius 4 plus sum radius 5) and within it. A window that straddles
/// an obstacle's foot or a pole thinner than itself is mostly ground, and matches as ground.
struct Outcome {
    int ground = 0, groundMatched = 0, groundWithin1Px = 0, bottomRowsGround = 0, bottomRowsMatched = 0;
    int obstacle = 0, obstacleMatched = 0, besideGround = 0, besideGroundMatched = 0;
};

Outcome judge(const Unmatched& u, const ground::GroundParams& p) {
    Outcome o;
    cv::Mat distanceToGround;
    cv::distanceTransform(u.pair.truthClass != sim::kTruthGround, distanceToGround, cv::DIST_C, 3);
    for (int y = 0; y < u.disparity.rows; ++y)
        for (int x = 0; x < u.disparity.cols; ++x) {
            const float exact = u.pair.disparity.at<float>(y, x);
            const bool matched = u.valid.at<std::uint8_t>(y, x);
            const bool bottom = y >= u.disparity.rows - 5;
            if (u.pair.truthClass.at<std::uint8_t>(y, x) == sim::kTruthGround) {
                if (!(exact >= u.tOf) || x - exact - 12 < 0) continue;
                ++o.ground;
                o.groundMatched += matched;
                o.groundWithin1Px += matched && std::abs(u.disparity.at<float>(y, x) - exact) <= 1.0f;
                o.bottomRowsGround += bottom;
                o.bottomRowsMatched += bottom && matched;
            } else if (u.pair.truthClass.at<std::uint8_t>(y, x) == sim::kTruthObstacle && exact > 0 &&
                       ground::heightAboveGround(u.profile, y, x, exact, u.scene.spec.baselineM) > 2 * p.roadHeightM) {
                const bool beside = distanceToGround.at<float>(y, x) <= 9;
                o.obstacle += !beside;
                o.obstacleMatched += !beside && matched;
                o.besideGround += beside;
                o.besideGroundMatched += beside && matched;
            }
        }
    return o;
}

}  // namespace

TEST(GroundRematch, MatchesATexturedGroundAlongItsProfileDownToTheBottomRow) {
    for (const bool real : {false, true}) {
        SCOPED_TRACE(real ? "real camera" : "ideal camera");
        Unmatched u = unmatchedFrame(sim::SceneKind::Field, real, 20);
        const ground::GroundParams p = rematchOn();
        const auto count =
            ground::rematchGround(u.leftGray, u.rightGray, u.profile, u.tOf, 47, u.scene.spec.baselineM, p, u.disparity, u.valid);
        const Outcome o = judge(u, p);
        ASSERT_GT(o.ground, 10000);
        EXPECT_EQ(count.accepted, cv::countNonZero(u.valid));
        EXPECT_EQ(count.accepted, cv::countNonZero(count.matched));
        // The grass matches along the profile nearly everywhere, and where it is matched it is right.
        EXPECT_GT(o.groundMatched, 0.85 * o.ground) << o.groundMatched << " of " << o.ground;
        EXPECT_GT(o.groundWithin1Px, 0.97 * o.groundMatched) << o.groundWithin1Px << " of " << o.groundMatched;
        // The bottom rows, which a matcher's window cannot reach, are matched too.
        ASSERT_GT(o.bottomRowsGround, 500);
        EXPECT_GT(o.bottomRowsMatched, 0.85 * o.bottomRowsGround) << o.bottomRowsMatched << " of " << o.bottomRowsGround;
        // Obstacles standing above the ground face the camera: the sheared window does not match them.
        ASSERT_GT(o.obstacle, 1000);
        EXPECT_LT(o.obstacleMatched, 0.003 * o.obstacle) << o.obstacleMatched << " of " << o.obstacle;
        EXPECT_LT(o.besideGroundMatched, 0.1 * o.besideGround) << o.besideGroundMatched << " of " << o.besideGround;
    }
}

TEST(GroundRematch, LeavesPlainWallsAndObjectsUnmatched) {
    // The room's walls are nearly plain: whatever matches along the floor's profile there matches as well 3 px off.
    for (const bool real : {false, true}) {
        SCOPED_TRACE(real ? "real camera" : "ideal camera");
        Unmatched u = unmatchedFrame(sim::SceneKind::Room, real, 20);
        const ground::GroundParams p = rematchOn();
        ground::rematchGround(u.leftGray, u.rightGray, u.profile, u.tOf, 47, u.scene.spec.baselineM, p, u.disparity, u.valid);
        const Outcome o = judge(u, p);
        ASSERT_GT(o.obstacle, 5000);
        EXPECT_LT(o.obstacleMatched, 0.003 * o.obstacle) << o.obstacleMatched << " of " << o.obstacle;
        EXPECT_LT(o.besideGroundMatched, 0.1 * o.besideGround) << o.besideGroundMatched << " of " << o.besideGround;
        EXPECT_GT(o.groundWithin1Px, 0.95 * o.groundMatched) << o.groundWithin1Px << " of " << o.groundMatched;
    }
}

TEST(GroundRematch, KeepsWhatTheMatcherMatchedAndNeedsARisingProfile) {
    Unmatched u = unmatchedFrame(sim::SceneKind::Field, false, 20);
    const ground::GroundParams p = rematchOn();
    // A pixel the matcher matched keeps its disparity, whatever the ground says.
    const int row = u.disparity.rows - 20, column = u.disparity.cols / 2;
    u.disparity.at<float>(row, column) = 3.25f;
    u.valid.at<std::uint8_t>(row, column) = 1;
    ground::rematchGround(u.leftGray, u.rightGray, u.profile, u.tOf, 47, u.scene.spec.baselineM, p, u.disparity, u.valid);
    EXPECT_EQ(u.disparity.at<float>(row, column), 3.25f);
    // A profile that does not rise with the rows describes no ground to match along.
    Unmatched flat = unmatchedFrame(sim::SceneKind::Field, false, 20);
    ground::RoadProfile level = flat.profile;
    level.s1 = 0;
    const auto count = ground::rematchGround(flat.leftGray, flat.rightGray, level, flat.tOf, 47, flat.scene.spec.baselineM, p,
                                             flat.disparity, flat.valid);
    EXPECT_EQ(count.accepted, 0);
    EXPECT_EQ(cv::countNonZero(flat.valid), 0);
    // Nor does one that is not a number (a broken fit must not reach the rounding).
    ground::RoadProfile broken = flat.profile;
    broken.s0 = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(ground::rematchGround(flat.leftGray, flat.rightGray, broken, flat.tOf, 47, flat.scene.spec.baselineM, p, flat.disparity, flat.valid)
                  .accepted,
              0);
    EXPECT_EQ(cv::countNonZero(flat.valid), 0);
}
