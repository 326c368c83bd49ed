// The fast SAD and census/SHD matchers against the plain reference, bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "reference_matcher.hpp"
#include "stereo_test_support.hpp"
#include "stereo/local/local_kernels.hpp"
#include "stereo/matcher.hpp"
#include "support/test_support.hpp"

using namespace parallax;
using parallax::test::countValid;
using parallax::test::differences;
using parallax::test::shiftedPair;
using parallax::test::ReferenceCost;
using parallax::test::ReferenceSettings;

namespace {

std::pair<cv::Mat, cv::Mat> noisePair(cv::Size size, int seed) {
    cv::RNG rng(static_cast<std::uint64_t>(seed));
    cv::Mat l(size, CV_8UC1), r(size, CV_8UC1);
    rng.fill(l, cv::RNG::UNIFORM, 0, 256);
    rng.fill(r, cv::RNG::UNIFORM, 0, 256);
    return {l, r};
}

cv::Mat runFast(const cv::Mat& l, const cv::Mat& r, const ReferenceSettings& s, int threads = 2, int preOpening = 1) {
    stereo::StereoParams sp;
    sp.minDisparity = s.minDisparity;
    sp.numDisparities = s.numDisparities;
    sp.threads = threads;
    std::unique_ptr<stereo::Matcher> m;
    if (s.cost == ReferenceCost::Sad) {
        m = stereo::createSadMatcher(sp, stereo::SadParams{s.window}, s.refine);
    } else {
        m = stereo::createCensusMatcher(sp, stereo::CensusParams{s.censusWindow, preOpening}, stereo::ShdParams{s.window}, s.refine);
    }
    stereo::DisparityMap out;
    const Status st = m->compute(l, r, out);
    EXPECT_TRUE(st.isOk()) << st.message();
    EXPECT_EQ(cv::countNonZero(out.valid), cv::countNonZero(out.disparity16 != stereo::kInvalidDisparity));
    return out.disparity16;
}

stereo::RefineParams refineOff() { return {0, -1, false, 0, false}; }

}  // namespace

TEST(LocalMatchers, SadMatchesReferenceForEveryWindow) {
    const auto [l, r] = shiftedPair({83, 71}, 6, 1);
    for (int window = 3; window <= 31; window += 2) {
        ReferenceSettings s{ReferenceCost::Sad, window, 7, 0, 13, refineOff()};
        EXPECT_EQ(differences(runFast(l, r, s), test::referenceDisparity(l, r, s), "sad window " + std::to_string(window)), 0);
    }
}

TEST(LocalMatchers, SadMatchesReferenceForRangesAndRefinements) {
    const auto [l, r] = shiftedPair({77, 43}, 9, 2);
    const stereo::RefineParams refinements[] = {refineOff(), {15, -1, false, 0, false}, {0, 1, false, 0, false}, {0, -1, true, 0, false},
                                                {0, -1, false, 300, false}, {10, 0, true, 150, false}, {0, -1, false, 0, true},
                                                {10, 1, true, 0, true}, {10, 1, true, 0, true, 0, 1, true}, {0, 0, true, 0, false, 0, 1, true}};
    const std::pair<int, int> ranges[] = {{0, 1}, {0, 2}, {0, 16}, {0, 17}, {-5, 20}, {3, 33}, {0, 40}};
    for (const auto& [dmin, nd] : ranges)
        for (const auto& refine : refinements) {
            ReferenceSettings s{ReferenceCost::Sad, 5, 7, dmin, nd, refine};
            const std::string what = "sad range " + std::to_string(dmin) + "+" + std::to_string(nd) + " uniq " +
                                     std::to_string(refine.uniqueness) + " lr " + std::to_string(refine.lrCheck) + " sub " +
                                     std::to_string(refine.subpixel) + " tex " + std::to_string(refine.textureThreshold) +
                                     " border " + std::to_string(refine.partialLeftBorder) + " lr neighbour " +
                                     std::to_string(refine.lrSubpixelNeighbour);
            EXPECT_EQ(differences(runFast(l, r, s), test::referenceDisparity(l, r, s), what), 0);
        }
}

TEST(LocalMatchers, SadOnRandomNoiseAndLargeWindowsUsesWideSums) {
    const auto [l, r] = noisePair({97, 67}, 3);
    for (int window : {15, 17, 25}) {
        ReferenceSettings s{ReferenceCost::Sad, window, 7, 0, 21, {10, 1, true, 0}};
        EXPECT_EQ(differences(runFast(l, r, s), test::referenceDisparity(l, r, s), "noise sad " + std::to_string(window)), 0);
    }
}

TEST(LocalMatchers, SadOnTenAndSixteenBitInput) {
    for (int maxValue : {1023, 65535}) {
        const auto [l, r] = shiftedPair({61, 39}, 5, 4, CV_16UC1, maxValue);
        for (int window : {3, 7, 21}) {
            ReferenceSettings s{ReferenceCost::Sad, window, 7, 0, 12, {10, 1, true, 0}};
            EXPECT_EQ(differences(runFast(l, r, s), test::referenceDisparity(l, r, s),
                                  "16-bit max " + std::to_string(maxValue) + " window " + std::to_string(window)),
                      0);
        }
    }
}

// refine.reject_clipped: a window all at the white level (255, or 2^bits - 1 for a 10-bit sensor) or all 0 holds
// nothing to match. Bit-exact on and off; on, the patches' centres are invalid, off, the matchers give them a disparity.
TEST(LocalMatchers, ClippedWindowsAreRejected) {
    for (const auto& [type, white] : {std::pair{CV_8UC1, 255}, std::pair{CV_16UC1, 1023}}) {
        const auto p = test::clippedPair({73, 61}, 5, 12, type, white);
        for (auto cost : {ReferenceCost::Sad, ReferenceCost::Census})
            for (const bool reject : {true, false}) {
                ReferenceSettings s{cost, 7, 5, 0, 16, {0, -1, true, 0, false}};
                s.refine.rejectClipped = reject;
                const cv::Mat fast = runFast(p.left, p.right, s);
                const std::string what = std::string(cost == ReferenceCost::Sad ? "sad" : "census") + " white " +
                                         std::to_string(white) + (reject ? " rejecting" : " keeping");
                EXPECT_EQ(differences(fast, test::referenceDisparity(p.left, p.right, s), what), 0);
                for (const cv::Point c : {p.whiteCentre, p.blackCentre})
                    EXPECT_EQ(fast.at<std::int16_t>(c) == stereo::kInvalidDisparity, reject)
                        << what << " at " << c.x << "," << c.y;
            }
    }
}

TEST(LocalMatchers, CensusMatchesReferenceForEveryWindowPair) {
    const auto [l, r] = shiftedPair({71, 57}, 4, 5);
    for (int cw = 3; cw <= 11; cw += 2)
        for (int sw = 3; sw <= 21; sw += 2) {
            ReferenceSettings s{ReferenceCost::Census, sw, cw, 0, 9, {5, 1, true, 0}};
            EXPECT_EQ(differences(runFast(l, r, s), test::referenceDisparity(l, r, s),
                                  "census " + std::to_string(cw) + " shd " + std::to_string(sw)),
                      0);
        }
}

TEST(LocalMatchers, CensusWithPreOpeningRangesAndSixteenBit) {
    const auto [l, r] = shiftedPair({79, 45}, 7, 6);
    for (int opening : {1, 3, 5, 7}) {
        cv::Mat lo = l.clone(), ro = r.clone();
        if (opening > 1) {
            const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, {opening, opening});
            cv::morphologyEx(l, lo, cv::MORPH_OPEN, k);
            cv::morphologyEx(r, ro, cv::MORPH_OPEN, k);
        }
        ReferenceSettings s{ReferenceCost::Census, 5, 5, -2, 19, {10, 1, true, 0}};
        EXPECT_EQ(differences(runFast(l, r, s, 2, opening), test::referenceDisparity(lo, ro, s), "opening " + std::to_string(opening)), 0);
    }
    const auto [l16, r16] = shiftedPair({53, 41}, 3, 7, CV_16UC1, 1023);
    ReferenceSettings s{ReferenceCost::Census, 7, 11, 0, 8, {10, 1, true, 0}};
    EXPECT_EQ(differences(runFast(l16, r16, s), test::referenceDisparity(l16, r16, s), "census 16-bit"), 0);
}

TEST(LocalMatchers, ThreadCountDoesNotChangeResults) {
    const auto [l, r] = shiftedPair({129, 97}, 8, 8);
    for (auto cost : {ReferenceCost::Sad, ReferenceCost::Census}) {
        ReferenceSettings s{cost, 9, 7, 0, 24, {10, 1, true, 0}};
        const cv::Mat one = runFast(l, r, s, 1), three = runFast(l, r, s, 3), eight = runFast(l, r, s, 8);
        EXPECT_EQ(differences(three, one, "3 threads"), 0);
        EXPECT_EQ(differences(eight, one, "8 threads"), 0);
    }
}

TEST(LocalMatchers, TinyImagesAreAllInvalidNotACrash) {
    const auto [l, r] = noisePair({9, 7}, 9);
    ReferenceSettings s{ReferenceCost::Sad, 7, 7, 0, 16, refineOff()};
    const cv::Mat d = runFast(l, r, s);
    EXPECT_EQ(cv::countNonZero(d != stereo::kInvalidDisparity), 0);
}

TEST(LocalMatchers, RecoverAKnownShift) {
    const auto [l, r] = shiftedPair({160, 120}, 11, 10);
    for (auto cost : {ReferenceCost::Sad, ReferenceCost::Census}) {
        ReferenceSettings s{cost, 7, 7, 0, 32, {10, 1, true, 0}};
        const cv::Mat d = runFast(l, r, s);
        int valid = 0, right = 0;
        for (int y = 0; y < d.rows; ++y)
            for (int x = 0; x < d.cols; ++x)
                if (d.at<std::int16_t>(y, x) != stereo::kInvalidDisparity) {
                    ++valid;
                    right += std::abs(d.at<std::int16_t>(y, x) - 11 * 16) <= 8;
                }
        EXPECT_GT(valid, 5000);
        EXPECT_GT(right, valid * 95 / 100);
    }
}

TEST(LocalMatchers, RealSceneMatchesReference) {
    PARALLAX_REQUIRE_SHARED(lp, "middlebury2001/tsukuba/im3.png");
    const std::string rp = test::sharedFile("middlebury2001/tsukuba/im4.png");
    cv::Mat l = cv::imread(lp, cv::IMREAD_GRAYSCALE), r = cv::imread(rp, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(l.empty());
    ASSERT_FALSE(r.empty());
    const cv::Rect crop(100, 90, 121, 87);  // odd size, textured region
    l = l(crop).clone();
    r = r(crop).clone();
    for (auto cost : {ReferenceCost::Sad, ReferenceCost::Census}) {
        int validPixels[2] = {0, 0};
        for (bool neighbour : {false, true}) {
            ReferenceSettings s{cost, 7, 5, 0, 16, {10, 1, true, 0, false, 0, 1, neighbour}};
            const cv::Mat reference = test::referenceDisparity(l, r, s);
            EXPECT_EQ(differences(runFast(l, r, s), reference, "tsukuba"), 0);
            validPixels[neighbour] = countValid(reference);
        }
        EXPECT_GT(validPixels[1], validPixels[0]);  // the left-right check's second chance is exercised
    }
}

TEST(LocalMatchers, EverySimdTargetMatchesReference) {
    // Dispatch picks the best target; force each compiled one in turn (scalar, SSE4, AVX2, AVX-512 here).
    const auto targets = stereo::local::availableTargets();
    ASSERT_FALSE(targets.empty());
    const auto [l, r] = shiftedPair({67, 49}, 5, 11);
    const auto [l16, r16] = shiftedPair({67, 49}, 5, 12, CV_16UC1, 4095);
    const ReferenceSettings settings[] = {{ReferenceCost::Sad, 5, 7, 0, 19, {10, 1, true, 40}},
                                          {ReferenceCost::Sad, 19, 7, -3, 11, {10, 1, true, 0}},
                                          {ReferenceCost::Census, 9, 11, 0, 23, {10, 1, true, 0}},
                                          {ReferenceCost::Census, 7, 9, -2, 21, {10, 1, true, 0, true, 0, 1, true}}};
    for (const auto& target : targets) {
        ASSERT_TRUE(stereo::local::restrictTarget(target)) << target;
        EXPECT_EQ(stereo::local::activeTarget(), target);
        for (const auto& s : settings) {
            EXPECT_EQ(differences(runFast(l, r, s), test::referenceDisparity(l, r, s), target + " 8-bit"), 0);
            EXPECT_EQ(differences(runFast(l16, r16, s), test::referenceDisparity(l16, r16, s), target + " 16-bit"), 0);
        }
        RecordProperty("target_" + target, "bit-exact");
    }
    ASSERT_TRUE(stereo::local::restrictTarget(""));
}

TEST(LocalMatchers, CensusHammingDistancesAreExactOnEverySimdTarget) {
    // The ground rematch's kernel: per pixel, the bits in which two census strings differ, for every word count the
    // census windows allow and lengths that end inside a vector and on its edge.
    cv::RNG rng(17);
    for (const int words : {1, 2, 3, 5, 8}) {
        const std::size_t planeSize = 300;
        std::vector<std::uint16_t> left(planeSize * words), right(planeSize * words);
        for (auto& w : left) w = static_cast<std::uint16_t>(rng.uniform(0, 65536));
        for (auto& w : right) w = static_cast<std::uint16_t>(rng.uniform(0, 65536));
        for (const int count : {1, 31, 64, 97, 290}) {
            std::vector<std::uint16_t> expected(static_cast<std::size_t>(count));
            for (int i = 0; i < count; ++i) {
                int bits = 0;
                for (int p = 0; p < words; ++p)
                    for (unsigned v = left[p * planeSize + i + 3] ^ right[p * planeSize + i]; v; v &= v - 1) ++bits;
                expected[static_cast<std::size_t>(i)] = static_cast<std::uint16_t>(bits);
            }
            for (const auto& target : stereo::local::availableTargets()) {
                ASSERT_TRUE(stereo::local::restrictTarget(target)) << target;
                std::vector<std::uint16_t> out(static_cast<std::size_t>(count), 0xFFFF);
                stereo::local::censusHamming(left.data() + 3, right.data(), planeSize, words, count, out.data());
                EXPECT_EQ(out, expected) << target << ", " << words << " words, " << count << " pixels";
            }
        }
    }
    ASSERT_TRUE(stereo::local::restrictTarget(""));
}

TEST(LocalMatchers, FlatCostsAreRejectedWhereOnlyNoiseMatches) {
    // Left half: a textured plane at disparity 5; right half: a plain bright patch under independent sensor noise (2
    // grey levels) in each view, as a noisy camera's sky. The noise's census strings match every disparity about as
    // well, so its winners are chance; refine.flat_cost_share rejects them and keeps the plane. Bit-exact with the
    // reference on every SIMD target, 8- and 16-bit.
    auto [l, r] = shiftedPair({120, 64}, 5, 21);
    cv::Mat noiseL(64, 56, CV_32F), noiseR(64, 56, CV_32F);
    cv::RNG rng(5);
    rng.fill(noiseL, cv::RNG::NORMAL, 200, 2);
    rng.fill(noiseR, cv::RNG::NORMAL, 200, 2);
    noiseL.convertTo(l(cv::Rect(64, 0, 56, 64)), CV_8U);
    noiseR.convertTo(r(cv::Rect(64, 0, 56, 64)), CV_8U);
    cv::Mat l16, r16;
    l.convertTo(l16, CV_16U, 4);
    r.convertTo(r16, CV_16U, 4);
    ReferenceSettings s{ReferenceCost::Census, 11, 9, 0, 24, {0, 1, true, 0}};
    const cv::Mat off = runFast(l, r, s);
    s.refine.flatCostShare = 75;
    const auto targets = stereo::local::availableTargets();
    for (const auto& target : targets) {
        ASSERT_TRUE(stereo::local::restrictTarget(target)) << target;
        EXPECT_EQ(differences(runFast(l, r, s), test::referenceDisparity(l, r, s), target + " 8-bit"), 0);
        EXPECT_EQ(differences(runFast(l16, r16, s), test::referenceDisparity(l16, r16, s), target + " 16-bit"), 0);
    }
    ASSERT_TRUE(stereo::local::restrictTarget(""));
    const cv::Mat on = runFast(l, r, s);
    const cv::Rect plane(40, 8, 20, 48), noise(72, 8, 40, 48);  // clear of the left border and of the seam's windows
    EXPECT_GT(countValid(off(noise)), 100) << "the noise matches by chance without the rule";
    EXPECT_LT(countValid(on(noise)), countValid(off(noise)) / 10);
    EXPECT_EQ(countValid(on(plane)), countValid(off(plane))) << "a textured surface has a distinct minimum";
    EXPECT_GT(countValid(on(plane)), plane.area() * 9 / 10);
}

TEST(LocalMatchers, SpeckleFilterRemovesSmallIslandsAndKeepsSurfaces) {
    // A textured plane at disparity 6 with two patches of their own texture at disparity 20: one 9x9 (an island
    // as noise or a plain wall makes), one 48x48 (a surface). refine.speckle_window 200 removes the first only.
    auto [l, r] = shiftedPair({200, 120}, 6, 3);
    cv::RNG rng(9);
    auto paste = [&](cv::Rect at) {
        cv::Mat patch(at.size(), CV_8UC1);
        rng.fill(patch, cv::RNG::UNIFORM, 0, 256);
        cv::GaussianBlur(patch, patch, {3, 3}, 0.8);
        patch.copyTo(l(at));
        patch.copyTo(r(at - cv::Point(20, 0)));
    };
    const cv::Rect island(60, 20, 9, 9), surface(120, 50, 48, 48);
    paste(island);
    paste(surface);
    auto atTwenty = [](const cv::Mat& d16, cv::Rect area) {
        cv::Mat m = (d16(area) >= 19 * stereo::kDisparityScale) & (d16(area) <= 21 * stereo::kDisparityScale);
        return cv::countNonZero(m);
    };
    stereo::RefineParams refine;  // the defaults: left-right check 1 px, subpixel
    const ReferenceSettings off{ReferenceCost::Census, 5, 5, 0, 32, refine};
    const cv::Mat plain = runFast(l, r, off);
    ASSERT_GT(atTwenty(plain, island), 20) << "the island matches at its own disparity";
    ASSERT_GT(atTwenty(plain, surface), 1500);
    refine.speckleWindow = 200;
    refine.speckleRange = 1;
    const cv::Mat filtered = runFast(l, r, ReferenceSettings{ReferenceCost::Census, 5, 5, 0, 32, refine});
    EXPECT_EQ(atTwenty(filtered, island), 0) << "an island under 200 px is invalid";
    EXPECT_EQ(atTwenty(filtered, surface), atTwenty(plain, surface)) << "a surface stays whole";
    const cv::Rect background(0, 0, 50, 120);
    EXPECT_EQ(cv::countNonZero(filtered(background) != stereo::kInvalidDisparity), cv::countNonZero(plain(background) != stereo::kInvalidDisparity));
}

TEST(DisparityMap, FromFloatRoundsHalfAwayFromZeroAndRefusesWhatItCannotHold) {
    // Every 1/32 px from -40 to 40 (the halves of the 1/16 px steps among them), the float just below and above a
    // half, and the values the fixed point cannot hold: each as std::lround rounds it, or invalid.
    std::vector<float> values;
    for (int i = -1280; i <= 1280; ++i) values.push_back(static_cast<float>(i) / 32.f);
    for (float half : {0.5f / 16, 2.5f / 16, -0.5f / 16, -7.5f / 16, 1999.5f / 16})
        for (float v : {std::nextafter(half, 0.f), half, std::nextafter(half, 1e9f * half)}) values.push_back(v);
    const float bad[] = {std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(), std::nanf(""), 2000.f, -2500.f};
    for (float v : bad) values.push_back(v);
    cv::Mat d(1, static_cast<int>(values.size()), CV_32F, values.data()), valid(d.size(), CV_8U, cv::Scalar(255));
    valid.at<std::uint8_t>(0, 3) = 0;
    const stereo::DisparityMap m = stereo::DisparityMap::fromFloat(d, valid, 0, 64);
    for (int x = 0; x < d.cols; ++x) {
        const float v = values[static_cast<std::size_t>(x)];
        const bool holdable = x != 3 && std::isfinite(v) && std::abs(v) < 2000.f;
        const int expected = holdable ? static_cast<int>(std::lround(v * stereo::kDisparityScale)) : stereo::kInvalidDisparity;
        EXPECT_EQ(m.disparity16.at<std::int16_t>(0, x), expected) << "value " << v;
        EXPECT_EQ(m.valid.at<std::uint8_t>(0, x) != 0, holdable) << "value " << v;
    }
}
