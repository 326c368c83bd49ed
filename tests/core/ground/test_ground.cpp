#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <opencv2/core.hpp>

#include "ground/ground.hpp"
#include "ground/regions.hpp"
#include "sim/scene.hpp"
#include "support/groundless_scene.hpp"
#include "support/test_support.hpp"

using namespace parallax;

namespace {

/// Exact disparity of a frame of the default scene (or of a scene without ground).
void exactFrame(bool withGround, cv::Mat& d, cv::Mat& valid, cv::Mat& ids, sim::Scene& scene) {
    scene = sim::makeScene(sim::SceneSpec{});
    scene.spec.ground = withGround;
    const sim::RenderedPair r = sim::renderFrame(scene, 30);
    d = r.disparity.clone();
    valid = r.disparity > 0;
    ids = r.objectId.clone();
}

/// The design's a1_K = 8 px assumes a steep ground line; this camera's grows by B / h = 0.08 px per row, so the
/// distance to the profile is scaled the same way (1 px here covers what 8 px cover there).
ground::FuzzyParams sceneFuzzy() {
    ground::FuzzyParams f;
    f.a1Max = 1.0;
    return f;
}

/// The exact-disparity frame with ground, classified with the scene-scaled fuzzy sets and z_f = 20 m.
cv::Mat exactClasses(cv::Mat& d, cv::Mat& valid, cv::Mat& ids, sim::Scene& scene) {
    exactFrame(true, d, valid, ids, scene);
    const auto profile = ground::fitRoadProfile(ground::vDisparity(d, valid, 63), d, valid, ground::GroundParams{});
    EXPECT_TRUE(profile.has_value());
    ground::FuzzyRoadTable t;
    t.build(sceneFuzzy(), 64, d.rows);
    return ground::classify(d, valid, profile, t, sceneFuzzy(), scene.spec.focalPx * scene.spec.baselineM / 20.0);
}

}  // namespace

TEST(Fuzzy, MembershipsMatchHandValues) {
    using T = ground::FuzzyRoadTable;
    // K = 5 on [0, 8]: critical points 0, 2, 4, 6, 8.
    EXPECT_DOUBLE_EQ(T::membership(0.0, 0, 5, 8.0), 1.0);
    EXPECT_DOUBLE_EQ(T::membership(1.0, 0, 5, 8.0), 0.5);
    EXPECT_DOUBLE_EQ(T::membership(1.0, 1, 5, 8.0), 0.5);
    EXPECT_DOUBLE_EQ(T::membership(3.0, 2, 5, 8.0), 0.5);
    EXPECT_DOUBLE_EQ(T::membership(20.0, 4, 5, 8.0), 1.0);  // right shoulder
    EXPECT_DOUBLE_EQ(T::membership(7.0, 4, 5, 8.0), 0.5);
    EXPECT_DOUBLE_EQ(T::membership(5.0, 0, 5, 8.0), 0.0);
}

TEST(Fuzzy, DefuzzifiedValuesMatchHandComputation) {
    using T = ground::FuzzyRoadTable;
    // a1 = 0, a2 = 0: only rule (1,1) fires, fully, with G^5 (centre 1, left foot 0.75, clipped at 1):
    // the centroid of the triangle's left half is 1 - 0.25 / 3.
    EXPECT_NEAR(T::infer(0, 0, 5, 8, 160), 1.0 - 0.25 / 3, 2e-3);
    // Far from the profile and high up: only G^1 (centre 0, right foot 0.25): centroid 0.25 / 3.
    EXPECT_NEAR(T::infer(100, 1000, 5, 8, 160), 0.25 / 3, 2e-3);
    // a1 = 1 (half A1, half A2), a2 = 0: G^5 and G^4 both clipped at 0.5. Aggregated: a ramp 0 -> 0.5 over
    // [0.5, 0.625], then 0.5 up to 1. Centroid: (0.03125 * 0.58333 + 0.1875 * 0.8125) / 0.21875 = 0.77976.
    EXPECT_NEAR(T::infer(1, 0, 5, 8, 160), 0.77976, 2e-3);
    // The trend the rule table encodes: nearer to the profile and lower in the image is more road-like.
    EXPECT_GT(T::infer(0, 0, 5, 8, 160), T::infer(4, 0, 5, 8, 160));
    EXPECT_GT(T::infer(4, 0, 5, 8, 160), T::infer(8, 0, 5, 8, 160));
    EXPECT_GT(T::infer(0, 0, 5, 8, 160), T::infer(0, 80, 5, 8, 160));
    EXPECT_GT(T::infer(0, 80, 5, 8, 160), T::infer(0, 160, 5, 8, 160));
}

TEST(Fuzzy, TableHoldsTheInferenceAndIsRebuiltOnlyOnChange) {
    ground::FuzzyRoadTable t;
    ground::FuzzyParams p;
    t.build(p, 32, 240);
    EXPECT_EQ(t.table().size(), cv::Size(32 * ground::FuzzyRoadTable::kA1Steps, 240));
    EXPECT_NEAR(t.g(3, 17), ground::FuzzyRoadTable::infer(3, 17, 5, 8.0, 160.0), 1e-6);
    EXPECT_NEAR(t.g(2.25, 17), ground::FuzzyRoadTable::infer(2.25, 17, 5, 8.0, 160.0), 1e-6);
    const float* before = t.table().ptr<float>(0);
    t.build(p, 32, 240);
    EXPECT_EQ(t.table().ptr<float>(0), before);  // same parameters: kept
    p.sets = 3;
    t.build(p, 32, 240);
    EXPECT_NEAR(t.g(3, 17), ground::FuzzyRoadTable::infer(3, 17, 3, 8.0, 160.0), 1e-6);
}

TEST(Fuzzy, SaturatedPartOfTheTableEqualsTheInference) {
    // Only the corner up to a1_K, a2_K is inferred; the copied rest must still be what infer() says.
    ground::FuzzyRoadTable t;
    ground::FuzzyParams p;
    p.a1Max = 3.0;
    p.a2Fraction = 0.5;
    t.build(p, 40, 120);
    for (int a2 = 0; a2 < 120; a2 += 7)
        for (int i = 0; i < t.table().cols; i += 5)
            ASSERT_NEAR(t.table().at<float>(a2, i), ground::FuzzyRoadTable::infer(i / 4.0, a2, 5, 3.0, 60.0), 1e-6) << a2 << " " << i;
}

TEST(RoadProfile, MatchesTheAnalyticGroundLine) {
    cv::Mat d, valid, ids;
    sim::Scene scene;
    exactFrame(true, d, valid, ids, scene);
    const auto& s = scene.spec;
    // Ground y = h below the camera: d = f B / Z = B (v - cy) / h.
    const double s1 = s.baselineM / s.cameraHeightM, s0 = -s.baselineM * (s.height - 1) / 2.0 / s.cameraHeightM;
    const cv::Mat v = ground::vDisparity(d, valid, 63);
    const auto profile = ground::fitRoadProfile(v, d, valid, ground::GroundParams{});
    ASSERT_TRUE(profile.has_value());
    EXPECT_NEAR(profile->s1, s1, 0.02 * s1) << "s0 " << profile->s0;
    EXPECT_NEAR(profile->s0, s0, 0.02 * std::abs(s0));
}

TEST(UDisparity, CountsEachColumnsValidPixelsAndShowsAnObstacleAsARowSegment) {
    // U-disparity is the column-wise histogram: each column's counts sum to its valid pixels, and an obstacle
    // facing the camera is a horizontal segment at its disparity over the columns it covers.
    cv::Mat d(60, 80, CV_32F, cv::Scalar(2.0f)), valid(60, 80, CV_8U, cv::Scalar(255));
    d(cv::Rect(20, 10, 30, 25)).setTo(17.4f);  // a wall at 17.4 px (rounds to 17)
    valid(cv::Rect(0, 50, 80, 5)).setTo(0);     // five invalid rows
    d.at<float>(0, 0) = 99.f;                   // beyond the range: not counted
    const cv::Mat u = ground::uDisparity(d, valid, 31);
    ASSERT_EQ(u.size(), cv::Size(80, 32));
    for (int x = 0; x < 80; ++x) EXPECT_EQ(cv::sum(u.col(x))[0], x == 0 ? 54 : 55) << "column " << x;
    for (int x = 20; x < 50; ++x) EXPECT_EQ(u.at<int>(17, x), 25);
    EXPECT_EQ(u.at<int>(17, 19), 0);
    EXPECT_EQ(u.at<int>(17, 50), 0);
    EXPECT_EQ(u.at<int>(2, 20), 30);  // the rest of the column is the background
}

TEST(RoadProfile, NoGroundGivesNoRoadClass) {
    cv::Mat d, valid, ids;
    sim::Scene scene;
    exactFrame(false, d, valid, ids, scene);
    // The design's fit finds no line; the densest fit may find the one the obstacles' feet trace on the unseen
    // ground (they stand on it), but the classes keep the obstacles obstacle.
    const double tOf = 280 * 0.12 / 20.0;
    const auto densest = ground::fitRoadProfile(ground::vDisparity(d, valid, 63), d, valid, ground::GroundParams{});
    const cv::Mat byHeight = ground::classifyByHeight(d, valid, densest, 0.12, tOf, ground::GroundParams{});
    const int seen = cv::countNonZero(valid & (d >= tOf));
    ASSERT_GT(seen, 1000);
    // Measured: a profile is found and 144 of 6829 seen pixels (2.1 %, the lowest rows of obstacles) are road, the same
    // with ground.road_below_m 0.25 and 0.5 (0.75: 275; no limit below: 913).
    EXPECT_LE(cv::countNonZero(byHeight == ground::kRoad), seen * 3 / 100);
    ground::GroundParams design;
    design.profileFit = ground::ProfileFit::Hough;
    const auto profile = ground::fitRoadProfile(ground::vDisparity(d, valid, 63), d, valid, design);
    EXPECT_FALSE(profile.has_value());
    ground::FuzzyRoadTable t;
    t.build({}, 64, d.rows);
    const cv::Mat classes = ground::classify(d, valid, profile, t, {}, 280 * 0.12 / 20.0);
    EXPECT_EQ(cv::countNonZero(classes == ground::kRoad), 0);
    EXPECT_GT(cv::countNonZero(classes == ground::kObstacle), 100);
}

namespace {
/// The sky as a matcher sees it, far (0.2 px): every pixel that sees no object.
void matchSkyFar(cv::Mat& d, cv::Mat& valid, std::uint64_t) {
    d.setTo(0.2f, ~valid);
    valid.setTo(255);
}

/// A real camera's low-texture sky as a matcher sees it: far (0.2 px), with specks of 6 x 6 px at random
/// disparities (1-47 px) over a fifth of it.
void matchSkyAsSpecks(cv::Mat& d, cv::Mat& valid, std::uint64_t seed) {
    cv::RNG rng(seed);
    const cv::Mat sky = ~valid;
    d.setTo(0.2f, sky);
    for (int y = 0; y + 6 <= d.rows; y += 6)
        for (int x = 0; x + 6 <= d.cols; x += 6) {
            const cv::Rect speck(x, y, 6, 6);
            if (rng.uniform(0.0, 1.0) >= 0.2 || cv::countNonZero(sky(speck)) < 36) continue;
            d(speck).setTo(static_cast<float>(rng.uniform(1.0, 47.0)));
        }
    valid.setTo(255);
}

/// The same sky with the noise's flat-cost matches taken out (refine.flat_cost_share): unmatched, but for specks of
/// 6 x 6 px at random disparities over 3 % of it.
void matchSkySparsely(cv::Mat& d, cv::Mat& valid, std::uint64_t seed) {
    cv::RNG rng(seed);
    const cv::Mat sky = ~valid;
    for (int y = 0; y + 6 <= d.rows; y += 6)
        for (int x = 0; x + 6 <= d.cols; x += 6) {
            const cv::Rect speck(x, y, 6, 6);
            if (rng.uniform(0.0, 1.0) >= 0.03 || cv::countNonZero(sky(speck)) < 36) continue;
            d(speck).setTo(static_cast<float>(rng.uniform(1.0, 47.0)));
            valid(speck).setTo(255);
        }
}

using SkyMatch = void (*)(cv::Mat& d, cv::Mat& valid, std::uint64_t seed);

/// The sphere tests' groundless scene (a sphere and a box floating at 7 and 9 m) with its sky matched as
/// `matchSky` does: of its 15 frames, those that still give a road profile.
int groundlessFramesWithAProfile(SkyMatch matchSky) {
    sim::Scene scene = test::groundlessScene();
    int found = 0;
    for (int f = 0; f < 30; f += 2) {
        const sim::RenderedPair r = sim::renderFrame(scene, f);
        cv::Mat d = r.disparity.clone(), valid = r.disparity > 0;
        EXPECT_GT(cv::countNonZero(valid), 1000);
        matchSky(d, valid, static_cast<std::uint64_t>(f) + 1);
        found += ground::fitRoadProfile(ground::vDisparity(d, valid, 47), d, valid, ground::GroundParams{}).has_value();
    }
    return found;
}

/// The same objects standing on a ground, the sky matched alike: whether the ground is found.
bool groundUnderTheSameSkyIsFound(SkyMatch matchSky) {
    sim::Scene scene = test::groundlessScene();
    cv::Mat d, valid, ids;
    exactFrame(true, d, valid, ids, scene);
    matchSky(d, valid, 1);
    return ground::fitRoadProfile(ground::vDisparity(d, valid, 63), d, valid, ground::GroundParams{}).has_value();
}
}  // namespace

TEST(RoadProfile, FloatingObjectsAboveAMatchedSkyGiveNoProfile) {
    // Lines through the objects' lowest rows end far above the matched sky; a forward camera sees the ground nearest
    // at the bottom of what it matched, so none of them is the ground.
    EXPECT_EQ(groundlessFramesWithAProfile(matchSkyFar), 0);
    EXPECT_TRUE(groundUnderTheSameSkyIsFound(matchSkyFar));
}

TEST(RoadProfile, TheSkysSpecksBelowFloatingObjectsGiveNoProfile) {
    // The groundless scene through a real camera: the sky's noise matches at random disparities down to the bottom
    // rows, so lines through the objects and the specks reach the nearest rows; most of what matched there lies
    // beyond them, and a forward camera sees nothing beyond the ground in its nearest rows (before that rule: 15 of
    // 15 frames).
    EXPECT_EQ(groundlessFramesWithAProfile(matchSkyAsSpecks), 0);
    EXPECT_TRUE(groundUnderTheSameSkyIsFound(matchSkyAsSpecks));
}

TEST(RoadProfile, ASkyLeftMostlyUnmatchedBelowFloatingObjectsGivesNoProfile) {
    // With the noisy sky's matches rejected, the rows below the floating objects hold a few specks: nothing beyond a
    // line through the objects' lowest rows refutes it there, but nothing shows its ground either (without that rule:
    // a profile in 11 of the 15 frames).
    EXPECT_EQ(groundlessFramesWithAProfile(matchSkySparsely), 0);
    EXPECT_TRUE(groundUnderTheSameSkyIsFound(matchSkySparsely));
}

TEST(RoadProfile, TheGroundIsKeptAboveAHoodAndWhereItComesNearerThanTheSearch) {
    cv::Mat d, valid, ids;
    sim::Scene scene;
    exactFrame(true, d, valid, ids, scene);
    ASSERT_TRUE(ground::fitRoadProfile(ground::vDisparity(d, valid, 63), d, valid, ground::GroundParams{}).has_value());
    // A hood (or landing gear) without a self mask across the bottom 15 % of the rows, nearer than the ground there:
    // the ground's support ends above it, and nothing below it is beyond the ground.
    cv::Mat hood = d.clone(), hoodValid = valid.clone();
    hood.rowRange(d.rows * 85 / 100, d.rows).setTo(62.0f);
    hoodValid.rowRange(d.rows * 85 / 100, d.rows).setTo(255);
    EXPECT_TRUE(
        ground::fitRoadProfile(ground::vDisparity(hood, hoodValid, 63), hood, hoodValid, ground::GroundParams{}).has_value());
    // The near ground beyond a search that reaches three quarters of its bottom row's disparity, matched wrongly far
    // (1 px) as a matcher does outside its range: the ground is judged only down to where it leaves the search.
    double groundMax = 0;
    cv::minMaxLoc(d, nullptr, &groundMax, nullptr, nullptr, valid & (ids == 0));
    const int search = static_cast<int>(0.75 * groundMax);
    const cv::Mat beyond = (d > search) & valid & (ids == 0);
    ASSERT_GT(cv::countNonZero(beyond), d.cols * 10) << "the ground must come nearer than the search";
    cv::Mat near = d.clone();
    near.setTo(1.0f, beyond);
    EXPECT_TRUE(ground::fitRoadProfile(ground::vDisparity(near, valid, search), near, valid, ground::GroundParams{}).has_value());
}

TEST(Classify, GroundIsRoadAndObstaclesAreObstacles) {
    cv::Mat d, valid, ids;
    sim::Scene scene;
    const cv::Mat classes = exactClasses(d, valid, ids, scene);
    const double tOf = scene.spec.focalPx * scene.spec.baselineM / 20.0;
    int ground = 0, groundRoad = 0, obstacle = 0, obstacleObstacle = 0;
    for (int y = 0; y < d.rows; ++y)
        for (int x = 0; x < d.cols; ++x) {
            if (!(d.at<float>(y, x) >= tOf)) continue;  // beyond z_f: free by definition
            if (ids.at<int>(y, x) == 0) {
                ++ground;
                groundRoad += classes.at<std::uint8_t>(y, x) == ground::kRoad;
            } else if (ids.at<int>(y, x) > 0) {
                ++obstacle;
                obstacleObstacle += classes.at<std::uint8_t>(y, x) == ground::kObstacle;
            }
        }
    ASSERT_GT(ground, 1000);
    ASSERT_GT(obstacle, 100);
    EXPECT_GE(static_cast<double>(groundRoad) / ground, 0.95);
    EXPECT_GE(static_cast<double>(obstacleObstacle) / obstacle, 0.95);
    RecordProperty("ground_as_road", std::to_string(static_cast<double>(groundRoad) / ground));
    RecordProperty("obstacle_as_obstacle", std::to_string(static_cast<double>(obstacleObstacle) / obstacle));
}

namespace {

/// A street-like disparity image in a camera B = 0.5 m, h = 1.6 m, horizon at row v0: ground below the horizon
/// (d = B (y - v0) / h), a building facade at 8 px filling the upper rows and the left third down to the horizon
/// + 30 rows, and 10 % salt noise; returns the true profile.
ground::RoadProfile street(cv::Mat& d, cv::Mat& valid, double v0) {
    const int w = 400, h = 300;
    const double b = 0.5, height = 1.6;
    d.create(h, w, CV_32F);
    valid.create(h, w, CV_8U);
    valid.setTo(255);
    cv::RNG rng(7);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double ground = b * (y - v0) / height;
            const bool facade = y < v0 || (x < w / 3 && y < v0 + 30);
            float value = facade || ground < 0.5 ? 8.0f : static_cast<float>(ground);
            if (rng.uniform(0.0, 1.0) < 0.1) value = static_cast<float>(rng.uniform(0.5, 120.0));
            d.at<float>(y, x) = value;
        }
    return {b / height, -b * v0 / height};
}

}  // namespace

TEST(RoadProfile, DensestFitHoldsUnderFacadesAndNoiseAndFollowsPitch) {
    for (const double v0 : {120.0, 60.0, 180.0}) {  // level, pitched up, pitched down
        cv::Mat d, valid;
        const ground::RoadProfile truth = street(d, valid, v0);
        const auto profile = ground::fitRoadProfile(ground::vDisparity(d, valid, 127), d, valid, ground::GroundParams{});
        ASSERT_TRUE(profile.has_value()) << "horizon " << v0;
        EXPECT_NEAR(profile->s1, truth.s1, 0.02 * truth.s1) << "horizon " << v0;
        EXPECT_NEAR(-profile->s0 / profile->s1, v0, 2.0) << "horizon row";
    }
}

namespace {

/// Of the pixels set in `judged` and nearer than z_f (disparity at least tOf), how many there are and how many the
/// height judge calls road.
std::pair<int, int> roadAmong(const cv::Mat& judged, const cv::Mat& d, const cv::Mat& valid, const std::optional<ground::RoadProfile>& profile,
                              double baselineM, double tOf) {
    const cv::Mat classes = ground::classifyByHeight(d, valid, profile, baselineM, tOf, ground::GroundParams{});
    int n = 0, road = 0;
    for (int y = 0; y < d.rows; ++y)
        for (int x = 0; x < d.cols; ++x)
            if (judged.at<std::uint8_t>(y, x) && d.at<float>(y, x) >= tOf) {
                ++n;
                road += classes.at<std::uint8_t>(y, x) == ground::kRoad;
            }
    return {n, road};
}

}  // namespace

TEST(RoadProfile, ARolledCameraGetsItsRollTermAndAllOfItsGroundIsRoad) {
    // The street's ground seen by a camera rolled about 7 degrees: its disparity rises by s2 per column across
    // each row (2 px from one edge of a row to the other at 400 px), the facade stays as it was.
    const int w = 400, h = 300;
    const double b = 0.5, height = 1.6, v0 = 120, s1 = b / height, s2 = -0.04, x0 = 0.5 * (w - 1);
    cv::Mat d(h, w, CV_32F), valid(h, w, CV_8U, cv::Scalar(255)), isGround(h, w, CV_8U, cv::Scalar(0));
    cv::RNG rng(11);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double ground = s1 * (y - v0) + s2 * (x - x0);
            const bool facade = y < v0 + 8 || (x < w / 3 && y < v0 + 30);
            float value = facade || ground < 0.5 ? 8.0f : static_cast<float>(ground);
            if (rng.uniform(0.0, 1.0) < 0.1) value = static_cast<float>(rng.uniform(0.5, 120.0));
            else if (!facade && ground >= 0.5) isGround.at<std::uint8_t>(y, x) = 255;
            d.at<float>(y, x) = value;
        }
    const auto shareRoad = [&](const std::optional<ground::RoadProfile>& profile) {
        const auto [n, road] = roadAmong(isGround, d, valid, profile, b, 500 * b / 20.0);
        return static_cast<double>(road) / n;
    };
    const auto profile = ground::fitRoadProfile(ground::vDisparity(d, valid, 127), d, valid, ground::GroundParams{});
    ASSERT_TRUE(profile.has_value());
    EXPECT_NEAR(profile->s2, s2, 0.1 * std::abs(s2));
    EXPECT_NEAR(profile->s1, s1, 0.02 * s1);
    EXPECT_NEAR(profile->at(v0, x0), 0.0, 0.5);  // the horizon in the middle column
    EXPECT_GE(shareRoad(profile), 0.97);
    // The line alone (ground.fit_roll off) leaves s2 at 0, and the row ends of the ground off it.
    ground::GroundParams level;
    level.fitRoll = false;
    const auto line = ground::fitRoadProfile(ground::vDisparity(d, valid, 127), d, valid, level);
    ASSERT_TRUE(line.has_value());
    EXPECT_EQ(line->s2, 0.0);
    EXPECT_LT(shareRoad(line), shareRoad(profile) - 0.05);
    RecordProperty("ground_as_road_with_roll", std::to_string(shareRoad(profile)));
    RecordProperty("ground_as_road_line_only", std::to_string(shareRoad(line)));
}

TEST(RoadProfile, ARoadFallingToOneSideBetweenParkedCarsGetsItsRollTerm) {
    // KITTI 000005's road, as its LiDAR plane has it (d = 0.326 y - 57.8 + 0.0097 (x - x0) at 1242 x 375): it falls to
    // the left by 12 px across the image, between cars parked on both sides. Its right half is matched densely, its
    // left half at 70 % of that, so each row's densest disparities lean to the right. Two of the roll term's checks
    // refused this ground before, as they did KITTI's: its columns spread over 0.15 of the width in standard deviation
    // (a sixth was required, an eighth is now), and the line lies 0.69 px above the plane's middle (0.5 px was
    // allowed; 0.5 plus a quarter of |s2| x0, at most 1 px, is now).
    const int w = 1242, h = 375;
    const double b = 0.54, s1 = 0.326, s0 = -57.8, s2 = 0.0097, x0 = 0.5 * (w - 1);
    cv::Mat d(h, w, CV_32F, cv::Scalar(0)), valid(h, w, CV_8U, cv::Scalar(0)), isRoad(h, w, CV_8U, cv::Scalar(0));
    cv::RNG rng(7);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double road = s1 * y + s0 + s2 * (x - x0);
            const double side = std::min(x, w - 1 - x);                        // columns from the nearer image border
            const bool car = side < 450 && y > 150 && y < 150 + (450 - side);  // a car's face at a constant disparity
            double value = car ? s1 * (150 + (450 - side)) + s0 : road;
            if (!car && road < 1) continue;                               // the sky
            if (!car && x < x0 && rng.uniform(0.0, 1.0) > 0.7) continue;  // the left half matched sparser
            value += rng.gaussian(0.25);
            d.at<float>(y, x) = static_cast<float>(value);
            valid.at<std::uint8_t>(y, x) = 255;
            if (!car) isRoad.at<std::uint8_t>(y, x) = 255;
        }
    const auto worstOffTheRoad = [&](const ground::RoadProfile& p) {
        double worst = 0;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                if (isRoad.at<std::uint8_t>(y, x)) worst = std::max(worst, std::abs(p.at(y, x) - (s1 * y + s0 + s2 * (x - x0))));
        return worst;
    };
    const auto profile = ground::fitRoadProfile(ground::vDisparity(d, valid, 255), d, valid, ground::GroundParams{}, b);
    ASSERT_TRUE(profile.has_value());
    EXPECT_NEAR(profile->s2, s2, 0.2 * s2);  // 0.0112: the line's slope is kept, and the roll makes up for some of it
    ground::GroundParams level;
    level.fitRoll = false;
    const auto line = ground::fitRoadProfile(ground::vDisparity(d, valid, 255), d, valid, level, b);
    ASSERT_TRUE(line.has_value());
    // The line's slope stays, so the far rows stay off (2.3 px); the line alone is 6.1 px off.
    RecordProperty("worst_px_with_roll", std::to_string(worstOffTheRoad(*profile)));
    RecordProperty("worst_px_line_only", std::to_string(worstOffTheRoad(*line)));
    EXPECT_LT(worstOffTheRoad(*profile), 0.5 * worstOffTheRoad(*line));
}

TEST(RoadProfile, AWallBesideALevelGroundTiltsNothing) {
    // A level camera, the ground below the horizon at row 120 and, right of the middle, a wall along the flight
    // path 2 m to the side: its disparity B (x - cx) / X grows across the columns and stays constant up each one
    // (a plane in disparity space of the roll term's form), from its foot on the ground up to the top. The roll
    // fit must not take the wall for a rolled ground, and no wall pixel above the judge's band may be called road.
    const int w = 400, h = 300;
    const double b = 0.5, height = 1.6, v0 = 120, s1 = b / height, cx = 0.5 * (w - 1), wallX = 2.0;
    cv::Mat d(h, w, CV_32F), valid(h, w, CV_8U, cv::Scalar(255)), aboveFoot(h, w, CV_8U, cv::Scalar(0));
    cv::RNG rng(5);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double ground = s1 * (y - v0), wall = x > cx ? b * (x - cx) / wallX : 0;
            const double foot = v0 + wall / s1;  // the row where the ground has the wall's disparity
            float value = ground < 0.5 ? 4.0f : static_cast<float>(ground);
            if (wall >= 0.5 && y < foot) {
                value = static_cast<float>(wall);
                // Higher above its foot than the height judge's band (road height + the height 0.5 px of disparity
                // noise makes at this depth) and 5 cm more.
                if ((foot - y) * b / wall > 0.25 + (b / s1) * 0.5 / wall + 0.05) aboveFoot.at<std::uint8_t>(y, x) = 255;
            }
            if (rng.uniform(0.0, 1.0) < 0.05) {  // salt noise (not judged)
                value = static_cast<float>(rng.uniform(0.5, 120.0));
                aboveFoot.at<std::uint8_t>(y, x) = 0;
            }
            d.at<float>(y, x) = value;
        }
    const auto profile = ground::fitRoadProfile(ground::vDisparity(d, valid, 127), d, valid, ground::GroundParams{});
    ASSERT_TRUE(profile.has_value());
    EXPECT_LT(std::abs(profile->s2) * (w - 1), 0.2);  // under 0.2 px across the image
    const auto [wallPixels, wallRoad] = roadAmong(aboveFoot, d, valid, profile, b, 500 * b / 20.0);
    ASSERT_GT(wallPixels, 1000);
    EXPECT_EQ(wallRoad, 0);
}

TEST(RoadProfile, ALevelCameraGetsNoRoll) {
    cv::Mat d, valid;
    street(d, valid, 120);
    const auto profile = ground::fitRoadProfile(ground::vDisparity(d, valid, 127), d, valid, ground::GroundParams{});
    ASSERT_TRUE(profile.has_value());
    EXPECT_LT(std::abs(profile->s2) * (d.cols - 1), 0.1);  // less than 0.1 px across the image
}

TEST(RoadProfile, TooFewSupportingRowsGiveNoProfile) {
    cv::Mat d, valid;
    street(d, valid, 120);
    valid.rowRange(0, 285).setTo(0);  // 15 ground rows left, fewer than ground.min_rows = 20
    EXPECT_FALSE(ground::fitRoadProfile(ground::vDisparity(d, valid, 127), d, valid, ground::GroundParams{}).has_value());
    ground::GroundParams lenient;
    lenient.minRows = 10;
    EXPECT_TRUE(ground::fitRoadProfile(ground::vDisparity(d, valid, 127), d, valid, lenient).has_value());
}

TEST(Classify, HeightBandIsInMetresNearAndFar) {
    // Points 0.1 m and 0.6 m above the ground at 5 m and at 18 m: the first is road at both depths, the second
    // obstacle at both (a band in disparity px would call the near low one obstacle, or the far high one road).
    const ground::RoadProfile profile{0.5 / 1.6, -0.5 * 120 / 1.6};
    const double f = 500, b = 0.5;
    cv::Mat d(300, 4, CV_32F, cv::Scalar(0)), valid(300, 4, CV_8U, cv::Scalar(0));
    int column = 0;
    for (const double z : {5.0, 18.0})
        for (const double above : {0.1, 0.6}) {
            const double disparity = f * b / z;
            const int row = static_cast<int>(std::lround(120 + f * (1.6 - above) / z));
            d.at<float>(row, column) = static_cast<float>(disparity);
            valid.at<std::uint8_t>(row, column) = 255;
            EXPECT_NEAR(ground::heightAboveGround(profile, row, 0.0, disparity, b), above, 0.02 * z);
            ++column;
        }
    const cv::Mat classes = ground::classifyByHeight(d, valid, profile, b, f * b / 20.0, ground::GroundParams{});
    for (int x = 0; x < 4; ++x) {
        int y = 0;
        while (!valid.at<std::uint8_t>(y, x)) ++y;
        EXPECT_EQ(classes.at<std::uint8_t>(y, x), x % 2 == 0 ? ground::kRoad : ground::kObstacle) << "point " << x;
    }
}

TEST(Classify, PointsBelowTheGroundAreRoadDownToRoadBelow) {
    // Points 0.4 m and 0.8 m below the ground at 5 m and at 18 m (seen through a gap, or the mismatches of a floor the
    // right camera cannot see): the first is road (ground.road_below_m 0.5), the second stays obstacle; with
    // road_below_m 0 both are obstacle, as a point 0.4 m above the ground is at the defaults.
    const ground::RoadProfile profile{0.5 / 1.6, -0.5 * 120 / 1.6};
    const double f = 500, b = 0.5;
    cv::Mat d(400, 6, CV_32F, cv::Scalar(0)), valid(400, 6, CV_8U, cv::Scalar(0));
    std::vector<cv::Point> at;
    for (const double z : {5.0, 18.0})
        for (const double above : {-0.4, -0.8, 0.4}) {
            const double disparity = f * b / z;
            const int row = static_cast<int>(std::lround(120 + f * (1.6 - above) / z));
            const cv::Point p(static_cast<int>(at.size()), row);
            d.at<float>(p) = static_cast<float>(disparity);
            valid.at<std::uint8_t>(p) = 255;
            EXPECT_NEAR(ground::heightAboveGround(profile, row, 0.0, disparity, b), above, 0.02 * z);
            at.push_back(p);
        }
    const cv::Mat classes = ground::classifyByHeight(d, valid, profile, b, f * b / 20.0, ground::GroundParams{});
    ground::GroundParams noneBelow;
    noneBelow.roadBelowM = 0;
    const cv::Mat strict = ground::classifyByHeight(d, valid, profile, b, f * b / 20.0, noneBelow);
    for (std::size_t i = 0; i < at.size(); ++i) {
        EXPECT_EQ(classes.at<std::uint8_t>(at[i]), i % 3 == 0 ? ground::kRoad : ground::kObstacle) << "point " << i;
        EXPECT_EQ(strict.at<std::uint8_t>(at[i]), ground::kObstacle) << "point " << i;
    }
}

TEST(Classify, AnObstacleKeepsItsFootWhereItStandsOnTheGround) {
    // A wall 1 m high standing on the ground at 8 m: its lowest rows are within the road band by height, but
    // they continue the wall's constant disparity, so they stay obstacle down to the ground; the ground in front
    // of it stays road.
    const double f = 500, b = 0.5, camera = 1.6, z = 8, v0 = 120;
    const ground::RoadProfile profile{b / camera, -b * v0 / camera};
    cv::Mat d(300, 50, CV_32F), valid(300, 50, CV_8U, cv::Scalar(255));
    const int top = static_cast<int>(v0 + f * (camera - 1.0) / z), foot = static_cast<int>(v0 + f * camera / z);
    for (int y = 0; y < d.rows; ++y)
        for (int x = 0; x < d.cols; ++x)
            d.at<float>(y, x) = y >= top && y <= foot ? static_cast<float>(f * b / z) : y > foot ? static_cast<float>(b * (y - v0) / camera) : 0.f;
    const cv::Mat classes = ground::classifyByHeight(d, valid, profile, b, f * b / 20.0, ground::GroundParams{});
    for (int y = top; y <= foot; ++y) EXPECT_EQ(classes.at<std::uint8_t>(y, 25), ground::kObstacle) << "wall row " << y;
    for (int y = foot + 3; y < d.rows; ++y) EXPECT_EQ(classes.at<std::uint8_t>(y, 25), ground::kRoad) << "ground row " << y;
}

TEST(Classify, TheGroundTheWindowCarriedAWallsDisparityOntoStaysRoadWhereTheImageShowsTheWallsFoot) {
    // The wall above, matched as a window matcher does: its disparity carried 4 rows below its foot onto the ground.
    // The foot's extension follows it there; the left image shows where the wall meets the ground (a step of 40 grey
    // levels), and from that row down the ground is road again. The wall itself stays obstacle down to its foot.
    const double f = 500, b = 0.5, camera = 1.6, z = 8, v0 = 120;
    const ground::RoadProfile profile{b / camera, -b * v0 / camera};
    cv::Mat d(300, 50, CV_32F), valid(300, 50, CV_8U, cv::Scalar(255)), left(300, 50, CV_8U);
    const int top = static_cast<int>(v0 + f * (camera - 1.0) / z), foot = static_cast<int>(v0 + f * camera / z);
    constexpr int kCarried = 4;
    for (int y = 0; y < d.rows; ++y)
        for (int x = 0; x < d.cols; ++x) {
            d.at<float>(y, x) = y >= top && y <= foot + kCarried ? static_cast<float>(f * b / z)
                                : y > foot                       ? static_cast<float>(b * (y - v0) / camera)
                                                                 : 0.f;
            left.at<std::uint8_t>(y, x) =
                static_cast<std::uint8_t>(y <= foot ? 150 + (x * 7 + y * 3) % 3 : 110 + (x * 5 + y) % 3);
        }
    const cv::Mat seen = ground::classifyByHeight(d, valid, profile, b, f * b / 20.0, ground::GroundParams{}, left);
    const cv::Mat blind = ground::classifyByHeight(d, valid, profile, b, f * b / 20.0, ground::GroundParams{});
    for (int y = top; y <= foot; ++y) EXPECT_EQ(seen.at<std::uint8_t>(y, 25), ground::kObstacle) << "wall row " << y;
    for (int y = foot + 1; y < d.rows; ++y) EXPECT_EQ(seen.at<std::uint8_t>(y, 25), ground::kRoad) << "ground row " << y;
    // Without the image the carried rows stay obstacle (the step cannot tell where the wall ends).
    for (int y = foot + 1; y <= foot + kCarried; ++y)
        EXPECT_EQ(blind.at<std::uint8_t>(y, 25), ground::kObstacle) << "carried row " << y;
}

// ---- Obstacle-aware regions, waypoint, sectors ----

namespace {

ground::ViewGeometry testView() { return {320, 280.0, 0.12, 160.0, 20.0}; }

/// A class map and disparity of the test view: obstacle rectangles at the given depths over a far background
/// (0.5 px, beyond z_f).
void obstacles(const std::vector<std::pair<cv::Rect, double>>& rects, cv::Mat& classes, cv::Mat& disparity) {
    const auto v = testView();
    classes = cv::Mat(240, v.width, CV_8U, cv::Scalar(ground::kFree));
    disparity = cv::Mat(240, v.width, CV_32F, cv::Scalar(0.5f));
    for (const auto& [rect, z] : rects) {
        classes(rect).setTo(ground::kObstacle);
        disparity(rect).setTo(v.focalPx * v.baselineM / z);
    }
}

/// The same with obstacle blocks [u1, u2) x rows 80..160.
void blocks(const std::vector<std::tuple<int, int, double>>& spans, cv::Mat& classes, cv::Mat& disparity) {
    std::vector<std::pair<cv::Rect, double>> rects;
    for (const auto& [u1, u2, z] : spans) rects.push_back({cv::Rect(u1, 80, u2 - u1, 80), z});
    obstacles(rects, classes, disparity);
}

/// The first column of each blocked grid.
std::vector<int> blockedColumns(const ground::Regions& r) {
    std::vector<int> out;
    for (const auto& g : r.grids)
        if (g.blocked) out.push_back(g.u1);
    return out;
}

}  // namespace

TEST(Regions, GridsSplitTheWidthAndPadWhenLambdaDoesNotDivideIt) {
    const auto even = ground::gridColumns(640, 16);
    ASSERT_EQ(even.size(), 16u);
    for (std::size_t g = 0; g < even.size(); ++g) EXPECT_EQ(even[g], std::make_pair(static_cast<int>(g) * 40, static_cast<int>(g + 1) * 40));
    // 641 / 16: padded to 656, grids of 41 px, the last one cut to 641 - 15 * 41 = 26 px.
    const auto padded = ground::gridColumns(641, 16);
    ASSERT_EQ(padded.size(), 16u);
    EXPECT_EQ(padded[14], std::make_pair(574, 615));
    EXPECT_EQ(padded.back(), std::make_pair(615, 641));
    cv::Mat classes(10, 641, CV_8U, cv::Scalar(0)), disparity(10, 641, CV_32F, cv::Scalar(1));
    ground::RegionParams p;
    const auto r = ground::buildRegions(classes, disparity, {641, 280, 0.12, 320, 20}, p);
    EXPECT_EQ(r.grids.size(), 16u);
    EXPECT_NE(r.note.find("does not divide"), std::string::npos) << r.note;
    EXPECT_TRUE(ground::buildRegions(classes.colRange(0, 640), disparity.colRange(0, 640), {640, 280, 0.12, 320, 20}, p).note.empty());
}

TEST(Regions, TrapezoidsFollowTheLinesOfSightAndTheMarginDilatesThem) {
    cv::Mat classes, disparity;
    blocks({{100, 140, 5.0}}, classes, disparity);  // grids of 20 px: 5 and 6 blocked at 5 m
    ground::RegionParams p;
    p.marginM = 0.25;
    const auto v = testView();
    const auto r = ground::buildRegions(classes, disparity, v, p);
    ASSERT_EQ(r.grids.size(), 16u);
    for (const auto& g : r.grids) {
        const bool expectBlocked = g.u1 == 100 || g.u1 == 120;
        EXPECT_EQ(g.blocked, expectBlocked) << g.u1;
        EXPECT_NEAR(g.zM, expectBlocked ? 5.0 : 20.0, 1e-4) << g.u1;
    }
    const auto& g = r.grids[5];  // columns 100..120
    const double xl = (100 - 160) * 5.0 / 280, xr = (120 - 160) * 5.0 / 280;
    EXPECT_NEAR(g.area.frontLeft.x, xl, 1e-6);
    EXPECT_NEAR(g.area.frontRight.x, xr, 1e-6);
    EXPECT_NEAR(g.area.rearLeft.x, xl * 20 / 5, 1e-6);  // same ray at z_f
    EXPECT_NEAR(g.area.rearLeft.y, 20, 1e-9);
    EXPECT_NEAR(g.margin.frontLeft.x, xl - 0.25, 1e-6);
    EXPECT_NEAR(g.margin.frontRight.x, xr + 0.25, 1e-6);
    EXPECT_NEAR(g.margin.frontLeft.y, 4.75, 1e-6);
    EXPECT_NEAR(g.margin.rearLeft.x, (xl - 0.25) * 20 / 4.75, 1e-6);
    EXPECT_NEAR(g.margin.rearRight.x, (xr + 0.25) * 20 / 4.75, 1e-6);
}

TEST(Regions, SmallComponentsAndFarObstaclesDoNotBlock) {
    cv::Mat classes, disparity;
    blocks({{200, 240, 25.0}}, classes, disparity);                // beyond z_f
    classes(cv::Rect(20, 20, 3, 3)).setTo(ground::kObstacle);      // 9 px of noise
    disparity(cv::Rect(20, 20, 3, 3)).setTo(20.0);
    const auto r = ground::buildRegions(classes, disparity, testView(), ground::RegionParams{});
    for (const auto& g : r.grids) EXPECT_FALSE(g.blocked) << g.u1;
    EXPECT_EQ(r.waypoint.side, "ahead");
}

TEST(Regions, NearestComponentOfAGridWinsByItsNinetyFifthPercentile) {
    cv::Mat classes, disparity;
    blocks({{100, 120, 8.0}}, classes, disparity);
    // A second, nearer component in the same grid (rows 180..200), 4 m; 3 % of its pixels are outliers at 1 m.
    classes(cv::Rect(100, 180, 20, 20)).setTo(ground::kObstacle);
    disparity(cv::Rect(100, 180, 20, 20)).setTo(280 * 0.12 / 4.0);
    disparity(cv::Rect(100, 180, 12, 1)).setTo(280 * 0.12 / 1.0);
    const auto r = ground::buildRegions(classes, disparity, testView(), ground::RegionParams{});
    EXPECT_NEAR(r.grids[5].zM, 4.0, 1e-4);
}

TEST(Waypoint, ChoosesTheShorterBypassInMirroredScenes) {
    const auto v = testView();
    cv::Mat classes, disparity;
    ground::RegionParams p;
    blocks({{120, 180, 6.0}}, classes, disparity);  // mostly left of the axis (cx = 160): go right
    const auto right = ground::buildRegions(classes, disparity, v, p).waypoint;
    ASSERT_FALSE(right.rotate);
    EXPECT_EQ(right.side, "right");
    blocks({{140, 200, 6.0}}, classes, disparity);  // the mirror image: go left
    const auto left = ground::buildRegions(classes, disparity, v, p).waypoint;
    ASSERT_FALSE(left.rotate);
    EXPECT_EQ(left.side, "left");
    EXPECT_NEAR(left.xM, -right.xM, 1e-6);  // mirrored scenes, mirrored waypoints
    EXPECT_NEAR(left.zM, 20.0, 1e-9);
    // The waypoint lies on the margin's edge: just clear of the dilated region.
    const auto regions = ground::buildRegions(classes, disparity, v, p);
    double leftmost = 1e9;
    for (const auto& g : regions.grids)
        if (g.blocked) leftmost = std::min(leftmost, g.margin.rearLeft.x);
    EXPECT_NEAR(left.xM, leftmost, 1e-9);
    // A target a little to the left makes the left bypass win even when the obstacle leans left.
    p.targetBearingDeg = -10;
    blocks({{120, 180, 6.0}}, classes, disparity);
    EXPECT_EQ(ground::buildRegions(classes, disparity, v, p).waypoint.side, "left");
    p.targetBearingDeg = -20;  // its line of sight passes left of the margin: straight on
    EXPECT_EQ(ground::buildRegions(classes, disparity, v, p).waypoint.side, "ahead");
}

TEST(Waypoint, RotatesWhenTheWholeViewIsBlocked) {
    cv::Mat classes, disparity;
    blocks({{0, 320, 3.0}}, classes, disparity);
    const auto r = ground::buildRegions(classes, disparity, testView(), ground::RegionParams{});
    EXPECT_TRUE(r.waypoint.rotate);
    EXPECT_TRUE(r.waypoint.side.empty());
}

TEST(Sectors, ObstaclesAtKnownBearingsLandInTheirBins) {
    const auto v = testView();  // f = 280, cx = 160: the view spans -29.7 .. +29.7 deg
    auto column = [&](double deg) { return static_cast<int>(std::lround(v.cx + v.focalPx * std::tan(deg * CV_PI / 180))); };
    cv::Mat classes, disparity;
    // Left at -20 deg (bin 68 = 340 deg), ahead (bin 0), right at +20 deg (bin 4); 4 px wide each, 4, 6 and 8 m.
    blocks({{column(-20) - 2, column(-20) + 2, 4.0}, {column(0) - 2, column(0) + 2, 6.0}, {column(20) - 2, column(20) + 2, 8.0}}, classes, disparity);
    ground::RegionParams p;
    p.grids = 80;  // 4 px grids
    const auto r = ground::buildRegions(classes, disparity, v, p);
    const auto& s = r.sectorsCm;
    EXPECT_NEAR(s[68], 400 / std::cos(20 * CV_PI / 180), 5);
    EXPECT_NEAR(s[0], 600, 1);
    EXPECT_NEAR(s[4], 800 / std::cos(20 * CV_PI / 180), 5);
    EXPECT_EQ(r.maxDistanceCm, 2000);
    for (int i : {1, 2, 3, 5, 67, 69, 70, 71}) EXPECT_EQ(s[static_cast<std::size_t>(i)], 2001) << "bin " << i << " is seen and empty";
    for (int i : {7, 12, 36, 60, 65}) EXPECT_EQ(s[static_cast<std::size_t>(i)], ground::kSectorUnknown) << "bin " << i << " is out of view";
    EXPECT_EQ(s[6], 2001);  // 27.5..32.5 deg overlaps the view's edge at 29.7
    // Mounting yaw: a camera turned 90 deg right sees the "ahead" obstacle in bin 18.
    const auto yawed = ground::toSectors(r.grids, v, 90.0);
    EXPECT_NEAR(yawed[18], 600, 1);
    EXPECT_EQ(yawed[0], ground::kSectorUnknown);
}

TEST(Regions, FrontDistancesMatchTheTrueObstacleDistances) {
    cv::Mat d, valid, ids;
    sim::Scene scene;
    const cv::Mat classes = exactClasses(d, valid, ids, scene);
    const auto& s = scene.spec;
    const double zFar = 20.0, tOf = s.focalPx * s.baselineM / zFar;
    const ground::ViewGeometry view{d.cols, s.focalPx, s.baselineM, (d.cols - 1) / 2.0, zFar};
    const auto r = ground::buildRegions(classes, d, view, ground::RegionParams{});
    int checked = 0;
    for (const auto& g : r.grids) {
        // True distance: the nearest obstacle surface in the grid (from the exact disparity of obstacle pixels).
        const auto nearest = test::nearestObstacle(d, ids, g.u1, g.u2, tOf);
        if (nearest.pixels < 200) continue;  // a sliver of an obstacle: too few pixels for a percentile
        const double truth = s.focalPx * s.baselineM / nearest.disparity;
        ASSERT_TRUE(g.blocked) << g.u1;
        EXPECT_NEAR(g.zM, truth, 0.05 * truth) << "grid " << g.u1 << ".." << g.u2;
        ++checked;
    }
    EXPECT_GE(checked, 2);
}

// Issue 15: no arithmetic path may turn a near obstacle into a far or free sector. Over random calibrations
// (some broken: negative or NaN baseline, NaN focal length), mount yaws, far distances and obstacle fields, every
// obstacle pixel's sector reports at most that pixel's range (+1 cm of rounding), never "free" or "unknown".
TEST(Sectors, NeverFartherThanTheNearestObstaclePointInThem) {
    cv::RNG rng(20261215);
    int checkedPixels = 0;
    for (int trial = 0; trial < 400; ++trial) {
        const int width = rng.uniform(64, 400), height = 48;
        ground::ViewGeometry v;
        v.width = width;
        v.focalPx = rng.uniform(0.2, 3.0) * width;
        v.baselineM = rng.uniform(0.02, 1.0);
        v.cx = rng.uniform(0.2, 0.8) * width;
        v.farthestM = rng.uniform(2.0, 60.0);
        const int broken = trial % 10;
        if (broken == 1) v.baselineM = -v.baselineM;
        if (broken == 2) v.baselineM = std::nan("");
        if (broken == 3) v.baselineM *= 1e6;  // depths far beyond z_f: free, never wrapped
        ground::RegionParams p;
        p.grids = rng.uniform(1, 33);
        p.minAreaPx = 1;
        p.minSizeM = 0;  // every box counts here, however small (the size filter has its own test)
        p.mountYawDeg = rng.uniform(-180.0, 180.0);
        cv::Mat classes(height, width, CV_8U, cv::Scalar(ground::kFree));
        cv::Mat disparity(height, width, CV_32F, cv::Scalar(0));
        // Boxes in separate column slots with a gap: each is one component of one disparity, so its 95th
        // percentile is its nearest point (components that merge are judged by the percentile, by design).
        const int obstacles = rng.uniform(0, 5);
        for (int k = 0; k < obstacles; ++k) {
            const int slot = width / 5, x0 = k * slot;
            const int w = rng.uniform(1, slot - 1), x = x0 + rng.uniform(0, slot - w);
            const cv::Rect box(x, rng.uniform(0, height / 2), w, height / 2);
            classes(box).setTo(ground::kObstacle);
            disparity(box).setTo(static_cast<float>(rng.uniform(0.5, 120.0)));  // one value per box: its d95
        }
        const auto r = ground::buildRegions(classes, disparity, v, p);
        const std::uint16_t maxCm = ground::sectorMaxDistanceCm(v.farthestM);
        for (int u = 0; u < width; ++u) {
            float d = 0;
            for (int y = 0; y < height; ++y)
                if (classes.at<std::uint8_t>(y, u) == ground::kObstacle) d = std::max(d, disparity.at<float>(y, u));
            if (d <= 0) continue;
            const double z = v.focalPx * v.baselineM / d;
            if (z >= v.farthestM) continue;  // beyond the perception distance: free is correct
            const double bearing = std::atan((u + 0.5 - v.cx) / v.focalPx) * 180 / CV_PI;
            const double range = std::isfinite(z) && z > 0 ? z / std::cos(bearing * CV_PI / 180) : 0.0;
            double heading = std::fmod(bearing + p.mountYawDeg + 360.0 + ground::kSectorDeg / 2, 360.0);
            const int sector = static_cast<int>(heading / ground::kSectorDeg) % ground::kSectorCount;
            const std::uint16_t reported = r.sectorsCm[static_cast<std::size_t>(sector)];
            ASSERT_NE(reported, ground::kSectorUnknown) << "trial " << trial << " column " << u;
            ASSERT_LE(reported, maxCm) << "trial " << trial << " column " << u << ": reported free";
            ASSERT_LE(reported, std::round(range * 100) + 1) << "trial " << trial << " column " << u << " (broken " << broken << ")";
            ++checkedPixels;
        }
    }
    EXPECT_GT(checkedPixels, 2000);
}

TEST(Sectors, DistanceEncodingSaturates) {
    EXPECT_EQ(ground::sectorDistanceCm(std::nan(""), 2000), 0);
    EXPECT_EQ(ground::sectorDistanceCm(-4.2, 2000), 0);  // was ~65115 (651 m) through the uint16 cast
    EXPECT_EQ(ground::sectorDistanceCm(4.2, 2000), 420);
    EXPECT_EQ(ground::sectorDistanceCm(1e30, 2000), 2000);
    EXPECT_EQ(ground::sectorDistanceCm(std::numeric_limits<double>::infinity(), 2000), 2000);
}

// Columns the matcher could not match (its unmatched left border, a blind spot) are unknown, never free: a grid
// with under kMinSeenFraction valid pixels reports no free sector and is no way through for the waypoint.
TEST(Sectors, UnseenGridsAreUnknownNotFree) {
    const ground::ViewGeometry v = testView();
    cv::Mat classes(120, v.width, CV_8U, cv::Scalar(ground::kFree));
    cv::Mat disparity(120, v.width, CV_32F, cv::Scalar(0));
    cv::Mat valid(120, v.width, CV_8U, cv::Scalar(255));
    valid.colRange(0, 80).setTo(0);  // the left quarter unmatched
    ground::RegionParams p;
    const auto seenAll = ground::buildRegions(classes, disparity, v, p);
    const auto r = ground::buildRegions(classes, disparity, v, p, 0, valid);
    ASSERT_FALSE(r.grids.front().seen);
    EXPECT_TRUE(r.grids.back().seen);
    const std::uint16_t freeCm = ground::sectorMaxDistanceCm(v.farthestM) + 1;
    int unknown = 0;
    for (int i = 0; i < ground::kSectorCount; ++i) {
        if (seenAll.sectorsCm[static_cast<std::size_t>(i)] == ground::kSectorUnknown) continue;  // out of view anyway
        const std::uint16_t s = r.sectorsCm[static_cast<std::size_t>(i)];
        EXPECT_TRUE(s == freeCm || s == ground::kSectorUnknown) << i;
        // A sector that reaches into the unseen quarter is unknown, even where it also covers seen columns.
        const double lo = i * ground::kSectorDeg - ground::kSectorDeg / 2;
        const double unseenEdge = std::atan((80 - v.cx) / v.focalPx) * 180 / CV_PI + 360;
        if (lo + 360 < unseenEdge && lo + 360 > 180) {
            EXPECT_EQ(s, ground::kSectorUnknown) << i;
        }
        unknown += s == ground::kSectorUnknown;
    }
    EXPECT_GE(unknown, 2);  // the leftmost in-view sectors
    EXPECT_EQ(r.sectorsCm[0], freeCm);  // straight ahead is seen
    EXPECT_NE(r.waypoint.side, "left");  // never through the unseen part
}

TEST(Regions, ComponentsSmallerThanThePhysicalSizeDoNotBlock) {
    // At 1 m (d = 33.6 px for f B = 33.6) a 10x10 px speck is 3.6 cm across: ignored at regions.min_size_m 0.1;
    // a pole 3 px wide and 60 px tall (21 cm) at the same depth blocks; a broken (negative) baseline keeps the speck.
    const ground::ViewGeometry v{320, 280.0, 0.12, 160.0, 20.0};
    cv::Mat classes(240, 320, CV_8U, cv::Scalar(ground::kFree)), disparity(240, 320, CV_32F, cv::Scalar(33.6f));
    classes(cv::Rect(40, 100, 10, 10)).setTo(ground::kObstacle);
    ground::RegionParams p;
    p.minAreaPx = 1;
    const auto speck = ground::buildRegions(classes, disparity, v, p);
    for (const auto& g : speck.grids) EXPECT_FALSE(g.blocked) << "grid " << g.u1;
    classes(cv::Rect(200, 60, 3, 60)).setTo(ground::kObstacle);
    const auto pole = ground::buildRegions(classes, disparity, v, p);
    int blocked = 0;
    for (const auto& g : pole.grids) blocked += g.blocked;
    EXPECT_EQ(blocked, 1);
    ground::ViewGeometry broken = v;
    broken.baselineM = -0.12;
    int brokenBlocked = 0;
    for (const auto& g : ground::buildRegions(classes, disparity, broken, p).grids) brokenBlocked += g.blocked;
    EXPECT_EQ(brokenBlocked, 2);
    broken.baselineM = 0;  // sized 0 m, every component was dropped and every grid free: a size nobody can know keeps them
    brokenBlocked = 0;
    for (const auto& g : ground::buildRegions(classes, disparity, broken, p).grids) brokenBlocked += g.blocked;
    EXPECT_EQ(brokenBlocked, 2);
}

TEST(Regions, AnObjectNarrowerThanTheMatchingWindowBlocksWhereTheImageShowsIt) {
    // The sideways erosion (half an 11 px window each side) takes back a window's spread at an outline. A 3 px pole
    // at 17.7 m against plain sky, matched 7 px wide (columns 120..126), is narrower than the window: eroded, it
    // vanished and its grid was free. Where the image shows its edge and it stands at one depth it blocks, at that
    // depth; a speck as wide on a plain image (a noisy camera's sky) is still erased, and so is a speck with an edge
    // but too small to matter, and a thin line receding along the ground.
    const auto v = testView();
    const double poleM = 17.7;
    cv::Mat classes, disparity;
    obstacles({{cv::Rect(120, 80, 7, 60), poleM}}, classes, disparity);
    cv::Mat sky(240, v.width, CV_8U, cv::Scalar(200)), withPole = sky.clone();
    withPole(cv::Rect(122, 80, 3, 60)).setTo(120);
    const ground::RegionParams p;
    constexpr int spreadPx = 5;

    const auto pole = ground::buildRegions(classes, disparity, v, p, spreadPx, {}, {}, withPole);
    ASSERT_EQ(blockedColumns(pole), std::vector<int>{120});
    EXPECT_NEAR(pole.grids[6].zM, poleM, 1e-3);
    EXPECT_EQ(blockedColumns(ground::buildRegions(classes, disparity, v, p, spreadPx, {}, {}, {})), std::vector<int>{120})
        << "without an image nothing can tell a pole from a speck: kept";
    EXPECT_TRUE(blockedColumns(ground::buildRegions(classes, disparity, v, p, spreadPx, {}, {}, sky)).empty())
        << "no edge: what the erosion always erased";
    // A deeper camera's steps count in 255ths of its range: a 10-bit pole (200 -> 800, 120 -> 480) blocks, a 10-bit
    // step of 40 (10 levels of 255) is noise; counted in 65536ths both would be erased.
    cv::Mat tenBitPole, tenBitNoise;
    withPole.convertTo(tenBitPole, CV_16U, 4);
    cv::Mat faint = sky.clone();
    faint(cv::Rect(122, 80, 3, 60)).setTo(190);
    faint.convertTo(tenBitNoise, CV_16U, 4);
    EXPECT_EQ(blockedColumns(ground::buildRegions(classes, disparity, v, p, spreadPx, {}, {}, tenBitPole)),
              std::vector<int>{120});
    EXPECT_TRUE(blockedColumns(ground::buildRegions(classes, disparity, v, p, spreadPx, {}, {}, tenBitNoise)).empty());
    // Matched short of its edge, as the forest's branch tip was (2 px inside its end): no step across the run (columns
    // 120-126) or a pixel beyond it, the edge between columns 128 and 129. The edge counts up to 3 px beyond the run;
    // counted a pixel beyond, the component was erased. An edge 4 px beyond is not the component's.
    cv::Mat shortOfTheEdge = sky.clone();
    shortOfTheEdge(cv::Rect(100, 80, 29, 60)).setTo(120);
    EXPECT_EQ(blockedColumns(ground::buildRegions(classes, disparity, v, p, spreadPx, {}, {}, shortOfTheEdge)), std::vector<int>{120});
    cv::Mat fartherBeyond = sky.clone();
    fartherBeyond(cv::Rect(100, 80, 30, 60)).setTo(120);  // the edge between columns 129 and 130
    EXPECT_TRUE(blockedColumns(ground::buildRegions(classes, disparity, v, p, spreadPx, {}, {}, fartherBeyond)).empty());
    // Matched 10 px wide, spread mostly to its left (columns 113..122, the side the right camera cannot see): the
    // runs' middles (117) lie in the grid left of the pole, the image shows it in columns 122..124: its grid blocks.
    cv::Mat spreadLeft, spreadLeftDisparity;
    obstacles({{cv::Rect(113, 80, 10, 60), poleM}}, spreadLeft, spreadLeftDisparity);
    EXPECT_EQ(blockedColumns(ground::buildRegions(spreadLeft, spreadLeftDisparity, v, p, spreadPx, {}, {}, withPole)),
              std::vector<int>{120});
    // Matched 11 px wide on one row, the erosion leaves a pixel of it there, too small to keep: the pole stays.
    cv::Mat wider = classes.clone();
    wider(cv::Rect(118, 100, 11, 1)).setTo(ground::kObstacle);
    EXPECT_EQ(blockedColumns(ground::buildRegions(wider, disparity, v, p, spreadPx, {}, {}, withPole)), std::vector<int>{120});
    // A thin line on the ground with an edge (a lane marking) recedes along its rows, from 9 to 2 px here (3.7 to
    // 17 m): not an upright object, so it is erased as before (its nearest rows blocked a grid at 4 m on Karlsruhe).
    cv::Mat receding = disparity.clone();
    for (int y = 80; y < 140; ++y) receding(cv::Rect(120, y, 7, 1)).setTo(2.0 + 7.0 * (y - 80) / 59.0);
    EXPECT_TRUE(blockedColumns(ground::buildRegions(classes, receding, v, p, spreadPx, {}, {}, withPole)).empty());
    // An object wider than the window blocks on a plain image too: the image judges only what the erosion erases.
    cv::Mat wide, wideDisparity;
    obstacles({{cv::Rect(200, 80, 30, 60), 10.0}}, wide, wideDisparity);
    EXPECT_EQ(blockedColumns(ground::buildRegions(wide, wideDisparity, v, p, spreadPx, {}, {}, sky)),
              (std::vector<int>{200, 220}));

    cv::Mat speck, near;
    obstacles({{cv::Rect(120, 80, 7, 6), 1.0}}, speck, near);  // 42 px: at 1 m its 7 columns are 2.5 cm
    EXPECT_TRUE(blockedColumns(ground::buildRegions(speck, near, v, p, spreadPx, {}, {}, withPole)).empty())
        << "an edge does not make a speck an obstacle: regions.min_size_m still applies to it";
}

TEST(Regions, AWireAcrossTheViewBlocksEveryGridItCrosses) {
    // A wire is thin the other way: 3 rows tall, matched 13 rows tall by an 11 px window, and long. The sideways
    // erosion shortens it by half a window at each end only; every grid it crosses is blocked at its depth.
    const auto v = testView();
    const double wireM = 8.0;
    cv::Mat classes, disparity;
    obstacles({{cv::Rect(30, 100, 260, 13), wireM}}, classes, disparity);
    cv::Mat sky(240, v.width, CV_8U, cv::Scalar(200));
    sky(cv::Rect(30, 105, 260, 3)).setTo(60);
    const auto r = ground::buildRegions(classes, disparity, v, ground::RegionParams{}, 5, {}, {}, sky);
    for (const auto& g : r.grids) {
        const bool crossed = g.u2 > 30 + 5 && g.u1 < 290 - 5;  // the eroded ends
        EXPECT_EQ(g.blocked, crossed) << "grid " << g.u1;
        if (crossed) {
            EXPECT_NEAR(g.zM, wireM, 1e-3) << "grid " << g.u1;
        }
    }
}

namespace {

/// A level camera 1.5 m up (horizon on row 120, ground slope B / h = 0.08 px per row), f B = 33.6 px m: the floor is
/// seen (road, matched) from the bottom row up to row 170; above it, in columns 100-199, a plain wall that does not
/// match, and matched pixels beyond z_f (class free) left and right of it.
struct FloorScene {
    ground::ViewGeometry view;
    ground::FlightLevel level;
    cv::Mat classes, valid, disparity;
};
FloorScene floorEndingBeforeAPlainWall() {
    FloorScene f{{320, 280.0, 0.12, 160.0, 20.0}, {120.0, 0.5}, cv::Mat(240, 320, CV_8U, cv::Scalar(ground::kFree)),
                 cv::Mat(240, 320, CV_8U, cv::Scalar(0)), cv::Mat(240, 320, CV_32F, cv::Scalar(0.0f))};
    f.level.groundSlope = 0.08;
    for (int y = 170; y < 240; ++y) f.disparity.row(y).setTo(0.08f * (y - 120));
    f.classes(cv::Rect(0, 170, 320, 70)).setTo(ground::kRoad);
    f.valid(cv::Rect(0, 170, 320, 70)).setTo(255);
    f.valid(cv::Rect(0, 0, 100, 170)).setTo(255);
    f.valid(cv::Rect(200, 0, 120, 170)).setTo(255);
    return f;
}

}  // namespace

TEST(Regions, AGroundThatGoesOnUnmatchedBlocksWhereItEnds) {
    // A level camera 1.5 m up (horizon on row 120, ground slope B / h = 0.08 px per row), f B = 33.6 px m: the floor
    // is seen (road, matched) from the bottom row up to row 170 (d = 4.04 px, 8.3 m); above it, in columns 100-199,
    // a plain wall that does not match. With regions.hidden_ground_blocks the grids in front of it are blocked at
    // the depth of the floor last seen (row 170, 8.4 m; the unmatched run starts on row 169, 8.6 m); without it, or
    // where the rows above the floor are matched, they are free.
    auto [v, level, classes, valid, disparity] = floorEndingBeforeAPlainWall();
    ground::RegionParams p;
    p.hiddenGroundBlocks = false;
    const auto off = ground::buildRegions(classes, disparity, v, p, 0, valid, level);
    for (const auto& g : off.grids) EXPECT_FALSE(g.blocked) << "columns " << g.u1;
    p.hiddenGroundBlocks = true;
    const auto on = ground::buildRegions(classes, disparity, v, p, 0, valid, level);
    for (const auto& g : on.grids) {
        const bool inFront = g.u1 >= 100 && g.u2 <= 200;
        EXPECT_EQ(g.blocked, inFront) << "columns " << g.u1;
        EXPECT_EQ(g.groundHidden, inFront) << "columns " << g.u1;
        if (inFront) {
            EXPECT_NEAR(g.zM, 33.6 / (0.08 * 50), 1e-6);
        }
    }
    // With the wall matched, the matcher's unmatched bottom rows are below the seen ground, not above it: they
    // hide nothing.
    cv::Mat border = valid.clone(), borderClasses = classes.clone();
    border(cv::Rect(100, 0, 100, 170)).setTo(255);
    border(cv::Rect(0, 230, 320, 10)).setTo(0);
    borderClasses(cv::Rect(0, 230, 320, 10)).setTo(ground::kFree);
    for (const auto& g : ground::buildRegions(borderClasses, disparity, v, p, 0, border, level).grids) EXPECT_FALSE(g.blocked) << "columns " << g.u1;
    // The matcher's unmatched left border (columns 0-11, top to bottom: no right-image column there) hides nothing:
    // its ground was never seen. Counted, it made more than half of rows 169-166 unmatched in the first grid.
    cv::Mat leftBorder = border.clone(), leftBorderClasses = borderClasses.clone();
    leftBorder(cv::Rect(0, 0, 12, 240)).setTo(0);
    leftBorderClasses(cv::Rect(0, 0, 12, 240)).setTo(ground::kFree);
    for (const auto& g : ground::buildRegions(leftBorderClasses, disparity, v, p, 0, leftBorder, level).grids)
        EXPECT_FALSE(g.blocked) << "columns " << g.u1;
    // A drone high above its ground (none of the rows' ground within z_f: a slope of 0.01 puts row 239 at 28 m)
    // sees no ground to judge, and without the profile's slope nothing is judged either.
    level.groundSlope = 0.01;
    for (const auto& g : ground::buildRegions(classes, disparity, v, p, 0, valid, level).grids) EXPECT_FALSE(g.blocked) << "columns " << g.u1;
    level.groundSlope = 0;
    for (const auto& g : ground::buildRegions(classes, disparity, v, p, 0, valid, level).grids) EXPECT_FALSE(g.blocked) << "columns " << g.u1;
}

TEST(Regions, AGroundThatGoesOnUnmatchedHidesNothingWhereTheViewGoesOnPastIt) {
    // The scene of AGroundThatGoesOnUnmatchedBlocksWhereItEnds (floor seen up to row 170, 8.4 m; unmatched above it in
    // columns 100-199, the run from row 169), but rows 120-139 of those columns (between the floor's end and the
    // horizon on row 120: 20 of 50 rows) are matched at 1.5 px (22 m, beyond z_f: class free), as cars and facades
    // beyond a road too plain to match are. Where the left image shows contrast there, the view goes on past the
    // floor's end and nothing is hidden; on a plain image the same matches are what a noisy camera makes of a plain
    // wall, and the wall stays.
    const auto [v, level, classes, valid, disparity] = floorEndingBeforeAPlainWall();
    const auto matchBeyond = [&](int rows, float d, cv::Rect plain = {}) {
        cv::Mat m = valid.clone(), dm = disparity.clone();
        m(cv::Rect(100, 120, 100, rows)).setTo(255);
        dm(cv::Rect(100, 120, 100, rows)).setTo(d);
        if (!plain.empty()) m(plain).setTo(0);
        return std::pair{m, dm};
    };
    cv::Mat textured(240, 320, CV_8U), plain(240, 320, CV_8U, cv::Scalar(128));
    for (int y = 0; y < 240; ++y)
        for (int x = 0; x < 320; ++x) textured.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>((x * 37 + y * 91) % 256);
    ground::RegionParams p;
    ASSERT_TRUE(p.hiddenGroundBlocks) << "on by default";
    const auto blockedInFront = [&](const std::pair<cv::Mat, cv::Mat>& matched, const cv::Mat& gray) {
        int blocked = 0;
        for (const auto& g : ground::buildRegions(classes, matched.second, v, p, 0, matched.first, level, gray).grids) {
            if (g.u1 < 100 || g.u2 > 200) {
                EXPECT_FALSE(g.blocked) << "columns " << g.u1;
                continue;
            }
            blocked += g.blocked;
            if (g.blocked) {
                EXPECT_TRUE(g.groundHidden) << "columns " << g.u1;
                EXPECT_NEAR(g.zM, 33.6 / (0.08 * 50), 1e-6) << "columns " << g.u1 << ": the floor last seen";
            }
        }
        return blocked;
    };
    const auto past = matchBeyond(20, 1.5f);
    EXPECT_EQ(blockedInFront(past, textured), 0) << "seen past the floor's end";
    EXPECT_EQ(blockedInFront(past, plain), 5) << "a plain wall's specks show no view past it";
    EXPECT_EQ(blockedInFront(past, cv::Mat()), 5) << "without an image nothing is seen past";
    EXPECT_EQ(blockedInFront(matchBeyond(4, 1.5f), textured), 5) << "4 of 50 rows matched beyond: under a tenth";
    EXPECT_EQ(blockedInFront(matchBeyond(6, 1.5f), textured), 0) << "6 of 50 rows: over a tenth";
    EXPECT_EQ(blockedInFront(matchBeyond(20, 3.8f), textured), 5) << "matched nearer than the floor's end: a wall that matches";
    // A plain pillar over columns 130-149 that matches nowhere: the two grids it covers half of stay blocked.
    EXPECT_EQ(blockedInFront(matchBeyond(20, 1.5f, cv::Rect(130, 0, 20, 170)), textured), 2);
    // A 16-bit image's contrast counts in 255ths of 12 bits: a 10-bit full-range texture still shows the view, a
    // faint one (40 levels of 1023) does not.
    cv::Mat tenBit, faint;
    textured.convertTo(tenBit, CV_16U, 4.0);
    textured.convertTo(faint, CV_16U, 40.0 / 255.0, 500.0);
    faint.at<std::uint16_t>(0, 0) = 1023;
    EXPECT_EQ(blockedInFront(past, tenBit), 0);
    EXPECT_EQ(blockedInFront(past, faint), 5);
}

TEST(Regions, ObstaclesAboveTheFlightLevelDoNotBlock) {
    // A level camera (horizon on row 120), f B = 33.6 px m. A ceiling band over rows 0-40 at 4 m (d = 8.4 px) is
    // 1.1-1.7 m above the camera: left out at the default 1 m clearance, so every grid is free; a pillar at the same
    // depth from row 0 to 200 still blocks (its rows below ~46 are within the flight level).
    const ground::ViewGeometry v{320, 280.0, 0.12, 160.0, 20.0};
    const ground::FlightLevel level{120.0, 0.5};
    cv::Mat classes(240, 320, CV_8U, cv::Scalar(ground::kFree)), disparity(240, 320, CV_32F, cv::Scalar(8.4f));
    classes(cv::Rect(0, 0, 320, 41)).setTo(ground::kObstacle);
    const ground::RegionParams p;
    auto blockedGrids = [](const ground::Regions& r) {
        int n = 0;
        for (const auto& g : r.grids) n += g.blocked;
        return n;
    };
    const auto ceiling = ground::buildRegions(classes, disparity, v, p, 0, {}, level);
    EXPECT_EQ(blockedGrids(ceiling), 0);
    EXPECT_EQ(ceiling.aboveFlightLevelPx, 320 * 41);
    ASSERT_TRUE(ceiling.flightLevel);
    EXPECT_EQ(ceiling.flightLevel->horizonRow, 120.0);
    EXPECT_FALSE(ceiling.waypoint.rotate);
    // Without a level (no road profile in the frame), or with the band off, the ceiling blocks every grid.
    EXPECT_EQ(blockedGrids(ground::buildRegions(classes, disparity, v, p)), 16);
    EXPECT_FALSE(ground::buildRegions(classes, disparity, v, p).flightLevel);
    ground::RegionParams off = p;
    off.flightBand = false;
    EXPECT_EQ(blockedGrids(ground::buildRegions(classes, disparity, v, off, 0, {}, level)), 16);
    // A higher clearance takes the ceiling's lower rows back in.
    ground::RegionParams high = p;
    high.clearanceAboveM = 1.5;
    EXPECT_EQ(blockedGrids(ground::buildRegions(classes, disparity, v, high, 0, {}, level)), 16);

    classes(cv::Rect(200, 0, 10, 201)).setTo(ground::kObstacle);
    const auto pillar = ground::buildRegions(classes, disparity, v, p, 0, {}, level);
    EXPECT_EQ(blockedGrids(pillar), 1);
    EXPECT_NEAR(pillar.grids[10].zM, 4.0, 0.01);
    // A broken (negative) baseline cannot place a pixel: nothing is left out.
    ground::ViewGeometry broken = v;
    broken.baselineM = -0.12;
    EXPECT_EQ(ground::buildRegions(classes, disparity, broken, p, 0, {}, level).aboveFlightLevelPx, 0);
}

TEST(Regions, TheFlightLevelFollowsARolledHorizon) {
    // The road profile of a rolled camera: s1 0.08, s2 -0.008 px per column from x0 159.5, horizon row 120 there,
    // so the horizon runs from row 104 at the left edge to row 136 at the right (0.1 rows per column). A band of
    // obstacle at 10 m (d = 3.36 px) over rows 96-100: on the right it is 1.2-1.4 m above the camera (left out at
    // 1 m), on the left 0.1-0.3 m (it stays and blocks); with a level horizon at row 120 all of it would stay.
    const ground::ViewGeometry v{320, 280.0, 0.12, 160.0, 20.0};
    const auto rolled = ground::flightLevelOf(-0.08 * 120, 0.08, 120.0, 280.0, 0.5, -0.008, 159.5);
    ASSERT_TRUE(rolled);
    EXPECT_NEAR(rolled->horizonAt(0), 104.05, 1e-9);
    EXPECT_NEAR(rolled->horizonAt(319), 135.95, 1e-9);
    cv::Mat classes(240, 320, CV_8U, cv::Scalar(ground::kFree)), disparity(240, 320, CV_32F, cv::Scalar(3.36f));
    classes(cv::Rect(0, 96, 320, 5)).setTo(ground::kObstacle);
    ground::RegionParams p;
    p.minSizeM = 0;
    const auto r = ground::buildRegions(classes, disparity, v, p, 0, {}, rolled);
    EXPECT_TRUE(r.grids.front().blocked);
    EXPECT_FALSE(r.grids.back().blocked);
    EXPECT_GT(r.aboveFlightLevelPx, 0);
    EXPECT_LT(r.aboveFlightLevelPx, 320 * 5);
    const auto level = ground::flightLevelOf(-0.08 * 120, 0.08, 120.0, 280.0, 0.5);
    EXPECT_EQ(ground::buildRegions(classes, disparity, v, p, 0, {}, level).aboveFlightLevelPx, 0);
}

TEST(Regions, MatchingNoiseKeepsFarPointsAtTheFlightLevel) {
    // At 15 m (d = 2.24 px) rows 90-100 are 1.18-1.61 m above the camera by their disparity alone; raised by 0.5 px
    // of matching noise rows 98-100 come out under 1 m and stay in (a far height is uncertain: never drop it on a
    // guess). With no noise allowed the whole block is left out.
    const ground::ViewGeometry v{320, 280.0, 0.12, 160.0, 20.0};
    cv::Mat classes(240, 320, CV_8U, cv::Scalar(ground::kFree)), disparity(240, 320, CV_32F, cv::Scalar(2.24f));
    classes(cv::Rect(60, 90, 20, 11)).setTo(ground::kObstacle);
    const ground::RegionParams p;
    const auto noisy = ground::buildRegions(classes, disparity, v, p, 0, {}, ground::FlightLevel{120.0, 0.5});
    EXPECT_EQ(noisy.aboveFlightLevelPx, 20 * 8);
    EXPECT_TRUE(noisy.grids[3].blocked);
    const auto exact = ground::buildRegions(classes, disparity, v, p, 0, {}, ground::FlightLevel{120.0, 0.0});
    EXPECT_EQ(exact.aboveFlightLevelPx, 20 * 11);
    EXPECT_FALSE(exact.grids[3].blocked);
}

TEST(Regions, TheFlightLevelComesFromAPlausibleHorizon) {
    // d = s0 + s1 v reaches 0 on row -s0 / s1; a profile without a horizon, or one more than 45 deg of pitch from
    // the principal row, gives no flight level (every obstacle pixel then counts).
    const auto level = ground::flightLevelOf(-60.0, 0.5, 120.0, 280.0, 0.5);
    ASSERT_TRUE(level);
    EXPECT_DOUBLE_EQ(level->horizonRow, 120.0);
    EXPECT_DOUBLE_EQ(level->disparityNoisePx, 0.5);
    EXPECT_FALSE(ground::flightLevelOf(-60.0, 0.0, 120.0, 280.0, 0.5));
    EXPECT_FALSE(ground::flightLevelOf(-60.0, -0.5, 120.0, 280.0, 0.5));
    EXPECT_FALSE(ground::flightLevelOf(-250.0, 0.5, 120.0, 280.0, 0.5));  // horizon on row 500: 380 px below cy
    EXPECT_TRUE(ground::flightLevelOf(50.0, 0.5, 120.0, 280.0, 0.5));     // row -100: 220 px above cy, under f
    EXPECT_FALSE(ground::flightLevelOf(100.0, 0.5, 120.0, 280.0, 0.5));   // row -200: 320 px above cy, over f
    EXPECT_FALSE(ground::flightLevelAt(std::nan(""), 120.0, 280.0, 0.5));
}

TEST(Regions, KOfNConfirmationHoldsBackOneFrameSpecksButNotRealObstacles) {
    // sectors.confirm_frames 2 of sectors.confirm_window 3: an obstacle seen in one frame only is unknown for
    // that frame (never free, never a distance); one seen in consecutive frames is blocked from its second frame
    // on, at the nearest of the frames' distances, and one missed frame does not free it.
    const ground::ViewGeometry v{320, 280.0, 0.12, 160.0, 20.0};
    ground::RegionParams p;
    auto frame = [&](bool obstacle, float d) {
        cv::Mat classes(240, 320, CV_8U, cv::Scalar(ground::kFree)), disparity(240, 320, CV_32F, cv::Scalar(1.0f));
        if (obstacle) {
            classes(cv::Rect(150, 80, 20, 60)).setTo(ground::kObstacle);
            disparity(cv::Rect(150, 80, 20, 60)).setTo(d);
        }
        return ground::buildRegions(classes, disparity, v, p);
    };
    const std::size_t ahead = 7;  // columns 140..160 of 16 grids of 20 px hold the obstacle's left part
    ground::GridConfirmation confirm;
    auto once = frame(true, 11.2f);  // 3 m
    ASSERT_TRUE(once.grids[ahead].blocked);
    confirm.apply(once, v, p, 0, 0.0);
    EXPECT_FALSE(once.grids[ahead].blocked);
    EXPECT_FALSE(once.grids[ahead].seen) << "unconfirmed is unknown, not free";
    EXPECT_EQ(once.sectorsCm[0], ground::kSectorUnknown);
    auto gone = frame(false, 0);
    confirm.apply(gone, v, p, 1, 0.1);
    EXPECT_FALSE(gone.grids[ahead].blocked);
    auto gone2 = frame(false, 0);
    confirm.apply(gone2, v, p, 2, 0.2);
    EXPECT_FALSE(gone2.grids[ahead].blocked) << "the one-frame speck never reached the sectors";
    EXPECT_EQ(gone2.sectorsCm[0], gone2.maxDistanceCm + 1);
    // A real obstacle approaching: 3 m, then 2.8 m.
    auto first = frame(true, 11.2f);
    confirm.apply(first, v, p, 3, 0.3);
    EXPECT_FALSE(first.grids[ahead].blocked);
    auto second = frame(true, 12.0f);
    confirm.apply(second, v, p, 4, 0.4);
    ASSERT_TRUE(second.grids[ahead].blocked) << "confirmed in its second frame";
    EXPECT_NEAR(second.grids[ahead].zM, 2.8, 0.01);
    auto missed = frame(false, 0);  // one frame without it (a matcher dropout)
    confirm.apply(missed, v, p, 5, 0.5);
    EXPECT_TRUE(missed.grids[ahead].blocked);
    EXPECT_NEAR(missed.grids[ahead].zM, 2.8, 0.01);
    EXPECT_LE(missed.sectorsCm[0], 281);
}

TEST(Regions, TheSameFrameAgainDoesNotConfirmItself) {
    // The desk app re-processes a paused frame after each parameter change: that is one frame, not k.
    const ground::ViewGeometry v{320, 280.0, 0.12, 160.0, 20.0};
    ground::RegionParams p;
    cv::Mat classes(240, 320, CV_8U, cv::Scalar(ground::kFree)), disparity(240, 320, CV_32F, cv::Scalar(11.2f));
    classes(cv::Rect(150, 80, 20, 60)).setTo(ground::kObstacle);
    ground::GridConfirmation confirm;
    for (int i = 0; i < 5; ++i) {
        auto r = ground::buildRegions(classes, disparity, v, p);
        confirm.apply(r, v, p, 0, 0.0);  // frame 0 each time
        EXPECT_FALSE(r.grids[7].blocked) << "pass " << i;
        EXPECT_FALSE(r.grids[7].seen) << "pass " << i;
    }
    auto next = ground::buildRegions(classes, disparity, v, p);
    confirm.apply(next, v, p, 1, 0.1);
    EXPECT_TRUE(next.grids[7].blocked);
}

// KITTI 000005: rows of trees and facades receding along the street outweighed the road in V-disparity, and the fit
// took their band (0.035 px/row: a camera 15 m above the ground) for it. Knowing the baseline, a profile flatter than
// B / ground.max_camera_height_m is refused and the road is found.
TEST(RoadProfile, ABandFlatterThanTheHighestCameraIsNotTheGround) {
    const int w = 400, h = 300;
    const double b = 0.5, height = 1.6, v0 = 120;
    cv::Mat d(h, w, CV_32F), valid(h, w, CV_8U, cv::Scalar(255));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double ground = b * (y - v0) / height;
            // Two thirds of every row: the band, growing 0.035 px per row; it stands nearer than the ground down to
            // row 285 (a camera sees nothing beyond the ground in its nearest rows).
            const bool trees = x < 2 * w / 3;
            d.at<float>(y, x) = trees ? static_cast<float>(40 + 0.035 * y) : ground < 0.5 ? 6.0f : static_cast<float>(ground);
        }
    const cv::Mat v = ground::vDisparity(d, valid, 127);
    const auto blind = ground::fitRoadProfile(v, d, valid, ground::GroundParams{});
    ASSERT_TRUE(blind.has_value());
    EXPECT_LT(blind->s1, 0.1);  // the band: what the fit took before it knew the camera
    const auto profile = ground::fitRoadProfile(v, d, valid, ground::GroundParams{}, b);
    ASSERT_TRUE(profile.has_value());
    EXPECT_NEAR(profile->s1, b / height, 0.02 * b / height);
    EXPECT_NEAR(ground::flattestGroundSlope(ground::GroundParams{}, b), b / 4.0, 1e-12);  // the default 4 m camera
    EXPECT_DOUBLE_EQ(ground::flattestGroundSlope(ground::GroundParams{}, 0), ground::GroundParams{}.minSlope);
}
