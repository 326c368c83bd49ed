#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>

#include "ground/ground.hpp"
#include "sim/scene.hpp"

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

TEST(RoadProfile, NoGroundGivesNoProfileAndNoRoadClass) {
    cv::Mat d, valid, ids;
    sim::Scene scene;
    exactFrame(false, d, valid, ids, scene);
    const auto profile = ground::fitRoadProfile(ground::vDisparity(d, valid, 63), d, valid, ground::GroundParams{});
    EXPECT_FALSE(profile.has_value());
    ground::FuzzyRoadTable t;
    t.build({}, 64, d.rows);
    const cv::Mat classes = ground::classify(d, valid, profile, t, {}, 280 * 0.12 / 20.0);
    EXPECT_EQ(cv::countNonZero(classes == ground::kRoad), 0);
    EXPECT_GT(cv::countNonZero(classes == ground::kObstacle), 100);
}

TEST(Classify, GroundIsRoadAndObstaclesAreObstacles) {
    cv::Mat d, valid, ids;
    sim::Scene scene;
    exactFrame(true, d, valid, ids, scene);
    const auto profile = ground::fitRoadProfile(ground::vDisparity(d, valid, 63), d, valid, ground::GroundParams{});
    ASSERT_TRUE(profile.has_value());
    ground::FuzzyRoadTable t;
    t.build(sceneFuzzy(), 64, d.rows);
    const double tOf = scene.spec.focalPx * scene.spec.baselineM / 20.0;
    const cv::Mat classes = ground::classify(d, valid, profile, t, sceneFuzzy(), tOf);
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
