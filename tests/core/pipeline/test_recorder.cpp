// ClipRecorder: what a recording holds, that it is lossless, and that it opens again as a clip.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "capture/sensor_tracks.hpp"
#include "pipeline/clip_recorder.hpp"
#include "pipeline/sources.hpp"
#include "support/test_support.hpp"

using namespace parallax;

namespace {

StereoFrame frameAt(std::int64_t index, double t, int depth) {
    cv::Mat l(48, 64, depth == 16 ? CV_16UC1 : CV_8UC3), r(48, 64, depth == 16 ? CV_16UC1 : CV_8UC3);
    cv::RNG rng(static_cast<std::uint64_t>(index) + 1);
    rng.fill(l, cv::RNG::UNIFORM, 0, depth == 16 ? 65535 : 255);
    rng.fill(r, cv::RNG::UNIFORM, 0, depth == 16 ? 65535 : 255);
    return {l, r, t, index};
}

std::vector<std::string> lines(const std::string& path) {
    std::ifstream in(path);
    std::vector<std::string> out;
    for (std::string l; std::getline(in, l);) out.push_back(l);
    return out;
}

}  // namespace

TEST(ClipRecorder, WritesALosslessClipThatOpensAgainWithItsTimesAndInputs) {
    const std::string dir = test::scratchDir() + "/rec";
    pipeline::RecordingSetup setup{"test:", {}, calib::rectifiedCalibration({64, 48}, 60, 0.1, 31.5, 23.5)};
    auto rec = pipeline::ClipRecorder::start(dir, setup);
    ASSERT_TRUE(rec.isOk()) << rec.error();
    std::vector<StereoFrame> frames;
    // 16-bit grey views (a Y16 camera): the recording must keep all 16 bits. A clip that loops goes back in time.
    for (const double t : {10.0, 10.05, 10.1, 10.0, 10.05}) frames.push_back(frameAt(static_cast<std::int64_t>(frames.size()), t, 16));
    for (const auto& f : frames) {
        pipeline::SensorInputs in;
        in.hasSpeed = true;
        in.speedMps = 3.5;
        in.ranges.push_back({"tof", 4.25, 0.02});
        (*rec)->add(f, in);
    }
    ASSERT_TRUE((*rec)->finish().isOk());
    EXPECT_EQ((*rec)->framesWritten(), 5);
    const cv::Mat back = cv::imread(dir + "/left/000004.png", cv::IMREAD_UNCHANGED);
    ASSERT_EQ(back.type(), CV_16UC1);
    EXPECT_EQ(cv::norm(back, frames[4].left, cv::NORM_INF), 0.0);

    // Times start at 0 and keep running through the loop (one mean interval after the jump back).
    const auto rows = lines(dir + "/frames.csv");
    ASSERT_EQ(rows.size(), 6u);
    EXPECT_EQ(rows[1], "0,0,0");
    EXPECT_EQ(rows[3].substr(0, 6), "2,0.1,");
    double previous = -1;
    for (std::size_t i = 1; i < rows.size(); ++i) {
        const double t = std::stod(rows[i].substr(rows[i].find(',') + 1));
        EXPECT_GT(t, previous) << rows[i];
        previous = t;
    }
    EXPECT_NEAR(previous, 0.2, 1e-6);

    auto tracks = capture::SensorTracks::fromClip(dir);
    ASSERT_TRUE(tracks.isOk()) << tracks.error();
    ASSERT_TRUE(tracks->speedAt(0.1).has_value());
    EXPECT_DOUBLE_EQ(tracks->speedAt(0.1)->value, 3.5);
    const auto ranges = tracks->rangeAt(0.1);
    ASSERT_EQ(ranges.size(), 1u);
    EXPECT_EQ(ranges[0].first, "tof");
    EXPECT_DOUBLE_EQ(ranges[0].second.value, 4.25);

    auto opened = pipeline::openAnySource("sample:" + dir);
    ASSERT_TRUE(opened.isOk()) << opened.error();
    EXPECT_EQ(opened->source->info().frameCount, 5);
    auto third = opened->source->read();
    ASSERT_TRUE(third.isOk() && third->has_value());
    EXPECT_DOUBLE_EQ((*third)->timestampS, 0.0);
    EXPECT_EQ(opened->calibration.imageSize, cv::Size(64, 48));

    // A folder that already holds a clip is refused.
    auto again = pipeline::ClipRecorder::start(dir, setup);
    ASSERT_FALSE(again.isOk());
    EXPECT_NE(again.error().find("already holds a clip"), std::string::npos);
}

TEST(ClipRecorder, ABrokenTimestampFileIsReportedWithItsLine) {
    const std::string dir = test::scratchDir() + "/rec_bad";
    {
        auto rec = pipeline::ClipRecorder::start(dir, {"test:", {}, calib::rectifiedCalibration({64, 48}, 60, 0.1, 31.5, 23.5)});
        ASSERT_TRUE(rec.isOk());
        for (int i = 0; i < 3; ++i) (*rec)->add(frameAt(i, i * 0.1, 8), {});
    }
    std::ofstream(dir + "/frames.csv") << "frame,time_s,source_frame\n0,0,0\n1,oops,1\n2,0.2,2\n";
    auto opened = pipeline::openAnySource("sample:" + dir);
    ASSERT_FALSE(opened.isOk());
    EXPECT_NE(opened.error().find("frames.csv:3"), std::string::npos) << opened.error();
}
