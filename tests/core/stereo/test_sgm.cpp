// The semi-global matcher against its plain reference (tests/core/stereo/reference_matcher.cpp), bit for bit,
// on every compiled SIMD target; and what SGM is for: filling where the local matchers leave holes.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "reference_matcher.hpp"
#include "stereo_test_support.hpp"
#include "stereo/local/local_kernels.hpp"
#include "stereo/matcher.hpp"
#include "stereo/sgm/sgm_kernels.hpp"
#include "support/test_support.hpp"

using namespace parallax;
using parallax::test::SgmReferenceSettings;
using parallax::test::countValid;
using parallax::test::differences;
using parallax::test::shiftedPair;

namespace {

cv::Mat runSgm(const cv::Mat& l, const cv::Mat& r, const SgmReferenceSettings& s, int threads = 2) {
    stereo::StereoParams sp;
    sp.algorithm = stereo::Algorithm::Sgm;
    sp.minDisparity = s.minDisparity;
    sp.numDisparities = s.numDisparities;
    sp.threads = threads;
    stereo::SgmParams p;
    p.paths = s.paths == 4 ? stereo::SgmPaths::Four : s.paths == 8 ? stereo::SgmPaths::Eight : stereo::SgmPaths::Five;
    p.p1 = s.p1;
    p.p2 = s.p2;
    p.p2Adaptive = s.p2Adaptive;
    p.subpixelP1Share = s.subpixelP1Share;
    p.lrFromWinners = s.lrFromWinners;
    // sgm.lr_check: the reference reads the tolerance from its refinements; the matcher must take it from its own key
    // only, so the local matchers' refine.lr_check it is also given is set to another value.
    p.lrCheck = s.refine.lrCheck;
    stereo::RefineParams refine = s.refine;
    refine.lrCheck = s.refine.lrCheck == 16 ? 0 : 16;
    const auto m = stereo::createSgmMatcher(sp, stereo::CensusParams{s.censusWindow, 1}, p, refine);
    stereo::DisparityMap out;
    const Status st = m->compute(l, r, out);
    EXPECT_TRUE(st.isOk()) << st.message();
    EXPECT_EQ(cv::countNonZero(out.valid), cv::countNonZero(out.disparity16 != stereo::kInvalidDisparity));
    return out.disparity16;
}

/// A textured plane at disparity 3 behind a textured rectangle at disparity 11: occlusions on the rectangle's left, right
/// pixels that no left pixel's winner lands on, and disparities the left-right check must refuse.
std::pair<cv::Mat, cv::Mat> occlusionPair(cv::Size size, int seed) {
    cv::RNG rng(static_cast<std::uint64_t>(seed));
    cv::Mat back(size.height, size.width + 16, CV_32F), front(size.height, size.width + 16, CV_32F);
    rng.fill(back, cv::RNG::UNIFORM, 0, 255);
    rng.fill(front, cv::RNG::UNIFORM, 0, 255);
    cv::GaussianBlur(back, back, {5, 5}, 1.2);
    cv::GaussianBlur(front, front, {3, 3}, 0.8);
    const cv::Rect rect(size.width / 3, size.height / 4, size.width / 3, size.height / 2);
    cv::Mat l(size, CV_8U), r(size, CV_8U);
    for (int y = 0; y < size.height; ++y)
        for (int x = 0; x < size.width; ++x) {
            // left (x, y) matches right (x - d, y): right(x) shows what the left saw at x + d
            l.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(rect.contains({x, y}) ? front.at<float>(y, x) : back.at<float>(y, x));
            const bool frontThere = rect.contains({x + 11, y});
            r.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(frontThere ? front.at<float>(y, x + 11) : back.at<float>(y, x + 3));
        }
    return {l, r};
}

const stereo::RefineParams kAll{10, 1, true, 0, false};
const stereo::RefineParams kNone{0, -1, false, 0, false};
/// kAll with the left-right check's second chance at the subpixel neighbour (refine.lr_subpixel_neighbour).
const stereo::RefineParams kAllNeighbour{10, 1, true, 0, false, 0, 1, true};

}  // namespace

TEST(Sgm, MatchesReferenceForEveryPathCountAndPenalty) {
    const auto [l, r] = shiftedPair({71, 53}, 6, 1);
    for (int paths : {4, 5, 8})
        for (bool adaptive : {false, true})
            for (const auto& [p1, p2] : {std::pair{10, 120}, std::pair{3, 40}, std::pair{40, 400}}) {
                const SgmReferenceSettings s{7, 0, 21, paths, p1, p2, adaptive, kAll};
                const std::string what = std::to_string(paths) + " paths, P1 " + std::to_string(p1) + ", P2 " + std::to_string(p2) +
                                         (adaptive ? " adaptive" : "");
                EXPECT_EQ(differences(runSgm(l, r, s), test::referenceSgm(l, r, s), what), 0);
            }
}

TEST(Sgm, MatchesReferenceForWindowsRangesBordersAndRefinements) {
    const auto [l, r] = shiftedPair({83, 37}, 4, 2);
    const SgmReferenceSettings cases[] = {
        {3, 0, 16, 5, 10, 120, true, kNone},
        {5, -3, 13, 8, 10, 120, true, kAll},                      // negative minimum, count not a multiple of 16
        {9, 2, 33, 4, 8, 90, false, {15, 0, true, 0, true}},      // partial left border, strict left-right check
        {11, 0, 7, 5, 10, 120, true, {0, 2, false, 60, false}},   // texture threshold
        {7, -8, 40, 8, 20, 200, false, {5, 1, true, 0, true}},
        {7, -8, 40, 8, 20, 200, false, {5, 1, true, 0, true, 0, 1, true}},  // second chance at the subpixel neighbour
        {5, 0, 21, 5, 10, 120, true, {0, 0, true, 0, false, 0, 1, true}},
        {7, -2, 19, 4, 13, 150, true, kAll, 37},    // subpixel P1 share: 4 * 13 * 37 / 100 rounds down
        {9, 0, 23, 8, 20, 175, false, kAll, 100},
        {5, -3, 13, 8, 10, 120, true, kAll, 0, true},  // right view from the winners
        {7, 2, 21, 4, 13, 150, true, kAllNeighbour, 75, true},
        {9, 2, 33, 5, 8, 90, false, {15, 0, true, 0, true}, 0, true},  // strict check, partial left border
        {7, -3, 22, 5, 20, 175, true, {0, 2, true, 0, false}, 75, true},  // the defaults' check: winners within 2
    };
    for (const auto& s : cases)
        EXPECT_EQ(differences(runSgm(l, r, s), test::referenceSgm(l, r, s), "census " + std::to_string(s.censusWindow) + ", range " +
                                                                                  std::to_string(s.minDisparity) + "+" +
                                                                                  std::to_string(s.numDisparities)),
                  0);
}

TEST(Sgm, BandsAcrossTallImagesSixteenBitAndThreadCounts) {
    // 263 rows: three bands with overlaps; 16-bit input (the guide is scaled to 8 bits).
    const auto [l, r] = shiftedPair({45, 263}, 5, 3);
    const auto [l16, r16] = shiftedPair({45, 263}, 5, 4, CV_16UC1, 4095);
    for (int paths : {5, 8}) {
        const SgmReferenceSettings s{7, 0, 12, paths, 10, 120, true, kAll};
        const cv::Mat one = runSgm(l, r, s, 1);
        EXPECT_EQ(differences(one, test::referenceSgm(l, r, s), "tall 8-bit"), 0);
        EXPECT_EQ(differences(runSgm(l, r, s, 3), one, "3 threads"), 0);
        EXPECT_EQ(differences(runSgm(l, r, s, 8), one, "8 threads"), 0);
        EXPECT_EQ(differences(runSgm(l16, r16, s), test::referenceSgm(l16, r16, s), "tall 16-bit"), 0);
    }
    EXPECT_EQ(stereo::sgm::bandCount(263), 3);
}

TEST(Sgm, PathValuesUseBytesExactlyWhereTheyFit) {
    stereo::sgm::SgmJob job;
    job.censusBits = 80;  // census 9x9
    job.p2 = 175;
    EXPECT_TRUE(stereo::sgm::pathValuesFitInByte(job));
    job.p2 = 176;
    EXPECT_FALSE(stereo::sgm::pathValuesFitInByte(job));
    // Both sides of the boundary, where a byte lane would first overflow, against the reference (16 bits there).
    const auto [l, r] = shiftedPair({75, 41}, 7, 13);
    for (int p2 : {175, 176})
        for (int paths : {5, 8}) {
            const SgmReferenceSettings s{9, -2, 29, paths, 20, p2, false, kAll};
            EXPECT_EQ(differences(runSgm(l, r, s), test::referenceSgm(l, r, s), "census 9, P2 " + std::to_string(p2)), 0);
        }
}

TEST(Sgm, BandPathsStartExactlyTheOverlapOutsideTheBand) {
    // 263 rows: bands [0, 87), [87, 175), [175, 263). Around each boundary the images are flat from kOverlapRows
    // above it to 20 rows below: a band's paths from above start in the flat rows and carry nothing, the textured
    // rows just above (which a longer overlap would reach) must not count; the paths from below of the band above
    // start in the flat rows too. A kernel whose paths started anywhere else differs from the reference there.
    auto [l, r] = shiftedPair({53, 263}, 4, 9);
    for (const int boundary : {87, 175}) {
        l.rowRange(boundary - stereo::sgm::kOverlapRows, boundary + 20).setTo(128);
        r.rowRange(boundary - stereo::sgm::kOverlapRows, boundary + 20).setTo(128);
    }
    ASSERT_EQ(stereo::sgm::bandRows(263, 1).first, 87);
    ASSERT_EQ(stereo::sgm::bandRows(263, 2).first, 175);
    for (int paths : {5, 8}) {
        const SgmReferenceSettings s{7, 0, 12, paths, 10, 120, false, kNone};
        const cv::Mat one = runSgm(l, r, s, 1);
        EXPECT_EQ(differences(one, test::referenceSgm(l, r, s), "flat rows at the band boundaries, " + std::to_string(paths) + " paths"), 0);
        EXPECT_EQ(differences(runSgm(l, r, s, 3), one, "3 threads"), 0);
    }
}

TEST(Sgm, EverySimdTargetMatchesReference) {
    const auto targets = stereo::local::availableTargets();
    ASSERT_FALSE(targets.empty());
    const auto [l, r] = shiftedPair({67, 49}, 5, 11);
    // Byte lanes (census bits + P2 <= 255) and 16-bit lanes (the last two).
    const SgmReferenceSettings settings[] = {{7, 0, 19, 5, 10, 120, true, kAll}, {9, -3, 35, 8, 7, 150, false, kAll},
                                             {5, 0, 64, 4, 10, 120, true, kNone}, {9, 0, 70, 5, 20, 300, true, kAll},
                                             {11, -5, 37, 8, 20, 200, false, kAll}, {7, 0, 19, 5, 10, 120, true, kAllNeighbour},
                                             {9, 0, 70, 8, 20, 300, true, kAllNeighbour},
                                             // census 3 and 11 in bytes: the costs' fewest and most words
                                             {3, 0, 16, 5, 10, 120, true, kAll}, {11, 0, 7, 5, 10, 120, true, kAll},
                                             // the subpixel parabola with part or all of the paths' P1 taken off
                                             {7, 0, 19, 5, 10, 120, true, kAll, 75}, {9, 0, 70, 8, 20, 300, true, kAllNeighbour, 100},
                                             // the right view from the winners only (sgm.lr_from_winners)
                                             {7, 0, 19, 5, 10, 120, true, kAll, 0, true}, {9, -3, 35, 8, 7, 150, false, kAllNeighbour, 75, true}};
    for (const auto& target : targets) {
        ASSERT_TRUE(stereo::local::restrictTarget(target)) << target;
        for (const auto& s : settings)
            EXPECT_EQ(differences(runSgm(l, r, s), test::referenceSgm(l, r, s), target + " " + std::to_string(s.paths) + " paths"), 0);
        RecordProperty("sgm_target_" + target, "bit-exact");
    }
    ASSERT_TRUE(stereo::local::restrictTarget(""));
}

// The right view from the winners where it matters: occluded pixels, right pixels no winner lands on (they do not
// object), a texture threshold and uniqueness rejecting winners that still bid; every target and path count.
TEST(Sgm, RightViewFromTheWinnersAroundAnOcclusion) {
    const auto [l, r] = occlusionPair({97, 61}, 17);
    const stereo::RefineParams withTexture{10, 1, true, 40, false};
    for (const auto& target : stereo::local::availableTargets()) {
        ASSERT_TRUE(stereo::local::restrictTarget(target)) << target;
        for (int paths : {4, 5, 8})
            for (const auto& refine : {kAll, kAllNeighbour, withTexture}) {
                const SgmReferenceSettings s{7, 0, 20, paths, 10, 120, true, refine, 75, true};
                EXPECT_EQ(differences(runSgm(l, r, s), test::referenceSgm(l, r, s), target + " occlusion, " + std::to_string(paths) + " paths"), 0);
            }
    }
    ASSERT_TRUE(stereo::local::restrictTarget(""));
    // Observable: the winners' right view objects less than each right pixel's own best, and the check still refuses
    // some pixels (the occluded strip left of the rectangle).
    const cv::Mat winners = test::referenceSgm(l, r, {7, 0, 20, 5, 10, 120, true, kAll, 75, true});
    const cv::Mat own = test::referenceSgm(l, r, {7, 0, 20, 5, 10, 120, true, kAll, 75, false});
    const cv::Mat unchecked = test::referenceSgm(l, r, {7, 0, 20, 5, 10, 120, true, {10, -1, true, 0, false}, 75, true});
    EXPECT_GT(countValid(winners), countValid(own));
    EXPECT_GT(countValid(unchecked), countValid(winners));
}

// refine.reject_clipped in the semi-global matcher: the patches' windows are rejected after aggregation (their
// winners still bid for the right view); bit-exact with the reference on every target, on and off.
TEST(Sgm, ClippedWindowsAreRejectedOnEveryTarget) {
    const auto p = test::clippedPair({79, 63}, 6, 13);
    const auto p16 = test::clippedPair({79, 63}, 6, 13, CV_16UC1, 4095);
    for (const auto& target : stereo::local::availableTargets()) {
        ASSERT_TRUE(stereo::local::restrictTarget(target)) << target;
        for (const bool reject : {true, false})
            for (const bool winners : {true, false})
                for (const auto* pair : {&p, &p16}) {
                    stereo::RefineParams refine = kAll;
                    refine.rejectClipped = reject;
                    const SgmReferenceSettings s{7, 0, 16, 5, 10, 120, true, refine, 75, winners};
                    const std::string what = target + (reject ? " rejecting" : " keeping") + (winners ? ", winners" : "") +
                                             (pair == &p ? "" : ", 12-bit");
                    const cv::Mat fast = runSgm(pair->left, pair->right, s);
                    EXPECT_EQ(differences(fast, test::referenceSgm(pair->left, pair->right, s), what), 0);
                }
    }
    ASSERT_TRUE(stereo::local::restrictTarget(""));
    // Observable with no other refinement: off, sgm fills the patches from their neighbours' paths; on, they are unmatched.
    for (const bool reject : {false, true}) {
        stereo::RefineParams refine = kNone;
        refine.rejectClipped = reject;
        const cv::Mat d = runSgm(p.left, p.right, {7, 0, 16, 5, 10, 120, true, refine, 75, true});
        for (const cv::Point c : {p.whiteCentre, p.blackCentre})
            EXPECT_EQ(d.at<std::int16_t>(c) == stereo::kInvalidDisparity, reject) << (reject ? "rejecting" : "keeping");
    }
}

TEST(Sgm, RealSceneMatchesReference) {
    PARALLAX_REQUIRE_SHARED(lp, "middlebury2001/tsukuba/im3.png");
    cv::Mat l = cv::imread(lp, cv::IMREAD_GRAYSCALE), r = cv::imread(test::sharedFile("middlebury2001/tsukuba/im4.png"), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(l.empty());
    const cv::Rect crop(90, 80, 131, 97);
    l = l(crop).clone();
    r = r(crop).clone();
    for (int paths : {5, 8}) {
        for (const auto& refine : {kAll, kAllNeighbour}) {
            const SgmReferenceSettings s{7, 0, 16, paths, 10, 120, true, refine};
            EXPECT_EQ(differences(runSgm(l, r, s), test::referenceSgm(l, r, s), "tsukuba"), 0);
        }
        // The second chance is exercised: on a real scene it keeps pixels the plain check rejects.
        const cv::Mat with = test::referenceSgm(l, r, {7, 0, 16, paths, 10, 120, true, kAllNeighbour});
        const cv::Mat without = test::referenceSgm(l, r, {7, 0, 16, paths, 10, 120, true, kAll});
        EXPECT_GT(countValid(with), countValid(without));
        // So is the right view from the winners: it objects less than each right pixel's own best.
        for (const auto& refine : {kAll, kAllNeighbour}) {
            const SgmReferenceSettings s{7, 0, 16, paths, 10, 120, true, refine, 75, true};
            const cv::Mat fromWinners = test::referenceSgm(l, r, s);
            EXPECT_EQ(differences(runSgm(l, r, s), fromWinners, "tsukuba, right view from the winners"), 0);
            EXPECT_GT(countValid(fromWinners), countValid(test::referenceSgm(l, r, {7, 0, 16, paths, 10, 120, true, refine, 75})));
        }
    }
}

// Why the sums lose part of P1 before the parabola: on a surface between two whole disparities every path adds P1 to
// both neighbours of the winner, and the plain parabola pulls the disparity to the whole pixel.
TEST(Sgm, SubpixelP1ShareFollowsAShiftBetweenWholePixels) {
    cv::RNG rng(21);
    cv::Mat base(70, 220, CV_32F);
    rng.fill(base, cv::RNG::UNIFORM, 0, 255);
    cv::GaussianBlur(base, base, {0, 0}, 2.0);
    for (double shift : {6.25, 6.5, 6.75}) {
        // right(x) = base(x + shift), linearly interpolated: left (x, y) matches right (x - shift, y).
        const cv::Mat move = (cv::Mat_<double>(2, 3) << 1, 0, -shift, 0, 1, 0);
        cv::Mat l8, r8, moved;
        cv::warpAffine(base, moved, move, base.size(), cv::INTER_LINEAR);
        base(cv::Rect(0, 0, 200, 70)).convertTo(l8, CV_8U);
        moved(cv::Rect(0, 0, 200, 70)).convertTo(r8, CV_8U);
        double error[2] = {0, 0};
        int counted[2] = {0, 0};
        for (int i = 0; i < 2; ++i) {
            const SgmReferenceSettings s{9, 0, 16, 5, 20, 175, true, kAll, i == 0 ? 0 : 75};
            const cv::Mat d = runSgm(l8, r8, s);
            for (int y = 10; y < 60; ++y)
                for (int x = 30; x < 190; ++x)
                    if (const int v = d.at<std::int16_t>(y, x); v != stereo::kInvalidDisparity) {
                        error[i] += std::abs(v / 16.0 - shift);
                        ++counted[i];
                    }
        }
        ASSERT_GT(counted[0], 5000);
        ASSERT_GT(counted[1], 5000);
        const double plain = error[0] / counted[0], unlocked = error[1] / counted[1];
        std::printf("shift %.2f px: mean error %.3f px plain, %.3f px with 75 %% of P1 off\n", shift, plain, unlocked);
        // Measured: 0.139 -> 0.003 px at 6.5, 0.20 -> 0.16 px at the quarters (there the census costs' own shape
        // pulls the parabola towards the whole pixel too).
        EXPECT_LT(unlocked, (shift == 6.5 ? 0.2 : 0.9) * plain) << shift;
    }
}

// What the aggregation is for: a textureless stripe that the census/SHD window cannot match is filled by
// SGM from its textured surroundings, at the right disparity.
TEST(Sgm, FillsATexturelessStripeAtItsSurroundingsDisparity) {
    auto [l, r] = shiftedPair({160, 90}, 9, 5);
    // A flat band of rows 40..49 in both views (no texture at all).
    l.rowRange(40, 50).setTo(128);
    r.rowRange(40, 50).setTo(128);
    const SgmReferenceSettings s{7, 0, 24, 8, 10, 120, true, {0, 1, false, 0, false}};
    const cv::Mat d = runSgm(l, r, s);
    int inStripe = 0, right = 0;
    for (int y = 42; y < 48; ++y)
        for (int x = 40; x < 150; ++x) {
            const int v = d.at<std::int16_t>(y, x);
            if (v == stereo::kInvalidDisparity) continue;
            ++inStripe;
            right += std::abs(v - 9 * 16) <= 16;
        }
    EXPECT_GT(inStripe, 6 * 110 * 8 / 10);
    EXPECT_GT(right, inStripe * 9 / 10);
}

TEST(Sgm, RefusesACensusWindowItIsNotBuiltFor) {
    // Set in code past the registry's range check: an error naming the key, not an abort in the kernel.
    const auto [l, r] = shiftedPair({40, 30}, 3, 3);
    stereo::StereoParams sp;
    sp.algorithm = stereo::Algorithm::Sgm;
    sp.numDisparities = 16;
    for (int window : {1, 13}) {
        const auto m = stereo::createSgmMatcher(sp, stereo::CensusParams{window, 1}, stereo::SgmParams{}, kAll);
        stereo::DisparityMap out;
        const Status st = m->compute(l, r, out);
        ASSERT_FALSE(st.isOk()) << window;
        EXPECT_NE(st.message().find("census.window " + std::to_string(window)), std::string::npos) << st.message();
    }
}
