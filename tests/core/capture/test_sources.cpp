#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <sys/stat.h>

#include "base/image_header.hpp"
#include "capture/image_sources.hpp"
#include "capture/source_uri.hpp"
#include "capture/stereo_source.hpp"
#include "support/test_support.hpp"

using namespace parallax;
using namespace parallax::capture;
namespace fs = std::filesystem;

namespace {

cv::Mat noise(cv::Size size, int seed, int type = CV_8UC1) {
    cv::Mat m(size, type);
    cv::RNG rng(static_cast<std::uint64_t>(seed));
    rng.fill(m, cv::RNG::UNIFORM, 0, type == CV_16UC1 ? 1024 : 256);
    return m;
}

bool identical(const cv::Mat& a, const cv::Mat& b) {
    return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

/// Writes left/right folders of `count` noise images named img1.png, img2.png, ... img10.png.
void writeSequence(const std::string& dir, int count, cv::Size size = {64, 48}) {
    fs::create_directories(dir + "/L");
    fs::create_directories(dir + "/R");
    for (int i = 1; i <= count; ++i) {
        cv::imwrite(dir + "/L/img" + std::to_string(i) + ".png", noise(size, i));
        cv::imwrite(dir + "/R/img" + std::to_string(i) + ".png", noise(size, 100 + i));
    }
}

std::unique_ptr<StereoSource> open(const std::string& uri) {
    auto s = openSource(uri);
    EXPECT_TRUE(s.isOk()) << uri << ": " << (s.isOk() ? "" : s.error());
    return s.isOk() ? std::move(*s) : nullptr;
}

std::string errorOf(const std::string& uri) {
    auto s = openSource(uri);
    EXPECT_FALSE(s.isOk()) << uri << " opened but should not";
    return s.isOk() ? std::string() : s.error();
}

}  // namespace

TEST(SourceUri, RepeatedOrEmptyOptionsAreErrors) {
    const auto twice = parseSourceUri("seq:a,b?fps=5&fps=10");
    ASSERT_FALSE(twice.isOk());
    EXPECT_NE(twice.error().find("option 'fps' is given twice"), std::string::npos) << twice.error();
    const auto empty = parseSourceUri("seq:a,b?fps=");
    ASSERT_FALSE(empty.isOk());
    EXPECT_NE(empty.error().find("option 'fps' has no value"), std::string::npos) << empty.error();
    EXPECT_TRUE(parseSourceUri("seq:a,b?fps=5&calibration=c.yaml").isOk());
}

TEST(SourceUri, RelativePathsAreTakenFromAFolder) {
    using capture::withPathsFrom;
    EXPECT_EQ(withPathsFrom("seq:l,r?fps=5&calibration=cam.yaml", "/clips"), "seq:/clips/l,/clips/r?calibration=/clips/cam.yaml&fps=5");
    EXPECT_EQ(withPathsFrom("pair:a/left.png,../right.png", "/clips/x"), "pair:/clips/x/a/left.png,/clips/right.png");
    EXPECT_EQ(withPathsFrom("sample:flights/a", "/m"), "sample:/m/flights/a");
    EXPECT_EQ(withPathsFrom("sample:", "/m"), "sample:");  // the bundled clip
    EXPECT_EQ(withPathsFrom("seq:/abs/l,/abs/r?timestamps=t.csv", "/m"), "seq:/abs/l,/abs/r?timestamps=/m/t.csv");
    EXPECT_EQ(withPathsFrom("v4l2:/dev/video0?layout=sbs&calibration=c.yaml", "/m"), "v4l2:/dev/video0?calibration=/m/c.yaml&layout=sbs");
    EXPECT_EQ(withPathsFrom("gst:videotestsrc ! appsink", "/m"), "gst:videotestsrc ! appsink");
    EXPECT_EQ(withPathsFrom("seq:l,r?self_mask=masks/mav.yaml", "/m"), "seq:/m/l,/m/r?self_mask=/m/masks/mav.yaml");
}

TEST(SourceUri, AnOptionIsSetOrReplaced) {
    using capture::withOption;
    EXPECT_EQ(withOption("sample:/c", "self_mask", "/m.yaml"), "sample:/c?self_mask=/m.yaml");
    EXPECT_EQ(withOption("seq:l,r?fps=5&self_mask=old.yaml", "self_mask", "new.yaml"), "seq:l,r?fps=5&self_mask=new.yaml");
    EXPECT_EQ(withOption("seq:l/*.png,r/img_?.png", "calibration", "c.yaml"), "seq:l/*.png,r/img_?.png?calibration=c.yaml");
    EXPECT_EQ(withOption("no scheme", "calibration", "c.yaml"), "no scheme");  // unparsable: unchanged
}

TEST(SourceUri, ParsesSchemeBodyAndOptions) {
    auto u = parseSourceUri("v4l2:/dev/video2?layout=y16&width=752");
    ASSERT_TRUE(u.isOk());
    EXPECT_EQ(u->scheme, "v4l2");
    EXPECT_EQ(u->body, "/dev/video2");
    EXPECT_EQ(u->option("layout"), "y16");
    EXPECT_EQ(u->option("width"), "752");
    auto g = parseSourceUri("gst:videotestsrc ! video/x-raw,width=640 ! appsink");
    ASSERT_TRUE(g.isOk());
    EXPECT_EQ(g->body, "videotestsrc ! video/x-raw,width=640 ! appsink");
    EXPECT_FALSE(parseSourceUri("no-scheme-here").isOk());
    EXPECT_NE(errorOf("bogus:thing").find("unknown source scheme 'bogus'"), std::string::npos);
    EXPECT_NE(errorOf("pair:a.png,b.png?colour=1").find("unknown option 'colour'"), std::string::npos);
}

TEST(ImageSources, PairReadsOneFrameThenEnds) {
    const std::string dir = test::scratchDir();
    const cv::Mat l = noise({33, 17}, 1), r = noise({33, 17}, 2);
    cv::imwrite(dir + "/l.png", l);
    cv::imwrite(dir + "/r.png", r);
    auto s = open("pair:" + dir + "/l.png," + dir + "/r.png");
    ASSERT_TRUE(s);
    EXPECT_EQ(s->info().frameCount, 1);
    EXPECT_EQ(s->info().size, cv::Size(33, 17));
    auto f = s->read();
    ASSERT_TRUE(f.isOk() && f->has_value());
    EXPECT_TRUE(identical((*f)->left, l));
    EXPECT_TRUE(identical((*f)->right, r));
    auto end = s->read();
    ASSERT_TRUE(end.isOk());
    EXPECT_FALSE(end->has_value());
}

TEST(ImageSources, SixteenBitImagesStaySixteenBit) {
    const std::string dir = test::scratchDir();
    const cv::Mat l = noise({20, 10}, 3, CV_16UC1), r = noise({20, 10}, 4, CV_16UC1);
    cv::imwrite(dir + "/l.png", l);
    cv::imwrite(dir + "/r.png", r);
    auto s = open("pair:" + dir + "/l.png," + dir + "/r.png");
    ASSERT_TRUE(s);
    auto f = s->read();
    ASSERT_TRUE(f.isOk() && f->has_value());
    EXPECT_TRUE(identical((*f)->left, l));
}

TEST(ImageSources, SequenceFoldersSortNaturallyAndSeek) {
    const std::string dir = test::scratchDir();
    writeSequence(dir, 12);
    auto s = open("seq:" + dir + "/L," + dir + "/R?fps=20");
    ASSERT_TRUE(s);
    EXPECT_EQ(s->info().frameCount, 12);
    EXPECT_TRUE(s->info().seekable);
    for (int i = 1; i <= 12; ++i) {
        auto f = s->read();
        ASSERT_TRUE(f.isOk() && f->has_value());
        EXPECT_EQ((*f)->index, i - 1);
        EXPECT_DOUBLE_EQ((*f)->timestampS, (i - 1) / 20.0);
        EXPECT_TRUE(identical((*f)->left, noise({64, 48}, i))) << "frame " << i << " out of natural order";
    }
    EXPECT_FALSE(s->read()->has_value());
    ASSERT_TRUE(s->seek(9).isOk());
    auto f = s->read();
    EXPECT_TRUE(identical((*f)->right, noise({64, 48}, 110)));
    EXPECT_FALSE(s->seek(12).isOk());
}

TEST(ImageSources, EurocDataCsvGivesEachImageItsTime) {
    // EuRoC's camN/data.csv lists the whole recording in ns; the images given are a stretch of it (img2..img3 here).
    const std::string dir = test::scratchDir();
    writeSequence(dir, 3);
    fs::remove(dir + "/L/img1.png");
    fs::remove(dir + "/R/img1.png");
    std::ofstream(dir + "/data.csv") << "#timestamp [ns],filename\r\n1000000000,img1.png\r\n1050000000,img2.png\r\n"
                                        "1100000000,img3.png\r\n1150000000,img4.png\r\n";
    auto s = open("seq:" + dir + "/L," + dir + "/R?timestamps=" + dir + "/data.csv");
    ASSERT_TRUE(s);
    EXPECT_NEAR(s->info().fps, 20.0, 1e-9);  // the rate the times give, not ?fps='s default 10 (info said 10)
    for (const double expected : {0.05, 0.1}) {
        auto f = s->read();
        ASSERT_TRUE(f.isOk() && f->has_value());
        EXPECT_NEAR((*f)->timestampS, expected, 1e-12);  // from the file's first row, at EuRoC's 20 Hz
    }
    std::ofstream(dir + "/short.csv") << "#timestamp [ns],filename\n1050000000,img2.png\n";
    auto missing = openSource("seq:" + dir + "/L," + dir + "/R?timestamps=" + dir + "/short.csv");
    ASSERT_FALSE(missing.isOk());
    EXPECT_NE(missing.error().find("short.csv: no row for img3.png"), std::string::npos) << missing.error();
    std::ofstream(dir + "/bad.csv") << "#timestamp [ns],filename\n1050000000,img2.png\nsoon,img3.png\n";
    auto bad = openSource("seq:" + dir + "/L," + dir + "/R?timestamps=" + dir + "/bad.csv");
    ASSERT_FALSE(bad.isOk());
    EXPECT_NE(bad.error().find("bad.csv:3: expected 'timestamp [ns],filename' (EuRoC)"), std::string::npos) << bad.error();
    std::ofstream(dir + "/twice.csv") << "#timestamp [ns],filename\n1050000000,img2.png\n1100000000, img3.png\n1150000000,img2.png\n";
    auto twice = openSource("seq:" + dir + "/L," + dir + "/R?timestamps=" + dir + "/twice.csv");
    ASSERT_FALSE(twice.isOk());
    EXPECT_NE(twice.error().find("twice.csv:4: img2.png again (first on line 2)"), std::string::npos) << twice.error();
}

TEST(ImageSources, SequenceGlobs) {
    const std::string dir = test::scratchDir();
    writeSequence(dir, 3);
    cv::imwrite(dir + "/L/other.png", noise({64, 48}, 9));
    auto s = open("seq:" + dir + "/L/img*.png," + dir + "/R/img*.png");
    ASSERT_TRUE(s);
    EXPECT_EQ(s->info().frameCount, 3);
}

TEST(ImageSources, ClearErrorsNameTheFile) {
    const std::string dir = test::scratchDir();
    writeSequence(dir, 3);
    fs::create_directories(dir + "/empty");
    EXPECT_NE(errorOf("seq:" + dir + "/empty," + dir + "/R").find(dir + "/empty: folder holds no images"), std::string::npos);
    EXPECT_NE(errorOf("seq:" + dir + "/nope," + dir + "/R").find("no such folder"), std::string::npos);
    EXPECT_NE(errorOf("pair:" + dir + "/missing.png," + dir + "/R/img1.png").find(dir + "/missing.png: no such file"), std::string::npos);
    EXPECT_NE(errorOf("pair:" + dir + "/L/img1.png").find("expected pair:LEFT,RIGHT"), std::string::npos);

    cv::imwrite(dir + "/R/img4.png", noise({64, 48}, 4));
    EXPECT_NE(errorOf("seq:" + dir + "/L," + dir + "/R").find("3 left images but 4 right images"), std::string::npos);

    // A right image of another size, and a truncated file, fail at read time with the file named.
    fs::remove(dir + "/R/img4.png");
    cv::imwrite(dir + "/R/img2.png", noise({50, 48}, 2));
    {
        std::ifstream in(dir + "/L/img3.png", std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(in)), {});
        std::ofstream(dir + "/L/img3.png", std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 3);
    }
    auto s = open("seq:" + dir + "/L," + dir + "/R");
    ASSERT_TRUE(s);
    ASSERT_TRUE(s->read().isOk());
    auto sizeError = s->read();
    ASSERT_FALSE(sizeError.isOk());
    EXPECT_NE(sizeError.error().find("img2.png: size 50x48 differs from left image"), std::string::npos) << sizeError.error();
    auto truncated = s->read();
    ASSERT_FALSE(truncated.isOk());
    EXPECT_NE(truncated.error().find("img3.png"), std::string::npos) << truncated.error();

    // The first pair's sizes are compared at open: `info` and the GUI's Open dialog refuse it before any frame.
    cv::imwrite(dir + "/R/img1.png", noise({50, 48}, 1));
    EXPECT_NE(errorOf("seq:" + dir + "/L," + dir + "/R").find("img1.png: size 50x48 differs from left image"), std::string::npos);
    EXPECT_NE(errorOf("pair:" + dir + "/L/img1.png," + dir + "/R/img1.png").find("size 50x48 differs from left image"),
              std::string::npos);
}

namespace {
bool writeVideo(const std::string& path, const std::vector<cv::Mat>& frames) {
    cv::VideoWriter w(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('F', 'F', 'V', '1'), 15.0, frames[0].size(), true);
    if (!w.isOpened()) return false;
    for (const auto& f : frames) w.write(f);
    return true;
}
std::vector<cv::Mat> colourNoise(int n, cv::Size size, int seed) {
    std::vector<cv::Mat> v;
    for (int i = 0; i < n; ++i) v.push_back(noise(size, seed + i, CV_8UC3));
    return v;
}
}  // namespace

TEST(VideoSources, SideBySideAndTopBottomAreLosslessAndSeekable) {
    const std::string dir = test::scratchDir();
    const auto left = colourNoise(6, {40, 30}, 10), right = colourNoise(6, {40, 30}, 50);
    std::vector<cv::Mat> sbs, tb;
    for (int i = 0; i < 6; ++i) {
        cv::Mat h, v;
        cv::hconcat(left[i], right[i], h);
        cv::vconcat(left[i], right[i], v);
        sbs.push_back(h);
        tb.push_back(v);
    }
    ASSERT_TRUE(writeVideo(dir + "/sbs.mkv", sbs));
    ASSERT_TRUE(writeVideo(dir + "/tb.mkv", tb));
    for (const std::string& uri : {"video:" + dir + "/sbs.mkv?layout=sbs", "video:" + dir + "/tb.mkv?layout=tb"}) {
        auto s = open(uri);
        ASSERT_TRUE(s);
        EXPECT_EQ(s->info().size, cv::Size(40, 30)) << uri;
        EXPECT_EQ(s->info().frameCount, 6) << uri;
        EXPECT_NEAR(s->info().fps, 15.0, 1e-6);
        for (int i = 0; i < 6; ++i) {
            auto f = s->read();
            ASSERT_TRUE(f.isOk() && f->has_value()) << uri << " frame " << i;
            EXPECT_TRUE(identical((*f)->left, left[i])) << uri << " frame " << i;
            EXPECT_TRUE(identical((*f)->right, right[i])) << uri << " frame " << i;
        }
        EXPECT_FALSE(s->read()->has_value());
        ASSERT_TRUE(s->seek(2).isOk());
        auto f = s->read();
        ASSERT_TRUE(f.isOk() && f->has_value());
        EXPECT_TRUE(identical((*f)->left, left[2])) << uri << " after seek";
    }
}

TEST(VideoSources, TwoFilesInLockStep) {
    const std::string dir = test::scratchDir();
    const auto left = colourNoise(4, {32, 24}, 1), right = colourNoise(4, {32, 24}, 9);
    ASSERT_TRUE(writeVideo(dir + "/l.mkv", left));
    ASSERT_TRUE(writeVideo(dir + "/r.mkv", right));
    auto s = open("video:" + dir + "/l.mkv," + dir + "/r.mkv");
    ASSERT_TRUE(s);
    for (int i = 0; i < 4; ++i) {
        auto f = s->read();
        ASSERT_TRUE(f.isOk() && f->has_value());
        EXPECT_TRUE(identical((*f)->right, right[i]));
    }
    ASSERT_TRUE(writeVideo(dir + "/small.mkv", colourNoise(2, {16, 24}, 3)));
    EXPECT_NE(errorOf("video:" + dir + "/l.mkv," + dir + "/small.mkv").find("differs from"), std::string::npos);
}

TEST(VideoSources, BadFilesGiveClearErrors) {
    const std::string dir = test::scratchDir();
    EXPECT_NE(errorOf("video:" + dir + "/none.mkv").find("no such video file"), std::string::npos);
    std::ofstream(dir + "/junk.mkv") << "this is not a video";
    EXPECT_NE(errorOf("video:" + dir + "/junk.mkv").find("cannot open video"), std::string::npos);
    EXPECT_NE(errorOf("video:" + dir + "/junk.mkv?layout=diagonal").find("layout 'diagonal'"), std::string::npos);
}

TEST(GStreamerSource, VideoTestSrcDeliversSplitFrames) {
    auto s = openSource("gst:videotestsrc num-buffers=3 ! video/x-raw,width=320,height=120,format=BGR");
    if (!s.isOk() && s.error().find("no element \"videotestsrc\"") != std::string::npos)
        GTEST_SKIP() << "GStreamer videotestsrc unavailable (install gstreamer1.0-plugins-base): " << s.error();
    ASSERT_TRUE(s.isOk()) << s.error();
    EXPECT_TRUE((*s)->info().live);
    int frames = 0;
    while (true) {
        auto f = (*s)->read();
        if (!f.isOk()) {
            EXPECT_NE(f.error().find("stream ended"), std::string::npos) << f.error();
            break;
        }
        ASSERT_TRUE(f->has_value());
        EXPECT_EQ((*f)->left.size(), cv::Size(160, 120));
        EXPECT_EQ((*f)->right.size(), cv::Size(160, 120));
        ++frames;
    }
    EXPECT_EQ(frames, 3);
    EXPECT_NE(errorOf("gst:nosuchelement ! appsink").find("no element \"nosuchelement\""), std::string::npos);
}

// Issue 15, item 3: `gst:` with an unknown first element hung inside the capture's open forever (OpenCV kept the
// partial "videoconvert ! appsink"); GStreamer's parser now refuses it at once.
TEST(GStreamerSource, UnknownElementsAreRefusedAtOnce) {
    for (const char* uri : {"gst:nosuchelement", "gst:udpsrc port=5999 ! nosuch", "gst:videotestsrc ! nosuch ! appsink"}) {
        const auto t0 = std::chrono::steady_clock::now();
        const std::string e = errorOf(uri);
        EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0) << uri;
        EXPECT_NE(e.find("no element"), std::string::npos) << uri << ": " << e;
    }
}

// A pipeline that parses but never delivers a frame (a TCP server nobody connects to, on loopback) gives up at
// its deadline, and at once when the process is cancelled (SIGINT/SIGTERM).
TEST(GStreamerSource, APipelineThatNeverStartsGivesUpAtItsDeadline) {
    const std::string uri = "gst:tcpserversrc host=127.0.0.1 port=0 ! rawvideoparse width=64 height=32 format=gray8 ! appsink?timeout_s=0.5";
    if (errorOf("gst:tcpserversrc host=127.0.0.1 port=0 ! fakesink").find("no element") != std::string::npos)
        GTEST_SKIP() << "GStreamer's tcp or rawparse plugin is not installed";
    const auto t0 = std::chrono::steady_clock::now();
    const std::string e = errorOf(uri);
    const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_NE(e.find("did not start: no answer within 0.5 s"), std::string::npos) << e;
    EXPECT_LT(took, 2.0);
    EXPECT_NE(errorOf("gst:videotestsrc?timeout_s=abc").find("option timeout_s='abc' is not a number"), std::string::npos);
    for (const char* fps : {"10abc", "inf", "1e999", "0", "-1"})
        EXPECT_NE(errorOf("seq:a,b?fps=" + std::string(fps)).find("option fps='" + std::string(fps) + "' is not a number"), std::string::npos) << fps;
}

TEST(Sources, CalibrationOptionMustExist) {
    const std::string dir = test::scratchDir();
    writeSequence(dir, 1);
    EXPECT_NE(errorOf("seq:" + dir + "/L," + dir + "/R?calibration=" + dir + "/none.yaml").find("does not exist"), std::string::npos);
}

// Issue 15, item 11: an image far beyond the size cap was decoded fully before it was refused (or the allocation
// aborted the process). The header is read first; a pipe, which would block the read, is refused too.
TEST(ImageSources, HugeImagesAreRefusedFromTheirHeaderAndPipesAreNotRead) {
    const std::string dir = test::scratchDir();
    cv::imwrite(dir + "/small.png", noise({8, 8}, 1));
    std::string png;
    {
        std::ifstream in(dir + "/small.png", std::ios::binary);
        png.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    ASSERT_GT(png.size(), 24u);
    for (int i = 0; i < 4; ++i) png[16 + i] = png[20 + i] = static_cast<char>(i == 1 ? 0x01 : i == 2 ? 0x86 : i == 3 ? 0xA0 : 0);  // 100000
    std::ofstream(dir + "/huge.png", std::ios::binary) << png;
    const auto header = imageHeaderSize(dir + "/huge.png");
    ASSERT_TRUE(header.has_value());
    EXPECT_EQ(*header, cv::Size(100000, 100000));
    const auto t0 = std::chrono::steady_clock::now();
    const std::string e = errorOf("pair:" + dir + "/huge.png," + dir + "/huge.png");
    EXPECT_NE(e.find("image 100000x100000 is beyond any stereo camera"), std::string::npos) << e;
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
    // Headers of the other formats read without decoding.
    cv::imwrite(dir + "/a.jpg", noise({40, 30}, 2));
    cv::imwrite(dir + "/a.pgm", noise({41, 31}, 3));
    cv::imwrite(dir + "/a.bmp", noise({42, 32}, 4));
    EXPECT_EQ(imageHeaderSize(dir + "/a.jpg"), std::optional<cv::Size>(cv::Size(40, 30)));
    EXPECT_EQ(imageHeaderSize(dir + "/a.pgm"), std::optional<cv::Size>(cv::Size(41, 31)));
    EXPECT_EQ(imageHeaderSize(dir + "/a.bmp"), std::optional<cv::Size>(cv::Size(42, 32)));
    ASSERT_EQ(::mkfifo((dir + "/pipe.png").c_str(), 0600), 0);
    EXPECT_NE(errorOf("pair:" + dir + "/pipe.png," + dir + "/pipe.png").find("not a regular file"), std::string::npos);
}

// Each abandoned open leaves a worker inside GStreamer until the stream answers; a flight reopening a dead stream
// every few seconds would pile them up. After four, opening is refused at once until they come back. (Last in
// this file: the workers stay stuck for the rest of the process.)
TEST(GStreamerSource, StuckWorkersAreCappedNotPiledUp) {
    if (errorOf("gst:tcpserversrc host=127.0.0.1 port=0 ! fakesink").find("no element") != std::string::npos)
        GTEST_SKIP() << "GStreamer's tcp plugin is not installed";
    const std::string uri = "gst:tcpserversrc host=127.0.0.1 port=0 ! rawvideoparse width=64 height=32 format=gray8 ! appsink?timeout_s=0.2";
    std::string e;
    for (int i = 0; i < 6 && e.find("still stuck") == std::string::npos; ++i) e = errorOf(uri);
    EXPECT_NE(e.find("earlier GStreamer calls are still stuck"), std::string::npos) << e;
}
