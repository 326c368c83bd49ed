#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "base/pfm.hpp"
#include "calib/calibration.hpp"
#include "sim/clip.hpp"
#include "sim/scene.hpp"
#include "support/test_support.hpp"

using namespace parallax;
using namespace parallax::sim;

TEST(SimScene, SameSeedSameSceneOtherSeedOtherScene) {
    SceneSpec a;
    const Scene s1 = makeScene(a), s2 = makeScene(a);
    ASSERT_EQ(s1.obstacles.size(), s2.obstacles.size());
    for (std::size_t i = 0; i < s1.obstacles.size(); ++i) EXPECT_EQ(s1.obstacles[i].center, s2.obstacles[i].center);
    a.seed = 2;
    const Scene s3 = makeScene(a);
    EXPECT_NE(s1.obstacles[0].center, s3.obstacles[0].center);
    EXPECT_GE(s1.obstacles.size(), 4u);
    const RenderedPair r1 = renderFrame(s1, 3), r2 = renderFrame(s2, 3);
    EXPECT_EQ(cv::norm(r1.left, r2.left, cv::NORM_INF), 0.0);
}

TEST(SimScene, GroundTruthDisparityIsFocalTimesBaselineOverDepth) {
    const Scene scene = makeScene(SceneSpec{});
    const RenderedPair r = renderFrame(scene, 0);
    const double fb = scene.spec.focalPx * scene.spec.baselineM;
    int obstaclePixels = 0;
    for (int v = 0; v < r.depth.rows; ++v)
        for (int u = 0; u < r.depth.cols; ++u) {
            const int id = r.objectId.at<int>(v, u);
            if (id < 0) {
                EXPECT_EQ(r.disparity.at<float>(v, u), 0.f);
                continue;
            }
            if (id > 0) ++obstaclePixels;
            EXPECT_NEAR(r.disparity.at<float>(v, u) * r.depth.at<float>(v, u), fb, 1e-4 * fb);
        }
    EXPECT_GT(obstaclePixels, 100);
}

TEST(SimScene, SphereDepthMatchesAnIndependentIntersection) {
    const Scene scene = makeScene(SceneSpec{});
    const RenderedPair r = renderFrame(scene, 0);
    const auto& s = scene.spec;
    int checked = 0;
    for (const auto& o : scene.obstacles) {
        if (o.kind != ObstacleKind::Sphere) continue;
        // Pixel where the sphere centre projects; the ray there hits the front of the sphere.
        const double cx = (s.width - 1) / 2.0, cy = (s.height - 1) / 2.0;
        const int u = static_cast<int>(std::lround(s.focalPx * o.center[0] / o.center[2] + cx));
        const int v = static_cast<int>(std::lround(s.focalPx * o.center[1] / o.center[2] + cy));
        if (u < 0 || v < 0 || u >= s.width || v >= s.height || r.objectId.at<int>(v, u) != o.id) continue;
        const cv::Vec3d dir((u - cx) / s.focalPx, (v - cy) / s.focalPx, 1.0);
        // |t*dir - c|^2 = r^2, nearest root.
        const double a = dir.dot(dir), b = -2 * dir.dot(o.center), c = o.center.dot(o.center) - o.halfSize[0] * o.halfSize[0];
        const double t = (-b - std::sqrt(b * b - 4 * a * c)) / (2 * a);
        EXPECT_NEAR(r.depth.at<float>(v, u), t, 1e-4 * t);
        ++checked;
    }
    if (checked == 0) GTEST_SKIP() << "no sphere visible in the default scene";
}

namespace {

/// A scene of sky alone (no ground, no obstacles) for the tests that place one obstacle.
Scene skyAlone() {
    Scene scene;
    scene.spec.ground = false;
    return scene;
}

/// Obstacle 1: `kind` centred at `centre` with half sizes `half`.
Obstacle obstacle1(ObstacleKind kind, cv::Vec3d centre, cv::Vec3d half) {
    Obstacle o;
    o.id = 1;
    o.kind = kind;
    o.center = centre;
    o.halfSize = half;
    return o;
}

}  // namespace

TEST(SimScene, ASlopingWireRunsAcrossTheImageAtItsSlope) {
    // A level camera at t = 0 sees a wire through (x0, y0, z) with its slope a at the wire's depth z: its image is the
    // row cy + f (y0 + (x - x0) tan a) / z where the column's rays meet the plane of that depth at x. The centre lies
    // off the optical axis, so a wire turned about the wrong point is caught too.
    Scene scene = skyAlone();
    const SceneSpec& spec = scene.spec;
    Obstacle wire = obstacle1(ObstacleKind::Wire, {0.6, 0.3, 4.0}, {4.0, 0.02, 0.02});
    for (const double slopeDeg : {0.0, 30.0, -45.0}) {
        wire.slopeDeg = slopeDeg;
        scene.obstacles = {wire};
        const RenderedPair r = renderFrame(scene, 0);
        const double cx = (spec.width - 1) / 2.0, cy = (spec.height - 1) / 2.0, slope = std::tan(slopeDeg * CV_PI / 180.0);
        const double z = wire.center[2];
        int columns = 0;
        for (int u = 0; u < spec.width; u += 8) {
            double rowSum = 0;
            int hits = 0;
            bool atBorder = false;
            for (int v = 0; v < spec.height; ++v)
                if (r.objectId.at<int>(v, u) == 1) {
                    rowSum += v, ++hits;
                    atBorder |= v == 0 || v == spec.height - 1;
                }
            if (hits == 0 || atBorder) continue;  // cut by the image's edge: its middle is not the wire's
            ++columns;
            const double x = (u - cx) / spec.focalPx * z;
            EXPECT_NEAR(rowSum / hits, cy + spec.focalPx * (wire.center[1] + (x - wire.center[0]) * slope) / z, 1.0)
                << "slope " << slopeDeg << " column " << u;
            EXPECT_NEAR(r.depth.at<float>(static_cast<int>(std::lround(rowSum / hits)), u), z, 0.05);
        }
        EXPECT_GE(columns, 20) << "slope " << slopeDeg;
    }
}

TEST(SimScene, ABranchTurnedAlongThePathRecedesAlongItsImage) {
    // Turned 90 deg about the vertical, a branch points at the camera: from 4 m to 8 m ahead, 0.5 m right and 0.2 m
    // below the axis. Every pixel of it lies where its axis projects at that pixel's depth, and its depths span the
    // branch. Turned 0 deg it is the wire of its slope, pixel for pixel.
    Scene scene = skyAlone();
    const SceneSpec& spec = scene.spec;
    Obstacle branch = obstacle1(ObstacleKind::Branch, {0.5, 0.2, 6.0}, {2.0, 0.04, 0.04});
    branch.yawDeg = 90;
    scene.obstacles = {branch};
    const RenderedPair r = renderFrame(scene, 0);
    const double cx = (spec.width - 1) / 2.0, cy = (spec.height - 1) / 2.0;
    int pixels = 0;
    float nearest = 1e9f, farthest = 0;
    for (int v = 0; v < spec.height; ++v)
        for (int u = 0; u < spec.width; ++u) {
            if (r.objectId.at<int>(v, u) != 1) continue;
            ++pixels;
            const float z = r.depth.at<float>(v, u);
            nearest = std::min(nearest, z);
            farthest = std::max(farthest, z);
            const double reach = spec.focalPx * 0.04 / z + 1.0;  // its radius in pixels at that depth, and a pixel
            EXPECT_NEAR(u, cx + spec.focalPx * 0.5 / z, reach) << "row " << v << " column " << u;
            EXPECT_NEAR(v, cy + spec.focalPx * 0.2 / z, reach) << "row " << v << " column " << u;
        }
    EXPECT_GT(pixels, 50);
    EXPECT_NEAR(nearest, 4.0, 0.1);
    EXPECT_NEAR(farthest, 8.0, 0.5);  // a column spans 0.45 m of it there (f 0.5 / z^2 = 2.2 px per metre)

    branch.yawDeg = 0;
    branch.slopeDeg = 30;
    Obstacle wire = branch;
    wire.kind = ObstacleKind::Wire;
    scene.obstacles = {branch};
    const cv::Mat branchIds = renderFrame(scene, 0).objectId.clone();
    scene.obstacles = {wire};
    EXPECT_EQ(cv::countNonZero(branchIds != renderFrame(scene, 0).objectId), 0);
    EXPECT_GT(cv::countNonZero(branchIds == 1), 100);
}

TEST(SimScene, SilhouetteOfASphereMatchesItsGeometry) {
    Scene scene;
    scene.spec.ground = false;
    Obstacle ahead;  // 0.5 m sphere, 4 m ahead on the axis: seen whole
    ahead.id = 1;
    ahead.center = {0, 0, 4};
    ahead.halfSize = {0.5, 0.5, 0.5};
    Obstacle edge = ahead;  // half out of the view on the right
    edge.id = 2;
    edge.center = {2.4, 0, 4};
    Obstacle behind = ahead;  // behind the camera: not in view
    behind.id = 3;
    behind.center = {0, 0, -4};
    scene.obstacles = {ahead, edge, behind};
    const auto& sp = scene.spec;
    const RenderedPair r = renderFrame(scene, 0);

    const Silhouette s = silhouetteOf(r, 1, sp);
    EXPECT_FALSE(s.truncated);
    // Nearest point D - R straight ahead; farthest visible: the rim, at sqrt(D^2 - R^2) (the rim pixels' centres
    // lie up to a pixel inside the tangent, where the distance falls steeply: 3.4 cm short here).
    EXPECT_NEAR(s.nearestM, 3.5, 1e-3);
    EXPECT_NEAR(s.farthestM, std::sqrt(16.0 - 0.25), 0.05);
    // Silhouette half-width f * tan(asin(R / D)) about the image centre.
    const double halfPx = sp.focalPx * std::tan(std::asin(0.5 / 4.0));
    EXPECT_NEAR(s.bbox.width, 2 * halfPx, 2.0);
    EXPECT_NEAR(s.bbox.x + s.bbox.width / 2.0, sp.width / 2.0, 1.0);
    EXPECT_NEAR(s.pixels, CV_PI * halfPx * halfPx, 0.05 * CV_PI * halfPx * halfPx);
    EXPECT_NEAR(s.maxDisparityPx, sp.focalPx * sp.baselineM / 3.5, 0.01);

    const Silhouette cut = silhouetteOf(r, 2, sp);
    EXPECT_GT(cut.pixels, 0);
    EXPECT_TRUE(cut.truncated);
    EXPECT_EQ(cut.bbox.br().x, sp.width);
    EXPECT_EQ(silhouetteOf(r, 3, sp).pixels, 0);
}

TEST(SimScene, RightViewWarpedByGroundTruthMatchesLeftView) {
    const Scene scene = makeScene(SceneSpec{});
    const RenderedPair r = renderFrame(scene, 10);
    cv::Mat l, rr;
    cv::cvtColor(r.left, l, cv::COLOR_BGR2GRAY);
    cv::cvtColor(r.right, rr, cv::COLOR_BGR2GRAY);
    double errGt = 0, errZero = 0;
    int n = 0;
    for (int v = 0; v < l.rows; ++v)
        for (int u = 40; u < l.cols; ++u) {
            if (r.objectId.at<int>(v, u) < 0) continue;
            const float d = r.disparity.at<float>(v, u);
            const float xr = static_cast<float>(u) - d;
            if (xr < 1 || xr >= static_cast<float>(l.cols - 2)) continue;
            const int x0 = static_cast<int>(std::floor(xr));
            const float a = xr - static_cast<float>(x0);
            const float warped = (1 - a) * rr.at<std::uint8_t>(v, x0) + a * rr.at<std::uint8_t>(v, x0 + 1);
            errGt += std::abs(warped - l.at<std::uint8_t>(v, u));
            errZero += std::abs(static_cast<float>(rr.at<std::uint8_t>(v, u)) - l.at<std::uint8_t>(v, u));
            ++n;
        }
    ASSERT_GT(n, 1000);
    errGt /= n;
    errZero /= n;
    EXPECT_LT(errGt, 3.0) << "mean abs error of the ground-truth warp (grey levels)";
    EXPECT_GT(errZero, 2 * errGt) << "the images must carry parallax";
}

TEST(SimClip, WritesTheDocumentedLayout) {
    const std::string dir = test::scratchDir();
    SceneSpec spec;
    spec.width = 96;
    spec.height = 64;
    spec.focalPx = 84;
    spec.frames = 3;
    spec.seed = 5;
    ASSERT_TRUE(writeClip(spec, dir).isOk());
    EXPECT_TRUE(clipIsCurrent(spec, dir));
    for (const char* f : {"left/000002.png", "right/000000.png", "disparity/000001.pfm", "calibration.yaml", "ground_truth.jsonl",
                          "telemetry.csv", "range.csv", "clip.json"})
        EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
    auto calib = calib::loadCalibration(dir + "/calibration.yaml");
    ASSERT_TRUE(calib.isOk()) << calib.error();
    EXPECT_TRUE(calib->isRectified());
    EXPECT_EQ(calib->imageSize, cv::Size(96, 64));
    auto gtDisparity = readPfm(dir + "/disparity/000001.pfm");
    ASSERT_TRUE(gtDisparity.isOk());
    EXPECT_EQ(gtDisparity->size(), cv::Size(96, 64));

    std::ifstream gt(dir + "/ground_truth.jsonl");
    std::string line;
    std::vector<nlohmann::json> frames;
    while (std::getline(gt, line)) frames.push_back(nlohmann::json::parse(line));
    ASSERT_EQ(frames.size(), 3u);
    for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(frames[static_cast<std::size_t>(i)]["frame"], i);
        const auto& obs = frames[static_cast<std::size_t>(i)]["obstacles"];
        ASSERT_GE(obs.size(), 4u);
        EXPECT_TRUE(obs[0]["id"].is_number_integer());
        EXPECT_EQ(obs[0]["center_m"].size(), 3u);
        EXPECT_GT(obs[0]["radius_m"].get<double>(), 0.0);
        for (const auto& o : obs) {
            ASSERT_TRUE(o["pixels"].is_number_integer());
            if (o["pixels"].get<int>() == 0) {
                EXPECT_FALSE(o.contains("bbox"));
                continue;
            }
            EXPECT_EQ(o["bbox"].size(), 4u);
            EXPECT_TRUE(o["truncated"].is_boolean());
            EXPECT_LE(o["nearest_m"].get<double>(), o["farthest_m"].get<double>());
        }
    }
    // The camera approaches at speed/fps metres per frame.
    const double dz = frames[0]["obstacles"][0]["center_m"][2].get<double>() - frames[1]["obstacles"][0]["center_m"][2].get<double>();
    EXPECT_NEAR(dz, spec.speedMps / spec.fps, 1e-9);

    std::ifstream tel(dir + "/telemetry.csv");
    std::getline(tel, line);
    EXPECT_EQ(line, "time_s,speed_mps");
    std::ifstream rng(dir + "/range.csv");
    std::getline(rng, line);
    EXPECT_EQ(line, "time_s,sensor_id,distance_m");
    int ultrasonic = 0, tof = 0;
    while (std::getline(rng, line)) {
        ultrasonic += line.find(",ultrasonic,") != std::string::npos;
        tof += line.find(",tof,") != std::string::npos;
    }
    EXPECT_GT(ultrasonic, 0);
    EXPECT_GT(tof, ultrasonic);  // the ToF runs at a higher rate
}

TEST(SimClip, RangeSensorSeesTheGroundWithinItsCone) {
    SceneSpec spec;
    Scene empty = makeScene(spec);
    empty.obstacles.clear();
    // A 25 deg cone reaches the ground 1.5 m below at 1.5 / tan(12.5 deg) along its edge.
    const double expected = 1.5 / std::sin(12.5 * CV_PI / 180.0);
    EXPECT_NEAR(coneRange(empty, {0, 0, 0}, 25.0, 20.0), expected, 0.01);
    EXPECT_DOUBLE_EQ(coneRange(empty, {0, 0, 0}, 15.0, 7.0), 7.0);  // ground beyond 7 m in a 15 deg cone
}

TEST(SimClip, RefusesAbsurdSpecs) {
    SceneSpec spec;
    spec.width = 100000;
    EXPECT_FALSE(writeClip(spec, test::scratchDir()).isOk());
}

namespace {

/// Mean of one channel over a rectangle, as double.
double meanOf(const cv::Mat& bgr, const cv::Rect& r) { return cv::mean(bgr(r))[1]; }

}  // namespace

TEST(SimCamera, IdealByDefaultAndEachEffectDoesWhatItSays) {
    SceneSpec ideal;
    const Scene idealScene = makeScene(ideal);
    const RenderedPair base = renderFrame(idealScene, 4);

    SceneSpec noisy = ideal;
    noisy.camera.noiseSigma = 2.0;
    const RenderedPair n1 = renderFrame(makeScene(noisy), 4), n2 = renderFrame(makeScene(noisy), 4);
    EXPECT_EQ(cv::norm(n1.left, n2.left, cv::NORM_INF), 0.0) << "noise is deterministic";
    cv::Mat diff;
    cv::subtract(n1.left, base.left, diff, cv::noArray(), CV_32F);
    cv::Scalar mean, stddev;
    cv::meanStdDev(diff.reshape(1), mean, stddev);
    EXPECT_NEAR(mean[0], 0.0, 0.1);
    EXPECT_NEAR(stddev[0], 2.0, 0.2);  // rounding adds 1/12 grey level^2 of variance
    EXPECT_GT(cv::norm(n1.left, n1.right, cv::NORM_L1), 0.0);
    cv::Mat leftNoise, rightNoise;
    cv::subtract(n1.right, base.right, rightNoise, cv::noArray(), CV_32F);
    EXPECT_LT(std::abs(diff.reshape(1).dot(rightNoise.reshape(1))) / diff.total() / 3, 0.4) << "independent per view";

    SceneSpec mismatched = ideal;
    mismatched.camera.rightGain = 1.08;
    mismatched.camera.rightOffset = -4.0;
    const RenderedPair m = renderFrame(makeScene(mismatched), 4);
    EXPECT_EQ(cv::norm(m.left, base.left, cv::NORM_INF), 0.0) << "the left view is the reference";
    // A linear gain g scales sRGB levels by g^(1/2.2); then the offset. Judged where nothing clips (the ground).
    const cv::Rect ground(0, ideal.height * 3 / 4, ideal.width, ideal.height / 4);
    EXPECT_NEAR(meanOf(m.right, ground), meanOf(base.right, ground) * std::pow(1.08, 1 / 2.2) - 4.0, 0.6);

    SceneSpec vignetted = ideal;
    vignetted.camera.vignetting = 0.35;
    const RenderedPair vg = renderFrame(makeScene(vignetted), 4);
    const auto linear = [](double level) { return std::pow(level / 255.0, 2.2); };
    const int cx = ideal.width / 2, cy = ideal.height / 2;
    EXPECT_NEAR(linear(vg.left.at<cv::Vec3b>(cy, cx)[1]), linear(base.left.at<cv::Vec3b>(cy, cx)[1]), 0.01) << "no loss at the centre";
    const cv::Vec3b cornerIdeal = base.left.at<cv::Vec3b>(ideal.height - 1, 0), corner = vg.left.at<cv::Vec3b>(ideal.height - 1, 0);
    EXPECT_NEAR(linear(corner[1]) / linear(cornerIdeal[1]), 0.65, 0.03) << "35 % lost in the corner";
    EXPECT_EQ(cv::norm(vg.disparity, base.disparity, cv::NORM_INF), 0.0) << "effects leave the truth alone";

    SceneSpec blurred = ideal;
    blurred.camera.exposureS = 0.05;
    blurred.speedMps = 10;
    const RenderedPair b = renderFrame(makeScene(blurred), 4);
    SceneSpec fast = blurred;
    fast.camera.exposureS = 0;
    const RenderedPair sharp = renderFrame(makeScene(fast), 4);
    EXPECT_EQ(cv::norm(b.disparity, sharp.disparity, cv::NORM_INF), 0.0) << "truth at the middle of the exposure";
    cv::Mat gradBlur, gradSharp, grey;
    cv::cvtColor(b.left, grey, cv::COLOR_BGR2GRAY);
    cv::Laplacian(grey, gradBlur, CV_32F);
    cv::cvtColor(sharp.left, grey, cv::COLOR_BGR2GRAY);
    cv::Laplacian(grey, gradSharp, CV_32F);
    EXPECT_LT(cv::norm(gradBlur, cv::NORM_L1), 0.95 * cv::norm(gradSharp, cv::NORM_L1)) << "motion blur removes detail";
    // The exposure is centred on the frame's time: the blurred view is nearer the sharp one at t than at t + T/2
    // (the same scene at 4x the frame rate: frame 17 is 0.425 s, frame 4 at 10 frames/s is 0.4 s).
    SceneSpec later = fast;
    later.fps *= 4;
    later.frames *= 4;
    const RenderedPair atEnd = renderFrame(makeScene(later), 17);
    EXPECT_LT(cv::norm(b.left, sharp.left, cv::NORM_L1), cv::norm(b.left, atEnd.left, cv::NORM_L1));
}

TEST(SimCamera, PitchAndRollTiltTheWorldAndTheTruthStaysInTheCameraFrame) {
    SceneSpec spec;
    spec.camera.pitchDeg = 4.0;
    spec.camera.rollDeg = 3.0;
    const Scene scene = makeScene(spec);
    const int frame = 6;
    const RenderedPair r = renderFrame(scene, frame);
    const CameraPose pose = cameraPose(spec, frame / spec.fps);
    ASSERT_GT(std::abs(pose.pitchDeg), 1.0);
    ASSERT_GT(std::abs(pose.rollDeg), 1.0);
    // The ground plane, world y = h, is n . X = h - n . 0 in the camera frame with n = R^T (0, 1, 0).
    const cv::Vec3d n = pose.rotation.t() * cv::Vec3d(0, 1, 0);
    const double offset = spec.cameraHeightM - pose.position[1];
    const auto [cx, cy] = principalPoint(spec);
    int groundPixels = 0;
    for (int v = 0; v < r.depth.rows; v += 3)
        for (int u = 0; u < r.depth.cols; u += 3) {
            if (r.objectId.at<int>(v, u) != 0) continue;
            const double z = r.depth.at<float>(v, u);
            const cv::Vec3d x(z * (u - cx) / spec.focalPx, z * (v - cy) / spec.focalPx, z);
            EXPECT_NEAR(n.dot(x), offset, 2e-4 * z) << u << "," << v;
            ++groundPixels;
        }
    EXPECT_GT(groundPixels, 500);
    // An obstacle's centre in the camera frame projects onto that obstacle.
    int projected = 0;
    for (const auto& o : scene.obstacles) {
        if (o.kind != ObstacleKind::Sphere) continue;
        const cv::Vec3d c = pose.toCamera(o.center);
        const int u = static_cast<int>(std::lround(spec.focalPx * c[0] / c[2] + cx)), v = static_cast<int>(std::lround(spec.focalPx * c[1] / c[2] + cy));
        if (u < 0 || v < 0 || u >= spec.width || v >= spec.height) continue;
        EXPECT_EQ(r.objectId.at<int>(v, u), o.id);
        ++projected;
    }
    EXPECT_GT(projected, 0);
    // The pair stays rectified: the truth disparity warps the right view onto the left one along rows.
    cv::Mat l, rr;
    cv::cvtColor(r.left, l, cv::COLOR_BGR2GRAY);
    cv::cvtColor(r.right, rr, cv::COLOR_BGR2GRAY);
    double err = 0;
    int count = 0;
    for (int v = 0; v < l.rows; ++v)
        for (int u = 40; u < l.cols; ++u) {
            const float xr = static_cast<float>(u) - r.disparity.at<float>(v, u);
            if (r.objectId.at<int>(v, u) < 0 || xr < 1 || xr >= static_cast<float>(l.cols - 2)) continue;
            const int x0 = static_cast<int>(std::floor(xr));
            const float a = xr - static_cast<float>(x0);
            err += std::abs((1 - a) * rr.at<std::uint8_t>(v, x0) + a * rr.at<std::uint8_t>(v, x0 + 1) - l.at<std::uint8_t>(v, u));
            ++count;
        }
    ASSERT_GT(count, 1000);
    EXPECT_LT(err / count, 3.0);
}

TEST(SimScenes, TheForestHasTrunksBranchesAndABranchAcrossTheTrailAtFlightLevel) {
    SceneSpec spec;
    spec.scene = SceneKind::Forest;
    const Scene scene = makeScene(spec);
    EXPECT_EQ(sceneKindFromName("forest"), SceneKind::Forest);
    int trunks = 0, branches = 0;
    for (const Obstacle& o : scene.obstacles) {
        EXPECT_EQ(o.role, SurfaceRole::Object);
        trunks += o.kind == ObstacleKind::Pole;
        branches += o.kind == ObstacleKind::Branch;
    }
    EXPECT_GE(trunks, 10);
    EXPECT_GE(branches, 2 * trunks);
    // The first branch crosses the trail's middle (x = 0) at the camera's height, ahead of where the clip ends.
    const auto across = std::find_if(scene.obstacles.begin(), scene.obstacles.end(), [](const Obstacle& o) { return o.kind == ObstacleKind::Branch; });
    ASSERT_NE(across, scene.obstacles.end());
    const double a = across->slopeDeg * CV_PI / 180.0, b = across->yawDeg * CV_PI / 180.0;
    const cv::Vec3d axis(std::cos(a) * std::cos(b), std::sin(a), std::cos(a) * std::sin(b));
    const cv::Vec3d atMiddle = across->center - (across->center[0] / axis[0]) * axis;
    EXPECT_NEAR(atMiddle[1], 0.0, 1e-9) << "at flight level";
    const double end = cameraPosition(spec, (spec.frames - 1) / spec.fps)[2];
    EXPECT_GE(atMiddle[2] - end, 1.9);
    EXPECT_LE(atMiddle[2] - end, 2.7);
    const RenderedPair last = renderFrame(scene, spec.frames - 1);
    EXPECT_GT(silhouetteOf(last, across->id, spec).pixels, 1000) << "the branch across the trail is in view";
    EXPECT_EQ(last.objectId.at<int>(spec.height / 2, spec.width / 2), across->id) << "straight ahead";
    // No other branch reaches over the trail (|x| < 1.2 m) where the drone flies.
    for (const Obstacle& o : scene.obstacles) {
        if (o.kind != ObstacleKind::Branch || o.id == across->id) continue;
        const double oa = o.slopeDeg * CV_PI / 180.0, ob = o.yawDeg * CV_PI / 180.0;
        const double halfAcross = o.halfSize[0] * std::abs(std::cos(oa) * std::cos(ob));
        EXPECT_GE(std::min(std::abs(o.center[0] - halfAcross), std::abs(o.center[0] + halfAcross)), 1.2 - 1e-6) << "branch " << o.id;
    }
}

TEST(SimScenes, StreetAndRoomHoldTheirSurfacesAndTruthClasses) {
    for (SceneKind kind : {SceneKind::Street, SceneKind::Room}) {
        SceneSpec spec;
        spec.scene = kind;
        const Scene scene = makeScene(spec);
        ASSERT_EQ(scene.spec.scene, kind);
        EXPECT_EQ(sceneKindFromName(sceneKindName(kind)), kind);
        const RenderedPair r = renderFrame(scene, 0);
        int sky = 0, groundPlane = 0, groundSurface = 0, structure = 0, object = 0;
        for (int v = 0; v < r.objectId.rows; ++v)
            for (int u = 0; u < r.objectId.cols; ++u) {
                const int id = r.objectId.at<int>(v, u);
                const int c = r.truthClass.at<std::uint8_t>(v, u);
                if (id < 0) {
                    ++sky;
                    EXPECT_EQ(c, kTruthSky);
                    continue;
                }
                if (id == 0) {
                    ++groundPlane;
                    EXPECT_EQ(c, kTruthGround);
                    continue;
                }
                const SurfaceRole role = scene.obstacles[static_cast<std::size_t>(id - 1)].role;
                EXPECT_EQ(c, role == SurfaceRole::Ground ? kTruthGround : kTruthObstacle) << sceneKindName(kind);
                groundSurface += role == SurfaceRole::Ground;
                structure += role == SurfaceRole::Structure;
                object += role == SurfaceRole::Object;
            }
        const int total = spec.width * spec.height;
        EXPECT_GT(groundPlane, total / 10) << sceneKindName(kind);
        EXPECT_GT(structure, total / 20) << sceneKindName(kind);
        EXPECT_GT(object, total / 100) << sceneKindName(kind);
        if (kind == SceneKind::Street) {
            EXPECT_GT(sky, total / 20) << "the street is open above";
            EXPECT_GT(groundSurface, total / 100) << "pavements";
            const auto wire = std::find_if(scene.obstacles.begin(), scene.obstacles.end(), [](const Obstacle& o) { return o.kind == ObstacleKind::Wire; });
            ASSERT_NE(wire, scene.obstacles.end());
            // 3 cm thick: under a pixel far away (the image shows it, pixel-centre truth may not), a line of pixels near.
            EXPECT_GT(silhouetteOf(renderFrame(scene, spec.frames - 1), wire->id, spec).pixels, 100) << "the power line is in view";
        } else {
            EXPECT_EQ(sky, 0) << "a closed room";
        }
        // The flight path is blocked by the nearest object at the end of the clip, about 2 m ahead.
        const RenderedPair last = renderFrame(scene, spec.frames - 1);
        const float centre = last.depth.at<float>(spec.height / 2, spec.width / 2);
        EXPECT_GT(centre, 1.0f) << sceneKindName(kind);
        EXPECT_LT(centre, 3.5f) << sceneKindName(kind);
    }
}
