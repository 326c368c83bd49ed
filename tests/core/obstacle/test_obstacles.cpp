// The sphere obstacle path against the synthetic scenes' exact ground truth.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "calib/calibration.hpp"
#include "calib/rectifier.hpp"
#include "obstacle/obstacles.hpp"
#include "sim/scene.hpp"

using namespace parallax;

namespace {

struct SceneSetup {
    sim::Scene scene;
    calib::Rectifier rectifier;
};

SceneSetup floatingScene() {
    SceneSetup s;
    s.scene.spec.ground = false;
    s.scene.spec.frames = 30;
    auto add = [&](sim::ObstacleKind kind, cv::Vec3d centre, cv::Vec3d half) {
        sim::Obstacle o;
        o.id = static_cast<int>(s.scene.obstacles.size()) + 1;
        o.kind = kind;
        o.center = centre;
        o.halfSize = half;
        s.scene.obstacles.push_back(o);
    };
    add(sim::ObstacleKind::Sphere, {0.3, -0.2, 7.0}, {0.5, 0.5, 0.5});
    add(sim::ObstacleKind::Box, {-1.6, 0.3, 9.0}, {0.4, 0.5, 0.4});
    add(sim::ObstacleKind::Pole, {1.9, 0.0, 10.5}, {0.12, 1.2, 0.12});
    EXPECT_TRUE(s.rectifier.configure(sim::calibrationOf(s.scene.spec), {}).isOk());
    return s;
}

/// Exact disparity of a frame as the engine's float + mask form (sky is invalid).
void exactDisparity(const sim::RenderedPair& r, cv::Mat& disparity, cv::Mat& valid) {
    disparity = r.disparity.clone();
    valid = r.disparity > 0;
}

}  // namespace

TEST(Obstacles, ReprojectionEqualsOpenCvsReprojectImageTo3D) {
    calib::StereoCalibration c;
    c.imageSize = {64, 48};
    c.K1 = (cv::Mat_<double>(3, 3) << 300, 0, 30, 0, 300, 25, 0, 0, 1);
    c.K2 = c.K1.clone();
    c.D1 = cv::Mat::zeros(1, 5, CV_64F);
    c.D2 = cv::Mat::zeros(1, 5, CV_64F);
    cv::Rodrigues(cv::Vec3d(0.01, 0.02, 0), c.R);  // not rectified: a general Q
    c.T = (cv::Mat_<double>(3, 1) << -0.1, 0.002, 0.001);
    calib::Rectifier r;
    ASSERT_TRUE(r.configure(c, {}).isOk());
    cv::Mat d(48, 64, CV_32F), valid(48, 64, CV_8U, cv::Scalar(255)), points, depth, ref;
    cv::randu(d, 1, 60);
    obstacle::reproject(d, valid, r.Q(), points, depth);
    cv::reprojectImageTo3D(d, ref, r.Q(), false, CV_32F);
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 64; ++x) {
            const cv::Vec3f a = points.at<cv::Vec3f>(y, x), b = ref.at<cv::Vec3f>(y, x);
            ASSERT_LT(cv::norm(a - b), 1e-5 * cv::norm(b)) << x << "," << y;
            ASSERT_NEAR(depth.at<float>(y, x), cv::norm(b), 1e-5 * cv::norm(b));
        }
}

TEST(Obstacles, LookaheadFollowsTheStoppingDistance) {
    obstacle::ThresholdParams p;
    p.reactionS = 0.5;
    p.brakeMps2 = 4.0;
    p.marginM = 1.0;
    p.minM = 2.0;
    p.maxM = 20.0;
    EXPECT_DOUBLE_EQ(p.lookahead(0.0), 2.0);                           // hovering: the minimum
    EXPECT_DOUBLE_EQ(p.lookahead(4.0), 4.0 * 0.5 + 16.0 / 8.0 + 1.0);  // 5 m
    EXPECT_DOUBLE_EQ(p.lookahead(100.0), 20.0);                        // clamped
    EXPECT_DOUBLE_EQ(p.lookahead(std::nan("")), 2.0);                  // unknown speed never shrinks below hover
    EXPECT_DOUBLE_EQ(p.lookahead(-3.0), 2.0);
}

TEST(Obstacles, SpheresMatchGroundTruthWithExactDisparity) {
    SceneSetup s = floatingScene();
    obstacle::DetectParams params;
    int checked = 0;
    double worstCentre = 0, worstRadius = 0;
    for (int f = 0; f < s.scene.spec.frames; f += 3) {
        const sim::RenderedPair r = sim::renderFrame(s.scene, f);
        cv::Mat d, valid, points, depth, labels;
        exactDisparity(r, d, valid);
        obstacle::reproject(d, valid, s.rectifier.Q(), points, depth);
        const cv::Mat mask = obstacle::thresholdDepth(depth, 12.0);
        const auto found = obstacle::detectObstacles(mask, points, depth, params, 2.0, labels);
        const cv::Vec3d cam = sim::cameraPosition(s.scene.spec, f / s.scene.spec.fps);
        for (const auto& o : s.scene.obstacles) {
            const cv::Vec3d truth = o.center - cam;
            const double distance = cv::norm(truth);
            // Each ground-truth obstacle inside the look-ahead distance and at least 20 px wide must be found.
            const sim::Silhouette seen = sim::silhouetteOf(r, o.id, s.scene.spec);
            if (seen.pixels == 0 || seen.farthestM >= 12.0 || seen.bbox.width < 20) continue;
            const obstacle::Obstacle* best = nullptr;
            for (const auto& g : found)
                if (!best || cv::norm(g.centerM - truth) < cv::norm(best->centerM - truth)) best = &g;
            ASSERT_NE(best, nullptr) << "frame " << f << ": obstacle " << o.id << " not detected";
            // Cut by the image border, an obstacle cannot be modelled from what is visible: detection only.
            if (seen.truncated) continue;
            const double centreError = cv::norm(best->centerM - truth) / distance;
            const double radiusError = std::abs(best->radiusM - o.boundingRadius()) / o.boundingRadius();
            worstCentre = std::max(worstCentre, centreError);
            worstRadius = std::max(worstRadius, radiusError);
            EXPECT_LE(centreError, 0.03) << "frame " << f << " " << sim::kindName(o.kind) << " centre " << best->centerM << " truth " << truth;
            EXPECT_LE(radiusError, 0.10) << "frame " << f << " " << sim::kindName(o.kind) << " radius " << best->radiusM << " truth "
                                         << o.boundingRadius();
            EXPECT_LE(best->nearestM, distance);
            ++checked;
        }
    }
    EXPECT_GT(checked, 15);
    RecordProperty("worst_centre_error", std::to_string(worstCentre));
    RecordProperty("worst_radius_error", std::to_string(worstRadius));
}

TEST(Obstacles, NothingInsideTheLookaheadReportsNothing) {
    SceneSetup s = floatingScene();
    const sim::RenderedPair r = sim::renderFrame(s.scene, 0);
    cv::Mat d, valid, points, depth, labels;
    exactDisparity(r, d, valid);
    obstacle::reproject(d, valid, s.rectifier.Q(), points, depth);
    const auto found = obstacle::detectObstacles(obstacle::thresholdDepth(depth, 5.0), points, depth, {}, 2.0, labels);
    EXPECT_TRUE(found.empty());
}

TEST(Obstacles, GroundInsideTheLookaheadIsReportedByThisPath) {
    sim::Scene scene;
    scene.spec.ground = true;  // nothing but ground: visible from 1.5 / tan(23 deg) ~ 3.5 m on
    calib::Rectifier rect;
    const auto& sp = scene.spec;
    ASSERT_TRUE(rect.configure(sim::calibrationOf(sp), {}).isOk());
    const sim::RenderedPair r = sim::renderFrame(scene, 0);
    cv::Mat d, valid, points, depth, labels;
    exactDisparity(r, d, valid);
    obstacle::reproject(d, valid, rect.Q(), points, depth);
    EXPECT_TRUE(obstacle::detectObstacles(obstacle::thresholdDepth(depth, 3.0), points, depth, {}, 2.0, labels).empty());
    const auto ground = obstacle::detectObstacles(obstacle::thresholdDepth(depth, 6.0), points, depth, {}, 2.0, labels);
    ASSERT_EQ(ground.size(), 1u);
    EXPECT_GT(ground[0].centerM[1], 1.0);  // below the camera
    EXPECT_GT(ground[0].bbox.width, sp.width * 9 / 10);
}

TEST(Obstacles, IdsStayStableOverAHundredFrameApproach) {
    SceneSetup s = floatingScene();
    s.scene.spec.frames = 100;
    s.scene.spec.speedMps = 0.5;  // 5 m in 100 frames
    s.scene.spec.width = 160;     // a quarter of the pixels: the test renders 100 frames
    s.scene.spec.height = 120;
    s.scene.spec.focalPx = 140;
    ASSERT_TRUE(s.rectifier.configure(sim::calibrationOf(s.scene.spec), {}).isOk());
    obstacle::ObstacleTracker tracker;
    std::map<int, int> idOf;  // ground-truth id -> engine id
    int frames = 0;
    for (int f = 0; f < 100; ++f) {
        const sim::RenderedPair r = sim::renderFrame(s.scene, f);
        cv::Mat d, valid, points, depth, labels;
        exactDisparity(r, d, valid);
        obstacle::reproject(d, valid, s.rectifier.Q(), points, depth);
        auto found = obstacle::detectObstacles(obstacle::thresholdDepth(depth, 12.0), points, depth, {}, 0.5, labels);
        tracker.assign(found, 1.0, s.scene.spec.speedMps / s.scene.spec.fps);
        const cv::Vec3d cam = sim::cameraPosition(s.scene.spec, f / s.scene.spec.fps);
        for (const auto& g : found) {
            int nearest = -1;
            double best = 1e9;
            for (const auto& o : s.scene.obstacles)
                if (cv::norm(o.center - cam - g.centerM) < best) {
                    best = cv::norm(o.center - cam - g.centerM);
                    nearest = o.id;
                }
            if (!idOf.count(nearest)) idOf[nearest] = g.id;
            EXPECT_EQ(idOf[nearest], g.id) << "frame " << f << ": ground-truth obstacle " << nearest << " changed id";
        }
        ++frames;
    }
    EXPECT_EQ(idOf.size(), 3u);
    EXPECT_EQ(frames, 100);
}

TEST(Obstacles, OutlineSpreadIsMeasuredAgainstTheImageEdges) {
    // A textured disk on a flat background; the "matched" component is the disk grown by 4 px (a window
    // matcher's spread over a textureless background): the spread found is those 4 px.
    cv::Mat grey(120, 160, CV_8U, cv::Scalar(40));
    cv::Mat texture(120, 160, CV_8U);
    cv::randu(texture, 100, 220);
    cv::Mat disk(grey.size(), CV_8U, cv::Scalar(0));
    cv::circle(disk, {80, 60}, 30, cv::Scalar(255), cv::FILLED);
    texture.copyTo(grey, disk);
    cv::Mat grown;
    cv::dilate(disk, grown, cv::getStructuringElement(cv::MORPH_ELLIPSE, {9, 9}));
    std::vector<cv::Point> members;
    cv::findNonZero(grown, members);
    const cv::Rect box = cv::boundingRect(members);
    EXPECT_NEAR(obstacle::outlineSpreadPx(members, box, grey, 10), 4.0, 1.0);
    // Exactly on the edges: no spread; no guide image: none measured.
    std::vector<cv::Point> exact;
    cv::findNonZero(disk, exact);
    EXPECT_NEAR(obstacle::outlineSpreadPx(exact, cv::boundingRect(exact), grey, 10), 0.0, 1.0);
    EXPECT_EQ(obstacle::outlineSpreadPx(members, box, cv::Mat(), 10), 0.0);
}

TEST(Obstacles, SpecksSmallerThanThePhysicalSizeAreNotObstacles) {
    // A flat plane at 1 m with two patches in the mask: 6x6 px (2 cm across at f = 280) and 80x80 px (29 cm).
    // obstacle.min_size_m 0.2 keeps the large one only; 0 keeps both.
    const double f = 280, b = 0.12;
    const cv::Mat Q = (cv::Mat_<double>(4, 4) << 1, 0, 0, -160, 0, 1, 0, -120, 0, 0, 0, f, 0, 0, 1.0 / b, 0);
    cv::Mat d(240, 320, CV_32F, cv::Scalar(static_cast<float>(f * b / 1.0))), valid(240, 320, CV_8U, cv::Scalar(255)), points, depth, labels;
    obstacle::reproject(d, valid, Q, points, depth);
    cv::Mat mask(240, 320, CV_8U, cv::Scalar(0));
    mask(cv::Rect(20, 20, 6, 6)).setTo(255);
    mask(cv::Rect(150, 100, 80, 80)).setTo(255);
    obstacle::DetectParams p;
    p.minAreaPx = 1;
    const auto found = obstacle::detectObstacles(mask, points, depth, p, 0.0, labels);
    ASSERT_EQ(found.size(), 1u);
    EXPECT_GT(found[0].bbox.width, 70);
    p.minSizeM = 0;
    EXPECT_EQ(obstacle::detectObstacles(mask, points, depth, p, 0.0, labels).size(), 2u);
}
