#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <opencv2/core.hpp>

#include "capture/sensor_tracks.hpp"
#include "filter/filters.hpp"
#include "stereo/local/local_kernels.hpp"
#include "support/test_support.hpp"

#include <fstream>

using namespace parallax;

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

/// Brute-force weighted guided filter (the definition), in double.
cv::Mat referenceGuided(const cv::Mat& guide, const cv::Mat& disparity, const cv::Mat& valid, int r, double eps) {
    const int w = guide.cols, h = guide.rows;
    auto I = [&](int x, int y) {
        return guide.depth() == CV_16U ? guide.at<std::uint16_t>(y, x) / 65535.0 : guide.at<std::uint8_t>(y, x) / 255.0;
    };
    auto V = [&](int x, int y) { return x >= 0 && y >= 0 && x < w && y < h && valid.at<std::uint8_t>(y, x) != 0; };
    cv::Mat A(h, w, CV_64F, cv::Scalar(0)), B(h, w, CV_64F, cv::Scalar(0)), has(h, w, CV_8U, cv::Scalar(0));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            double n = 0, si = 0, sp = 0, sii = 0, sip = 0;
            for (int dy = -r; dy <= r; ++dy)
                for (int dx = -r; dx <= r; ++dx) {
                    if (!V(x + dx, y + dy)) continue;
                    const double i = I(x + dx, y + dy), p = disparity.at<float>(y + dy, x + dx);
                    n += 1;
                    si += i;
                    sp += p;
                    sii += i * i;
                    sip += i * p;
                }
            if (n == 0) continue;
            const double mi = si / n, mp = sp / n, var = sii / n - mi * mi, cov = sip / n - mi * mp;
            A.at<double>(y, x) = cov / (var + eps);
            B.at<double>(y, x) = mp - A.at<double>(y, x) * mi;
            has.at<std::uint8_t>(y, x) = 1;
        }
    cv::Mat out = disparity.clone();
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if (!V(x, y)) continue;
            double n = 0, sa = 0, sb = 0;
            for (int dy = -r; dy <= r; ++dy)
                for (int dx = -r; dx <= r; ++dx) {
                    const int xx = x + dx, yy = y + dy;
                    if (xx < 0 || yy < 0 || xx >= w || yy >= h || !has.at<std::uint8_t>(yy, xx)) continue;
                    n += 1;
                    sa += A.at<double>(yy, xx);
                    sb += B.at<double>(yy, xx);
                }
            out.at<float>(y, x) = static_cast<float>((sa * I(x, y) + sb) / n);
        }
    return out;
}

/// A random guide (the whole range of its depth), a disparity uniform in [lo, hi) and every pixel valid.
struct FilterCase {
    cv::Mat guide, disparity, valid;
};
FilterCase randomCase(cv::RNG& rng, cv::Size size, int guideDepth, double lo, double hi) {
    FilterCase c{cv::Mat(size, guideDepth), cv::Mat(size, CV_32F), cv::Mat(size, CV_8U, cv::Scalar(255))};
    rng.fill(c.guide, cv::RNG::UNIFORM, 0, guideDepth == CV_16U ? 65536 : 256);
    rng.fill(c.disparity, cv::RNG::UNIFORM, lo, hi);
    return c;
}

/// Largest |filtered - definition| over the valid pixels; invalid pixels must keep what they held.
double worstAgainstTheDefinition(const cv::Mat& guide, const cv::Mat& disparity, const cv::Mat& valid, int r, double eps) {
    cv::Mat fast = disparity.clone();
    filter::guidedFilter(guide, fast, valid, r, eps);
    const cv::Mat ref = referenceGuided(guide, disparity, valid, r, eps);
    double worst = 0;
    for (int y = 0; y < fast.rows; ++y)
        for (int x = 0; x < fast.cols; ++x) {
            if (!valid.at<std::uint8_t>(y, x)) {
                EXPECT_EQ(std::memcmp(&fast.at<float>(y, x), &disparity.at<float>(y, x), sizeof(float)), 0) << "invalid pixel written";
                continue;
            }
            worst = std::max(worst, static_cast<double>(std::abs(fast.at<float>(y, x) - ref.at<float>(y, x))));
        }
    return worst;
}

}  // namespace

TEST(GuidedFilter, MatchesTheWeightedDefinitionAndIgnoresInvalidPixels) {
    cv::RNG rng(5);
    auto [guide, disparity, valid] = randomCase(rng, {53, 37}, CV_8U, 5, 40);
    // A block of invalid pixels holding garbage: it must not change any valid output.
    valid(cv::Rect(10, 8, 12, 9)).setTo(0);
    disparity(cv::Rect(10, 8, 12, 9)).setTo(kInf);
    for (int r : {1, 2, 4, 7}) EXPECT_LT(worstAgainstTheDefinition(guide, disparity, valid, r, 0.001), 2e-3) << "radius " << r;
}

TEST(GuidedFilter, SixteenBitGuidesAndWindowsLargerThanTheImage) {
    cv::RNG rng(17);
    auto [guide16, disparity, valid] = randomCase(rng, {41, 29}, CV_16U, 1, 90);
    valid(cv::Rect(3, 4, 9, 20)).setTo(0);
    disparity.setTo(kInf, valid == 0);
    for (int r : {1, 3, 15}) EXPECT_LT(worstAgainstTheDefinition(guide16, disparity, valid, r, 0.001), 2e-3) << "16-bit, radius " << r;
    // Images narrower and shorter than a window, down to one pixel; an image without a valid pixel is left as it is.
    for (const cv::Size size : {cv::Size(5, 3), cv::Size(1, 1), cv::Size(2, 17), cv::Size(17, 2)}) {
        auto [g, d, v] = randomCase(rng, size, CV_8U, 1, 30);
        EXPECT_LT(worstAgainstTheDefinition(g, d, v, 4, 0.001), 2e-3) << size;
        v.setTo(0);
        EXPECT_EQ(worstAgainstTheDefinition(g, d, v, 4, 0.001), 0.0) << size;
    }
}

TEST(GuidedFilter, ANonFiniteValueMarkedValidStaysAndSpreadsNowhere) {
    cv::RNG rng(31);
    const auto [guide, disparity, valid] = randomCase(rng, {40, 30}, CV_8U, 1, 30);
    cv::Mat marked = disparity.clone();
    marked.at<float>(10, 12) = std::nanf("");
    marked.at<float>(20, 30) = kInf;
    filter::guidedFilter(guide, marked, valid, 4, 0.001);
    EXPECT_TRUE(std::isnan(marked.at<float>(10, 12)));
    EXPECT_TRUE(std::isinf(marked.at<float>(20, 30)));
    // Every other pixel is what the filter gives with those two pixels invalid.
    cv::Mat without = disparity.clone(), holes = valid.clone();
    holes.at<std::uint8_t>(10, 12) = holes.at<std::uint8_t>(20, 30) = 0;
    filter::guidedFilter(guide, without, holes, 4, 0.001);
    for (int y = 0; y < 30; ++y)
        for (int x = 0; x < 40; ++x)
            if (holes.at<std::uint8_t>(y, x)) {
                ASSERT_EQ(marked.at<float>(y, x), without.at<float>(y, x)) << x << "," << y;
            }
}

TEST(GuidedFilter, EverySimdTargetGivesTheSameBits) {
    // One arithmetic in one order on every target: the outputs are identical, not only close.
    cv::RNG rng(23);
    auto [guide, disparity, valid] = randomCase(rng, {77, 43}, CV_8U, 0.5, 60);
    for (int i = 0; i < 400; ++i) valid.at<std::uint8_t>(rng.uniform(0, 43), rng.uniform(0, 77)) = 0;
    cv::Mat guide16;
    guide.convertTo(guide16, CV_16U, 257.0);
    const auto targets = stereo::local::availableTargets();
    ASSERT_FALSE(targets.empty());
    std::vector<cv::Mat> first;
    for (const auto& target : targets) {
        ASSERT_TRUE(stereo::local::restrictTarget(target)) << target;  // (dispatch is chosen process-wide)
        std::vector<cv::Mat> outputs;
        for (const cv::Mat* g : {&guide, &guide16})
            for (int r : {1, 4, 15}) {
                outputs.push_back(disparity.clone());
                filter::guidedFilter(*g, outputs.back(), valid, r, 0.001);
            }
        if (first.empty()) first = outputs;
        for (std::size_t i = 0; i < outputs.size(); ++i)
            EXPECT_EQ(std::memcmp(outputs[i].data, first[i].data, outputs[i].total() * sizeof(float)), 0) << target << " case " << i;
        RecordProperty("guided_target_" + target, "same bits as " + targets.front());
    }
    ASSERT_TRUE(stereo::local::restrictTarget(""));
}

TEST(GuidedFilter, KeepsAnEdgeOfTheGuideAndSmoothsNoise) {
    // Two plateaus (disparity 10 and 30) along an intensity edge, with noise: the edge must survive.
    cv::Mat guide(40, 60, CV_8U, cv::Scalar(40)), disparity(40, 60, CV_32F), valid(40, 60, CV_8U, cv::Scalar(255));
    guide.colRange(30, 60).setTo(200);
    cv::RNG rng(9);
    rng.fill(disparity, cv::RNG::NORMAL, 0, 1.0);
    disparity.colRange(0, 30) += 10;
    disparity.colRange(30, 60) += 30;
    cv::Mat out = disparity.clone();
    filter::guidedFilter(guide, out, valid, 4, 0.0001);
    cv::Scalar meanL, stdL, meanR, stdR;
    cv::meanStdDev(out(cv::Rect(5, 5, 20, 30)), meanL, stdL);
    cv::meanStdDev(out(cv::Rect(35, 5, 20, 30)), meanR, stdR);
    EXPECT_NEAR(meanL[0], 10, 0.3);
    EXPECT_NEAR(meanR[0], 30, 0.3);
    EXPECT_LT(stdL[0], 0.5);  // noise 1.0 before
    EXPECT_NEAR(out.at<float>(20, 28), 10, 1.5);  // right next to the edge, still its own side
    EXPECT_NEAR(out.at<float>(20, 31), 30, 1.5);
}

TEST(Opening, ADenseSurfaceWithScatteredHolesStaysASpeckAmongHolesGoes) {
    // Left: a surface at disparity 20 with every 7th pixel a hole (what a dense matcher's left-right check leaves).
    // Right: a 4x4 speck at disparity 40 in a region of holes (what a noisy matcher leaves in a plain sky).
    cv::Mat d(40, 60, CV_32F, cv::Scalar(20.f)), valid(40, 60, CV_8U, cv::Scalar(255)), scratch, count;
    for (int i = 0; i < 30 * 40; i += 7) valid.at<std::uint8_t>(i / 30, i % 30) = 0;
    valid.colRange(30, 60).setTo(0);
    valid(cv::Rect(44, 18, 4, 4)).setTo(255);
    d(cv::Rect(44, 18, 4, 4)).setTo(40.f);
    d.setTo(kInf, valid == 0);
    auto keptOnSurface = [&](const cv::Mat& out) {
        int kept = 0, validPixels = 0;
        for (int y = 4; y < 36; ++y)
            for (int x = 4; x < 26; ++x) {
                if (!valid.at<std::uint8_t>(y, x)) continue;
                ++validPixels;
                kept += out.at<float>(y, x) == 20.f;
            }
        return static_cast<double>(kept) / validPixels;
    };
    cv::Mat any = d.clone(), most = d.clone();
    filter::openDisparity(any, valid, 5, filter::KernelShape::Square, 1.0, scratch, count);
    filter::openDisparity(most, valid, 5, filter::KernelShape::Square, 0.8, scratch, count);
    EXPECT_LT(keptOnSurface(any), 0.2);   // every 5x5 element holds a hole: the surface is eaten
    EXPECT_EQ(keptOnSurface(most), 1.0);  // 3-4 holes of 25: the surface stays, at its own disparity
    EXPECT_EQ(most.at<float>(20, 46), 0.f);  // 16 valid pixels of 25: the speck goes
    EXPECT_EQ(any.at<float>(20, 46), 0.f);
    EXPECT_TRUE(std::isinf(most.at<float>(0, 0)));  // holes stay holes
    cv::Mat cross = d.clone();
    filter::openDisparity(cross, valid, 5, filter::KernelShape::Cross, 0.8, scratch, count);
    EXPECT_GT(keptOnSurface(cross), 0.9);
    EXPECT_EQ(cross.at<float>(20, 46), 0.f);
}

TEST(Opening, RemovesSmallBrightBlobsKeepsLargeOnes) {
    cv::Mat d(40, 40, CV_32F, cv::Scalar(5.f)), valid(40, 40, CV_8U, cv::Scalar(255)), scratch;
    d(cv::Rect(5, 5, 3, 3)).setTo(50.f);     // 3x3 outlier blob
    d(cv::Rect(20, 20, 12, 12)).setTo(20.f);  // a real 12x12 object
    valid(cv::Rect(0, 35, 40, 5)).setTo(0);
    d(cv::Rect(0, 35, 40, 5)).setTo(kInf);
    cv::Mat count;
    filter::openDisparity(d, valid, 5, filter::KernelShape::Square, 1.0, scratch, count);  // any hole makes the element far
    EXPECT_FLOAT_EQ(d.at<float>(6, 6), 5.f);    // blob gone
    EXPECT_FLOAT_EQ(d.at<float>(25, 25), 20.f);  // object kept
    EXPECT_FLOAT_EQ(d.at<float>(20, 20), 20.f);  // corners too: opening restores squares exactly
    EXPECT_TRUE(std::isinf(d.at<float>(37, 10)));  // invalid stays invalid
    // Brute force: min over the window, then max over the window.
    cv::Mat e(40, 40, CV_32F), ref(40, 40, CV_32F);
    cv::Mat src(40, 40, CV_32F, cv::Scalar(5.f));
    src(cv::Rect(5, 5, 3, 3)).setTo(50.f);
    src(cv::Rect(20, 20, 12, 12)).setTo(20.f);
    src(cv::Rect(0, 35, 40, 5)).setTo(0.f);
    auto at = [](const cv::Mat& m, int x, int y) { return x < 0 || y < 0 || x >= 40 || y >= 40 ? 0.f : m.at<float>(y, x); };
    for (int y = 0; y < 40; ++y)
        for (int x = 0; x < 40; ++x) {
            float v = 1e9f;
            for (int dy = -2; dy <= 2; ++dy)
                for (int dx = -2; dx <= 2; ++dx) v = std::min(v, at(src, x + dx, y + dy));
            e.at<float>(y, x) = v;
        }
    for (int y = 0; y < 35; ++y)
        for (int x = 0; x < 40; ++x) {
            float v = -1e9f;
            for (int dy = -2; dy <= 2; ++dy)
                for (int dx = -2; dx <= 2; ++dx) v = std::max(v, at(e, x + dx, y + dy));
            EXPECT_FLOAT_EQ(d.at<float>(y, x), v) << x << "," << y;
        }
}

TEST(RangeCulling, RemovesNearOutliersInsideTheConeOnly) {
    // A wall at 10 m (f = 100 px, B = 0.1 m: d = 1 px) with injected near outliers (d = 10 px: 1 m).
    const double f = 100, b = 0.1;
    const cv::Point2d c(49.5, 49.5);
    cv::Mat d(100, 100, CV_32F, cv::Scalar(1.f)), valid(100, 100, CV_8U, cv::Scalar(255));
    d.at<float>(50, 50) = 10.f;  // on the axis: inside both cones
    d.at<float>(5, 5) = 10.f;    // 45 deg off axis: outside them
    filter::CullParams p;
    auto reports = filter::cullWithRangeSensors(d, valid, {{"ultrasonic", 9.5, 0.05}}, p, f, b, c);
    ASSERT_EQ(reports.size(), 1u);
    EXPECT_EQ(reports[0].status, filter::CullStatus::NothingInRange);  // 9.5 m is beyond the ultrasonic's 7 m
    reports = filter::cullWithRangeSensors(d, valid, {{"tof", 9.5, 0.05}}, p, f, b, c);
    EXPECT_EQ(reports[0].status, filter::CullStatus::Applied);
    EXPECT_EQ(reports[0].culled, 1);
    EXPECT_EQ(valid.at<std::uint8_t>(50, 50), 0);
    EXPECT_EQ(valid.at<std::uint8_t>(5, 5), 255);    // outside the cone: kept
    EXPECT_EQ(valid.at<std::uint8_t>(50, 60), 255);  // the wall itself is not nearer than the reading
    EXPECT_EQ(cv::countNonZero(valid), 100 * 100 - 1);
}

TEST(RangeCulling, TestingOnlyTheConesFootprintCullsWhatEveryPixelsTestWould) {
    // Culling visits only the footprint's rectangle (filter::coneFootprint); the definition tests every pixel. Random
    // geometries, including cones that reach past the image's edge and ones that point away.
    cv::RNG rng(11);
    for (int trial = 0; trial < 60; ++trial) {
        const cv::Size size(rng.uniform(40, 160), rng.uniform(30, 120));
        const double f = rng.uniform(30.0, 200.0), b = 0.1;
        const cv::Point2d c(rng.uniform(0.0, static_cast<double>(size.width)), rng.uniform(0.0, static_cast<double>(size.height)));
        filter::CullParams p;
        p.tofConeDeg = rng.uniform(1.0, 120.0);
        p.tofYawDeg = trial % 10 == 9 ? 180.0 : rng.uniform(-60.0, 60.0);
        p.tofPitchDeg = rng.uniform(-45.0, 45.0);
        cv::Mat d(size, CV_32F), valid(size, CV_8U, cv::Scalar(255));
        rng.fill(d, cv::RNG::UNIFORM, 0.5f, 30.f);  // 0.3 to 20 m: about a third nearer than the reading
        valid.row(size.height / 2).setTo(0);
        cv::Mat expectedValid = valid.clone();
        const double yaw = p.tofYawDeg * CV_PI / 180, pitch = p.tofPitchDeg * CV_PI / 180;
        const cv::Vec3d axis(std::sin(yaw) * std::cos(pitch), -std::sin(pitch), std::cos(yaw) * std::cos(pitch));
        const double cosHalf = std::cos(p.tofConeDeg * CV_PI / 360), reading = 3.0, limit = reading - p.toleranceM;
        int expectedCulled = 0;
        for (int y = 0; y < size.height; ++y)
            for (int x = 0; x < size.width; ++x) {
                const float v = d.at<float>(y, x);
                if (!expectedValid.at<std::uint8_t>(y, x) || !(v > 0)) continue;
                const cv::Vec3d ray((x - c.x) / f, (y - c.y) / f, 1.0);
                const double len = cv::norm(ray);
                if (ray.dot(axis) < cosHalf * len || len * f * b / v >= limit) continue;
                expectedValid.at<std::uint8_t>(y, x) = 0;
                ++expectedCulled;
            }
        const auto reports = filter::cullWithRangeSensors(d, valid, {{"tof", reading, 0.0}}, p, f, b, c);
        ASSERT_EQ(reports.size(), 1u);
        EXPECT_EQ(reports[0].culled, expectedCulled) << "trial " << trial;
        EXPECT_EQ(cv::countNonZero(valid != expectedValid), 0) << "trial " << trial;
    }
}

TEST(RangeCulling, NeverCullsATrueObstacleOrOnBadReadings) {
    const double f = 100, b = 0.1;
    cv::Mat d(60, 60, CV_32F, cv::Scalar(5.f)), valid(60, 60, CV_8U, cv::Scalar(255));  // everything at 2 m
    filter::CullParams p;
    // The sensor sees the same obstacle at 2.0 m: within tolerance, nothing is culled.
    auto r = filter::cullWithRangeSensors(d, valid, {{"ultrasonic", 2.0, 0.0}}, p, f, b, {29.5, 29.5});
    EXPECT_EQ(r[0].culled, 0);
    const std::vector<filter::RangeReading> bad = {{"ultrasonic", 0.0, 0.0}, {"ultrasonic", std::nan(""), 0.0},
                                                   {"tof", 1e6, 0.0},        {"tof", 1.0, 5.0},
                                                   {"tof", 1.0, -1.0},       {"sonar", 1.0, 0.0}};
    r = filter::cullWithRangeSensors(d, valid, bad, p, f, b, {29.5, 29.5});
    ASSERT_EQ(r.size(), bad.size());
    using filter::CullStatus;
    const CullStatus expected[] = {CullStatus::RejectedNotPositive, CullStatus::RejectedNotPositive, CullStatus::NothingInRange,
                                   CullStatus::Stale,               CullStatus::RejectedFromTheFuture, CullStatus::RejectedUnknownSensor};
    for (std::size_t i = 0; i < bad.size(); ++i) {
        EXPECT_EQ(r[i].status, expected[i]) << i;
        EXPECT_EQ(filter::isRejected(r[i].status), i != 2 && i != 3) << i;
    }
    // The words obstacles.jsonl writes are those it always wrote.
    EXPECT_STREQ(name(CullStatus::RejectedUnknownSensor), "rejected: unknown sensor");
    EXPECT_STREQ(name(CullStatus::NothingInRange), "nothing in range");
    EXPECT_EQ(filter::rangeSensorOf("tof"), filter::RangeSensor::Tof);
    EXPECT_EQ(filter::rangeSensorOf("sonar"), std::nullopt);
    EXPECT_EQ(cv::countNonZero(valid), 60 * 60);
}

TEST(ModeSelector, SwitchesWithHysteresisAndNearReadings) {
    filter::ModeParams p;
    p.switchSpeedMps = 3.0;
    p.hysteresisMps = 0.5;
    p.nearRangeM = 2.0;
    filter::ModeSelector m;
    using M = filter::ModeSelector::Mode;
    EXPECT_EQ(m.update(p, 3.2, NAN), M::Slow);  // inside the band: stays
    EXPECT_EQ(m.update(p, 3.6, NAN), M::Fast);
    EXPECT_EQ(m.update(p, 2.8, NAN), M::Fast);  // inside the band: stays fast, no flapping
    EXPECT_EQ(m.update(p, 2.4, NAN), M::Slow);
    EXPECT_EQ(m.update(p, 5.0, NAN), M::Fast);
    EXPECT_EQ(m.update(p, 5.0, 1.5), M::Slow);  // something near: accurate mode
    EXPECT_EQ(m.update(p, NAN, NAN), M::Slow);  // unknown speed keeps the mode
}

TEST(SensorTracks, ReadsClipTracksAndReportsBadLines) {
    const std::string dir = test::scratchDir();
    std::ofstream(dir + "/telemetry.csv") << "time_s,speed_mps\n0.0,1.0\n0.5,2.0\n";
    std::ofstream(dir + "/range.csv") << "time_s,sensor_id,distance_m\n0.0,ultrasonic,5.0\n0.1,tof,4.0\n0.2,ultrasonic,4.5\n";
    auto t = capture::SensorTracks::fromClip(dir);
    ASSERT_TRUE(t.isOk()) << t.error();
    EXPECT_FALSE(t->speedAt(-0.1).has_value());
    EXPECT_DOUBLE_EQ(t->speedAt(0.4)->value, 1.0);
    EXPECT_DOUBLE_EQ(t->speedAt(0.5)->value, 2.0);
    const auto r = t->rangeAt(0.25);
    ASSERT_EQ(r.size(), 2u);
    EXPECT_EQ(r[0].first, "ultrasonic");
    EXPECT_DOUBLE_EQ(r[0].second.value, 4.5);
    std::ofstream(dir + "/bad.csv") << "time_s,speed_mps\n0.0,1.0\n0.1,fast\n";
    auto bad = capture::SensorTracks::load(dir + "/bad.csv", "");
    ASSERT_FALSE(bad.isOk());
    EXPECT_NE(bad.error().find("bad.csv:3: 'fast' is not a number"), std::string::npos) << bad.error();
    std::ofstream(dir + "/back.csv") << "time_s,speed_mps\n1.0,1.0\n0.5,1.0\n";
    EXPECT_NE(capture::SensorTracks::load(dir + "/back.csv", "").error().find("time goes backwards"), std::string::npos);
    std::ofstream(dir + "/hdr.csv") << "t,v\n";
    EXPECT_NE(capture::SensorTracks::load(dir + "/hdr.csv", "").error().find("expected the header"), std::string::npos);
}
