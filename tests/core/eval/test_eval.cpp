#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "base/pfm.hpp"
#include "eval/dataset.hpp"
#include "eval/ground_truth.hpp"
#include "eval/metrics.hpp"
#include "eval/obstacle_score.hpp"
#include "support/test_support.hpp"

using namespace parallax;

namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();
}

TEST(Metrics, KnownErrorsGiveExactRates) {
    // 10 pixels with ground truth 10 px; errors 0, 0.3, 0.7, 1.5, 3, 5, invalid, invalid, 0, 0; one pixel unknown.
    cv::Mat gt(1, 11, CV_32F, cv::Scalar(10.f)), d(1, 11, CV_32F);
    gt.at<float>(10) = kInf;
    const float out[11] = {10, 10.3f, 10.7f, 11.5f, 13, 5, kInf, kInf, 10, 10, 42};
    for (int i = 0; i < 11; ++i) d.at<float>(i) = out[i];
    const auto m = eval::evaluate(d, gt);
    EXPECT_EQ(m.gtPixels, 10);
    EXPECT_EQ(m.validPixels, 8);
    EXPECT_DOUBLE_EQ(m.density, 0.8);
    EXPECT_NEAR(m.invalid, 0.2, 1e-12);
    EXPECT_DOUBLE_EQ(m.bad[0], 6.0 / 10);  // > 0.5: 0.7 1.5 3 5 + 2 invalid
    EXPECT_DOUBLE_EQ(m.bad[1], 5.0 / 10);
    EXPECT_DOUBLE_EQ(m.bad[2], 4.0 / 10);
    EXPECT_DOUBLE_EQ(m.bad[3], 3.0 / 10);
    EXPECT_NEAR(m.mae, (0.3 + 0.7 + 1.5 + 3 + 5) / 8, 1e-6);
    EXPECT_NEAR(m.rmse, std::sqrt((0.09 + 0.49 + 2.25 + 9 + 25) / 8), 1e-6);
    EXPECT_NEAR(m.bmpre, (3.0 + 5.0) / 10.0, 1e-6);  // errors above 2 px, relative to the true 10 px
    EXPECT_NEAR(m.delta1, 6.0 / 8, 1e-12);           // 5 px instead of 10 is a factor 2 in depth; 13 is 1.3
    const auto j = nlohmann::json::parse(eval::toJson(m));
    EXPECT_DOUBLE_EQ(j["bad_2"].get<double>(), 0.4);
}

TEST(Metrics, NonOccludedMaskRestrictsTheSecondRates) {
    cv::Mat gt(1, 4, CV_32F, cv::Scalar(5.f)), d(1, 4, CV_32F, cv::Scalar(5.f)), mask(1, 4, CV_8U, cv::Scalar(255));
    d.at<float>(0) = 9;
    mask.at<std::uint8_t>(0) = 0;  // the wrong pixel is occluded
    const auto m = eval::evaluate(d, gt, mask);
    EXPECT_TRUE(m.hasNonOccluded);
    EXPECT_DOUBLE_EQ(m.bad[2], 0.25);
    EXPECT_DOUBLE_EQ(m.badNonOccluded[2], 0.0);
}

TEST(Metrics, LeftRightConsistencyChecksEachPixelAgainstItsMatch) {
    // 1 x 20: the left view at disparity 4; the right view's disparity 4 left of x_r = 10 and 6 from there on, given
    // mirrored (pixel x' holds the right view's W - 1 - x').
    const int w = 20;
    cv::Mat left(1, w, CV_32F, cv::Scalar(4.f)), right(1, w, CV_32F, cv::Scalar(4.f)), mirrored;
    for (int x = 10; x < w; ++x) right.at<float>(x) = 6.f;
    left.at<float>(6) = 7.5f;                                    // matches x_r = round(-1.5) -> -2 (not checked, outside)
    left.at<float>(8) = std::numeric_limits<float>::infinity();  // no disparity: not checked
    right.at<float>(5) = std::numeric_limits<float>::infinity(); // left x = 9 finds no right disparity: inconsistent
    cv::flip(right, mirrored, 1);
    const auto lr = eval::leftRightConsistency(left, mirrored);
    // checked: x = 4..19 but 6 and 8 (x < 4 match outside) = 14; consistent: x_r < 10 and finite, i.e. x = 4, 5, 7, 10..13 = 7
    EXPECT_EQ(lr.checked, 14);
    EXPECT_EQ(lr.consistent, 7);
    EXPECT_DOUBLE_EQ(lr.rate(), 0.5);
    // within the tolerance: the right view at 4.8 agrees with 4 at 1 px, not at 0.5 px
    cv::Mat close(1, w, CV_32F, cv::Scalar(4.8f));
    EXPECT_EQ(eval::leftRightConsistency(left, close, 1.0).consistent, 14);
    EXPECT_EQ(eval::leftRightConsistency(left, close, 0.5).consistent, 0);
    EXPECT_TRUE(std::isnan(eval::LeftRightConsistency{}.rate()));
    // negative disparities are disparities (a negative minimum disparity): x matches x + 2, inside for x = 0..5
    cv::Mat negative(1, 8, CV_32F, cv::Scalar(-2.f));
    const auto n = eval::leftRightConsistency(negative, negative);
    EXPECT_EQ(n.checked, 6);
    EXPECT_EQ(n.consistent, 6);
}

TEST(GroundTruth, ScaledPngAndPfmEncodings) {
    const std::string dir = test::scratchDir();
    cv::Mat png8(2, 2, CV_8U);
    png8.at<std::uint8_t>(0, 0) = 0;
    png8.at<std::uint8_t>(0, 1) = 16;
    png8.at<std::uint8_t>(1, 0) = 40;
    png8.at<std::uint8_t>(1, 1) = 255;
    cv::imwrite(dir + "/gt8.png", png8);
    auto g = eval::readGroundTruth(dir + "/gt8.png", 16);
    ASSERT_TRUE(g.isOk()) << g.error();
    EXPECT_TRUE(std::isinf(g->at<float>(0, 0)));
    EXPECT_FLOAT_EQ(g->at<float>(0, 1), 1.0f);
    EXPECT_FLOAT_EQ(g->at<float>(1, 0), 2.5f);
    cv::Mat png16(1, 2, CV_16U);
    png16.at<std::uint16_t>(0, 0) = 256 * 37 + 128;
    png16.at<std::uint16_t>(0, 1) = 0;
    cv::imwrite(dir + "/kitti.png", png16);
    // Issue 15, item 8: without a scale a PNG was silently scale 1 (8-bit) or 256 (16-bit); NaN looked perfect.
    const auto unscaled = eval::readGroundTruth(dir + "/kitti.png");
    ASSERT_FALSE(unscaled.isOk());
    EXPECT_NE(unscaled.error().find("needs its scale"), std::string::npos) << unscaled.error();
    EXPECT_FALSE(eval::readGroundTruth(dir + "/gt8.png").isOk());
    for (double bad : {std::nan(""), -1.0, -static_cast<double>(kInf), static_cast<double>(kInf)}) {
        const auto r = eval::readGroundTruth(dir + "/gt8.png", bad);
        ASSERT_FALSE(r.isOk()) << bad;
        EXPECT_NE(r.error().find("is not a positive number"), std::string::npos) << r.error();
    }
    auto k = eval::readGroundTruth(dir + "/kitti.png", 256);
    ASSERT_TRUE(k.isOk());
    EXPECT_FLOAT_EQ(k->at<float>(0, 0), 37.5f);
    EXPECT_TRUE(std::isinf(k->at<float>(0, 1)));
    cv::Mat pfm(1, 2, CV_32F);
    pfm.at<float>(0) = 12.25f;
    pfm.at<float>(1) = kInf;
    ASSERT_TRUE(writePfm(dir + "/gt.pfm", pfm).isOk());
    auto p = eval::readGroundTruth(dir + "/gt.pfm", 99);  // PFM ignores the scale
    ASSERT_TRUE(p.isOk());
    EXPECT_FLOAT_EQ(p->at<float>(0), 12.25f);
    EXPECT_TRUE(std::isinf(p->at<float>(1)));
    EXPECT_NE(eval::readGroundTruth(dir + "/none.png", 1).error().find("no such ground-truth file"), std::string::npos);
    std::ofstream(dir + "/broken.pfm") << "Pf\n4 4\n-1.0\nxx";
    EXPECT_NE(eval::readGroundTruth(dir + "/broken.pfm").error().find("truncated"), std::string::npos);
}

TEST(GroundTruth, SharedScenesDecodeToTheirDocumentedRanges) {
    PARALLAX_REQUIRE_SHARED(tsukuba, "middlebury2001/tsukuba/disp3.pgm");
    struct Case {
        const char* path;
        double scale, lo, hi;
    };
    const Case cases[] = {{"middlebury2001/tsukuba/disp3.pgm", 16, 0, 15},
                          {"kitti2015/000005_10/gt_disparity.png", 256, 4.7, 101.3},
                          {"opencv_samples/aloe/aloeGT.png", 1, 43, 211},
                          {"middlebury_eval3/TeddyH/disp0GT.pfm", 0, 0, 128}};
    for (const auto& c : cases) {
        const std::string path = test::sharedFile(c.path);
        if (path.empty()) continue;
        auto g = eval::readGroundTruth(path, c.scale);
        ASSERT_TRUE(g.isOk()) << g.error();
        double lo = 1e9, hi = -1;
        for (int y = 0; y < g->rows; ++y)
            for (int x = 0; x < g->cols; ++x) {
                const float v = g->at<float>(y, x);
                if (!std::isfinite(v)) continue;
                lo = std::min(lo, static_cast<double>(v));
                hi = std::max(hi, static_cast<double>(v));
            }
        EXPECT_GE(lo, c.lo) << c.path;
        EXPECT_LE(hi, c.hi) << c.path;
    }
}

TEST(Dataset, ShippedManifestListsTheSharedScenes) {
    auto ds = eval::loadDataset(std::string(PARALLAX_SOURCE_DIR) + "/samples/datasets/shared.yaml");
    ASSERT_TRUE(ds.isOk()) << ds.error();
    ASSERT_EQ(ds->scenes.size(), 6u);
    EXPECT_EQ(ds->scenes[0].name, "tsukuba");
    EXPECT_EQ(ds->scenes[0].scale, 16);
    EXPECT_EQ(ds->scenes[0].numDisparities, 16);
    if (!test::sharedData().empty()) {
        for (const auto& s : ds->scenes) EXPECT_TRUE(std::filesystem::exists(s.left)) << s.left;
    }
}

TEST(Dataset, BadManifestsNameTheProblem) {
    const std::string dir = test::scratchDir();
    EXPECT_NE(eval::loadDataset(dir + "/none.yaml").error().find("none.yaml: no such dataset manifest"), std::string::npos);
    std::ofstream(dir + "/m.yaml") << "scenes:\n  - {name: a, left: l.png}\n";
    EXPECT_NE(eval::loadDataset(dir + "/m.yaml").error().find("m.yaml:2: scene needs"), std::string::npos);
    std::ofstream(dir + "/e.yaml") << "root: .\n";
    EXPECT_NE(eval::loadDataset(dir + "/e.yaml").error().find("non-empty 'scenes'"), std::string::npos);
    std::ofstream(dir + "/c.yaml") << "scenes:\n  - {name: a, left: l.png, right: r.png, gt: d.pfm, num_disparities: 16, classes: c.png}\n";
    EXPECT_NE(eval::loadDataset(dir + "/c.yaml").error().find("c.yaml:2: classes are scored with a calibration"), std::string::npos);
}

TEST(Dataset, TheSimManifestTakesItsClipsFromAnotherRoot) {
    const std::string manifest = std::string(PARALLAX_SOURCE_DIR) + "/samples/datasets/sim.yaml";
    auto ds = eval::loadDataset(manifest, "/somewhere/clips");
    ASSERT_TRUE(ds.isOk()) << ds.error();
    ASSERT_EQ(ds->scenes.size(), 8u);
    EXPECT_EQ(ds->root, "/somewhere/clips");
    EXPECT_EQ(ds->scenes[3].name, "street_real");
    EXPECT_EQ(ds->scenes[3].classes, "/somewhere/clips/street-real/classes/000020.png");
    EXPECT_EQ(ds->scenes[3].calibration, "/somewhere/clips/street-real/calibration.yaml");
    EXPECT_EQ(ds->scenes[3].numDisparities, 48);
    auto beside = eval::loadDataset(manifest);
    ASSERT_TRUE(beside.isOk());
    EXPECT_EQ(beside->root, std::filesystem::weakly_canonical(std::string(PARALLAX_SOURCE_DIR) + "/samples/datasets/clips").string());
}

// ---- obstacle-level scores (eval/obstacle_score.hpp), on hand-built frames ----

namespace {

parallax::eval::TrueObstacle trueObstacle(int id, cv::Vec3d centre, double radius, bool whole = true) {
    parallax::eval::TrueObstacle t;
    t.id = id;
    t.centerM = centre;
    t.radiusM = radius;
    t.farthestM = cv::norm(centre) + radius;
    t.seenWhole = whole;
    return t;
}

}  // namespace

TEST(ObstacleScore, AMissedObstacleAFalseDetectionAndAFragment) {
    using namespace parallax::eval;
    const std::vector<TrueObstacle> truth = {trueObstacle(1, {0, 0, 4}, 0.5), trueObstacle(2, {2, 0, 4}, 0.5),
                                             trueObstacle(3, {0, 0, 30}, 1.0)};  // beyond the look-ahead: need not be found
    const std::vector<Detection> found = {{{0.1, 0, 4.1}, 0.45},   // obstacle 1, 3 % off
                                          {{0.2, 0.1, 4.2}, 0.2},  // a fragment of obstacle 1: neither found nor false
                                          {{-3, 0, 5}, 0.3}};      // nothing there: false
    const FrameMatch m = matchFrame(truth, found, 8.0);
    EXPECT_EQ(m.toFind, 2);  // 1 and 2
    EXPECT_EQ(m.found, 1);   // 2 is missed
    EXPECT_EQ(m.detections, 3);
    EXPECT_EQ(m.falseDetections, 1);
    ASSERT_EQ(m.centreErrorShare.size(), 1u);
    EXPECT_NEAR(m.centreErrorShare[0], std::sqrt(0.02) / 4.0, 1e-9);
    EXPECT_NEAR(m.radiusErrorShare[0], 0.05 / 4.0, 1e-9);
    // an obstacle cut by the border is not to be found, and matching it is not false either
    const FrameMatch cut = matchFrame({trueObstacle(4, {0, 0, 3}, 0.5, false)}, {{{0, 0, 3}, 0.5}}, 8.0);
    EXPECT_EQ(cut.toFind, 0);
    EXPECT_EQ(cut.falseDetections, 0);
}

TEST(ObstacleScore, ALateDetectionIsTimedFromTheFrameItHadToBeFound) {
    using namespace parallax::eval;
    FirstDetections first;
    const auto box = trueObstacle(7, {0, 0, 5}, 0.5);
    first.add(matchFrame({box}, {}, 3.0), 0.0);               // beyond the look-ahead: not yet
    first.add(matchFrame({box}, {}, 8.0), 0.1);               // inside: to be found from here
    first.add(matchFrame({box}, {}, 8.0), 0.2);               // missed
    first.add(matchFrame({box}, {{{0, 0, 5}, 0.5}}, 8.0), 0.3);  // found, 0.2 s late
    first.add(matchFrame({box}, {{{0, 0, 5}, 0.5}}, 8.0), 0.4);
    first.add(matchFrame({trueObstacle(8, {1, 0, 5}, 0.5)}, {}, 8.0), 0.4);  // another, never found
    EXPECT_EQ(first.delaysS().count(), 1u);
    EXPECT_NEAR(first.delaysS().median(), 0.2, 1e-12);
    EXPECT_EQ(first.neverFound(), 1);
}

TEST(ObstacleScore, ASectorReportedFreeWhereTheTruthIsBlockedIsAMiss) {
    using namespace parallax::eval;
    std::array<std::uint16_t, 72> truth, matcher;
    truth.fill(0xFFFF);
    matcher.fill(0xFFFF);
    truth[0] = 400, matcher[0] = 450;    // both blocked: 0.5 m off
    truth[1] = 500, matcher[1] = 2001;   // the miss
    truth[2] = 2001, matcher[2] = 2001;  // both free
    truth[3] = 2001, matcher[3] = 1000;  // a false obstacle: 10 m off (free counts as max)
    truth[4] = 300;                      // matcher unknown: the flight controller ignores it, so also a miss
    SectorComparison c;
    c.add(matcher, truth, 2000);
    EXPECT_EQ(c.covered, 5);
    EXPECT_EQ(c.truthBlocked, 3);
    EXPECT_EQ(c.missed, 2);
    EXPECT_EQ(c.unknown, 1);
    EXPECT_NEAR(c.missedShare(), 2.0 / 3.0, 1e-12);
    EXPECT_EQ(c.errorM.count(), 3u);  // sectors 0, 1, 3
    EXPECT_NEAR(c.errorM.median(), 10.0, 1e-9);
    EXPECT_NEAR(c.errorM.percentile(0), 0.5, 1e-9);
}
