// Accuracy on the public Middlebury scenes: the stored baseline holds the default census matcher to
// its measured quality, and census must beat OpenCV's StereoBM (issue target). Regenerate the
// baseline only on purpose: PARALLAX_UPDATE_BASELINE=1.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "pipeline/clip_score.hpp"
#include "pipeline/evaluation.hpp"
#include "support/test_support.hpp"

using namespace parallax;

TEST(Quality, CensusBeatsStereoBmOnMiddleburyAndHoldsItsBaseline) {
    PARALLAX_REQUIRE_SHARED(data, "middlebury2001/tsukuba/im3.png");
    auto ds = eval::loadDataset(std::string(PARALLAX_SOURCE_DIR) + "/samples/datasets/shared.yaml");
    ASSERT_TRUE(ds.isOk()) << ds.error();
    eval::Dataset middlebury = *ds;
    std::erase_if(middlebury.scenes, [](const eval::Scene& s) { return s.group != "middlebury"; });
    auto rows = pipeline::evaluateDataset(middlebury, config::PipelineConfig{}, {"census", "bm"});
    ASSERT_TRUE(rows.isOk()) << rows.error();
    const std::string baselinePath = std::string(PARALLAX_SOURCE_DIR) + "/tests/core/pipeline/quality_baseline.json";
    nlohmann::json measured;
    double censusMean = 0, bmMean = 0;
    for (std::size_t i = 0; i + 1 < rows->size(); i += 2) {
        const auto& census = (*rows)[i];
        const auto& bm = (*rows)[i + 1];
        ASSERT_EQ(census.matcher, "census");
        ASSERT_EQ(bm.matcher, "bm");
        EXPECT_LT(census.metrics.bad[2], bm.metrics.bad[2]) << census.scene << ": census must beat StereoBM on bad 2 px";
        censusMean += census.metrics.bad[2] / middlebury.scenes.size();
        bmMean += bm.metrics.bad[2] / middlebury.scenes.size();
        measured[census.scene] = census.metrics.bad[2];
    }
    EXPECT_LT(censusMean, bmMean);
    if (const char* u = std::getenv("PARALLAX_UPDATE_BASELINE"); u && std::string(u) == "1") {
        std::ofstream(baselinePath) << measured.dump(2) << "\n";
        GTEST_SKIP() << "baseline rewritten: " << baselinePath;
    }
    std::ifstream in(baselinePath);
    ASSERT_TRUE(in) << baselinePath << " missing; create it with PARALLAX_UPDATE_BASELINE=1";
    const auto baseline = nlohmann::json::parse(in);
    for (auto it = measured.begin(); it != measured.end(); ++it) {
        ASSERT_TRUE(baseline.contains(it.key())) << it.key();
        // 0.2 percentage points of slack: the matchers are deterministic, this only absorbs codec differences.
        EXPECT_LE(it.value().get<double>(), baseline[it.key()].get<double>() + 0.002) << it.key() << " got worse than its baseline";
    }
}

// KITTI 000005 through the whole path (derived truth, docs/quality.md): the road is found with our matchers. Its
// profile was twice lost to the facades receding along the street (their flat lines filled the fit's candidates; the
// last time after sgm's subpixel disparities sharpened them), and then no pixel is road. Measured: ground recall
// census 44 %, sgm 39 %; obstacle precision 94 % both.
TEST(Quality, TheKittiRoadIsFoundThroughTheWholePath) {
    PARALLAX_REQUIRE_SHARED(data, "kitti2015/000005_10/Calib.txt");
    auto ds = eval::loadDataset(std::string(PARALLAX_SOURCE_DIR) + "/samples/datasets/shared.yaml");
    ASSERT_TRUE(ds.isOk()) << ds.error();
    std::erase_if(ds->scenes, [](const eval::Scene& s) { return s.name != "kitti_000005"; });
    ASSERT_EQ(ds->scenes.size(), 1u);
    auto rows = pipeline::evaluateDataset(*ds, config::PipelineConfig{}, {"census", "sgm"});
    ASSERT_TRUE(rows.isOk()) << rows.error();
    ASSERT_EQ(rows->size(), 2u);
    for (const auto& row : *rows) {
        ASSERT_TRUE(row.truth.has_value()) << row.matcher;
        EXPECT_GT(row.truth->classes.groundRecall, 0.3) << row.matcher;
        EXPECT_GT(row.truth->classes.obstaclePrecision, 0.9) << row.matcher;
        EXPECT_NEAR(row.truth->cameraHeightM, 1.62, 0.05);
    }
}

// KITTI 000005 at the defaults (census, 256 disparities for the 1 m nearest range): the road falls to its left,
// 12 px of disparity across the image. The least-squares plane through the derived truth's road points (LiDAR,
// docs/quality.md) is d = 0.3258 y - 57.80 + 0.00966 (x - 620.5). The profile was the line alone (0.300 px/row, no
// roll: the line lay 0.66 px above the plane's middle; at the manifest's 128 disparities the road between the parked
// cars also spread over less than a sixth of the width), 6.2 px off that plane at the far left of the road; with the
// roll term 2.8 px (the line's slope stays).
TEST(Quality, TheKittiRoadProfileGetsItsRollTerm) {
    PARALLAX_REQUIRE_SHARED(calib, "kitti2015/000005_10/Calib.txt");
    const std::string dir = test::sharedFile("kitti2015/000005_10");
    auto r = pipeline::processClipFrame({"pair:" + dir + "/stereo_left.png," + dir + "/stereo_right.png", 1.0, calib}, 0,
                                        config::PipelineConfig{});
    ASSERT_TRUE(r.isOk()) << r.error();
    ASSERT_TRUE(r->roadProfile.has_value());
    EXPECT_NEAR(r->roadProfile->s2, 0.00966, 0.2 * 0.00966);
    double worst = 0;
    for (int y = 240; y < 375; y += 5)        // the road from 20 m (z_f) to the bottom row
        for (int x = 300; x <= 950; x += 10)  // between the parked cars
            worst = std::max(worst, std::abs(r->roadProfile->at(y, x) - (0.3258 * y - 57.80 + 0.00966 * (x - 620.5))));
    RecordProperty("worst_px", std::to_string(worst));
    EXPECT_LT(worst, 3.5);
}

// Karlsruhe drive 0023 (issue 14: the road profile's slope within 10 % of B / h, about 0.357 px/row for its camera
// 1.6 m above the road). Frame 5 with sgm: the nearest ground's line refined onto a car's underside (0.237 px/row),
// and the waypoint said "rotate" on an open lane; a refined nearest-ground line no longer supported in the rows it
// was fitted to is now refused for its start. Its neighbours and census are held too.
TEST(Quality, TheKarlsruheRoadProfileHoldsFrameByFrame) {
    PARALLAX_REQUIRE_SHARED(calib, "karlsruhe_sequences/2010_03_09_drive_0023_frames000-029/calib.txt");
    const std::string dir = test::sharedFile("karlsruhe_sequences/2010_03_09_drive_0023_frames000-029");
    for (const auto algorithm : {stereo::Algorithm::Census, stereo::Algorithm::Sgm}) {
        config::PipelineConfig cfg;
        cfg.stereo.algorithm = algorithm;
        for (const char* frame : {"000004", "000005", "000006"}) {
            const std::string pair = "pair:" + dir + "/I1_" + frame + ".png," + dir + "/I2_" + frame + ".png";
            auto r = pipeline::processClipFrame({pair, 1.0, calib}, 0, cfg);
            ASSERT_TRUE(r.isOk()) << r.error();
            ASSERT_TRUE(r->roadProfile.has_value()) << frame;
            EXPECT_NEAR(r->roadProfile->s1, 0.357, 0.1 * 0.357) << frame << (algorithm == stereo::Algorithm::Sgm ? " sgm" : " census");
        }
    }
}

// EuRoC V1_01 (issue 14: no floor specks). The drone's own airframe hides the bottom right of the floor from the
// right camera; the left camera's floor there finds only mismatches, which read it farther than it is, below
// itself. They were obstacles a few tenths of a metre below the ground, 1.7 m ahead (with sgm.lr_from_winners in
// almost every frame: that rule lets them through the left-right check). ground.road_below_m (0.5 m) keeps them road.
// A floor speck is an obstacle wholly inside the image's bottom fifth, where this view holds only floor. Measured on
// the frames below, before -> after: census 4 -> 0, sgm (lr_from_winners on) 20 -> 1 (frame 0: a 37-pixel speck 0.9 m
// below the floor, deeper than the band), sgm with lr_from_winners off 2 -> 0. With the airframe's self mask
// (samples/self-masks/euroc-mav.yaml) the disparities that see it are dropped: sgm 1 -> 0, and even with the opening
// share 0.8, which lets sgm's road through on KITTI (17 specks in the 30 frames without the mask), none.
TEST(Quality, TheEurocFloorUnderTheAirframeMakesNoObstacles) {
    PARALLAX_REQUIRE_SHARED(mav, "euroc_mav/V1_01_easy_frames065-094/mav0/cam0/sensor.yaml");
    const std::string calib = mav + "," + test::sharedFile("euroc_mav/V1_01_easy_frames065-094/mav0/cam1/sensor.yaml");
    const std::string dir = test::sharedFile("euroc_mav/V1_01_easy_frames065-094/mav0");
    const std::string clip = "seq:" + dir + "/cam0/data," + dir + "/cam1/data";
    const std::string airframe = std::string(PARALLAX_SOURCE_DIR) + "/samples/self-masks/euroc-mav.yaml";
    config::PipelineConfig census, sgm, ownBest, sgmOpenShare;
    sgm.stereo.algorithm = ownBest.stereo.algorithm = sgmOpenShare.stereo.algorithm = stereo::Algorithm::Sgm;
    ownBest.sgm.lrFromWinners = false;
    sgmOpenShare.opening.minValidShare = 0.8;
    struct Case {
        std::string name;
        config::PipelineConfig cfg;
        std::string selfMask;
        int allowed;
    };
    const std::vector<Case> cases = {{"census", census, "", 0},
                                     {"sgm", sgm, "", 1},
                                     {"sgm without lr_from_winners", ownBest, "", 0},
                                     {"census, self mask", census, airframe, 0},
                                     {"sgm, self mask", sgm, airframe, 0},
                                     {"sgm, opening share 0.8, self mask", sgmOpenShare, airframe, 0}};
    for (const auto& c : cases) {
        int specks = 0;
        for (const std::int64_t frame : {0, 1, 2, 3, 4, 5, 6, 23, 29}) {
            auto r = pipeline::processClipFrame({clip, 1.0, calib, c.selfMask}, frame, c.cfg);
            ASSERT_TRUE(r.isOk()) << r.error();
            ASSERT_TRUE(r->roadProfile.has_value()) << c.name << " frame " << frame;
            for (const auto& o : r->obstacles) specks += o.bbox.y >= r->leftGray.rows * 4 / 5;
        }
        EXPECT_LE(specks, c.allowed) << c.name;
    }
}
