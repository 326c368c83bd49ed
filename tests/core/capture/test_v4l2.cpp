#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "capture/stereo_source.hpp"
#include "capture/v4l2/decode.hpp"
#include "capture/v4l2/device.hpp"

using namespace parallax;
using namespace parallax::capture::v4l2;

namespace {

cv::Mat ramp(int w, int h, int offset, int type = CV_8U) {
    cv::Mat m(h, w, type);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const int v = (x * 7 + y * 13 + offset) % (type == CV_8U ? 256 : 4096);
            if (type == CV_8U) m.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(v);
            else m.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(v);
        }
    return m;
}

bool same(const cv::Mat& a, const cv::Mat& b) { return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0; }

}  // namespace

TEST(V4l2Decode, TaraY16InterleavedSplitsLowByteLeft) {
    const int w = 7, h = 3, stride = 2 * w + 4;  // odd width and row padding
    const cv::Mat l = ramp(w, h, 0), r = ramp(w, h, 99);
    std::vector<std::uint8_t> buf(static_cast<std::size_t>(stride * h), 0xEE);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            buf[static_cast<std::size_t>(y * stride + 2 * x)] = l.at<std::uint8_t>(y, x);
            buf[static_cast<std::size_t>(y * stride + 2 * x + 1)] = r.at<std::uint8_t>(y, x);
        }
    cv::Mat left, right;
    ASSERT_TRUE(decodeFrame(buf.data(), buf.size(), {kY16, w, h, stride}, StereoLayout::Interleaved, false, left, right).isOk());
    EXPECT_TRUE(same(left, l));
    EXPECT_TRUE(same(right, r));
    ASSERT_TRUE(decodeFrame(buf.data(), buf.size(), {kY16, w, h, stride}, StereoLayout::Interleaved, true, left, right).isOk());
    EXPECT_TRUE(same(left, r)) << "swap=1 must exchange the views";
    ASSERT_TRUE(decodeFrame(buf.data(), buf.size(), {kY8I, w, h, stride}, StereoLayout::Interleaved, false, left, right).isOk());
    EXPECT_TRUE(same(left, l));
}

TEST(V4l2Decode, Y12IAndY16IGiveSixteenBitViews) {
    const int w = 5, h = 2;
    const cv::Mat l = ramp(w, h, 5, CV_16U), r = ramp(w, h, 3000, CV_16U);
    std::vector<std::uint8_t> y12(static_cast<std::size_t>(3 * w * h)), y16(static_cast<std::size_t>(4 * w * h));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const std::uint32_t a = l.at<std::uint16_t>(y, x), b = r.at<std::uint16_t>(y, x);
            const std::uint32_t packed = a | (b << 12);
            auto* p = &y12[static_cast<std::size_t>(3 * (y * w + x))];
            p[0] = packed & 0xFF;
            p[1] = (packed >> 8) & 0xFF;
            p[2] = (packed >> 16) & 0xFF;
            auto* q = &y16[static_cast<std::size_t>(4 * (y * w + x))];
            q[0] = a & 0xFF;
            q[1] = a >> 8;
            q[2] = b & 0xFF;
            q[3] = b >> 8;
        }
    cv::Mat left, right;
    ASSERT_TRUE(decodeFrame(y12.data(), y12.size(), {kY12I, w, h, 0}, StereoLayout::Interleaved, false, left, right).isOk());
    EXPECT_TRUE(same(left, l));
    EXPECT_TRUE(same(right, r));
    ASSERT_TRUE(decodeFrame(y16.data(), y16.size(), {kY16I, w, h, 0}, StereoLayout::Interleaved, false, left, right).isOk());
    EXPECT_TRUE(same(left, l));
    EXPECT_TRUE(same(right, r));
}

TEST(V4l2Decode, SideBySideGreyYuyvAndMjpeg) {
    const int w = 8, h = 4;
    const cv::Mat full = ramp(2 * w, h, 1);
    cv::Mat left, right;
    ASSERT_TRUE(decodeFrame(full.data, full.total(), {kGrey, 2 * w, h, 0}, StereoLayout::SideBySide, false, left, right).isOk());
    EXPECT_TRUE(same(left, full.colRange(0, w)));
    EXPECT_TRUE(same(right, full.colRange(w, 2 * w)));

    std::vector<std::uint8_t> yuyv(static_cast<std::size_t>(2 * 2 * w * h));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < 2 * w; ++x) {
            yuyv[static_cast<std::size_t>(2 * (y * 2 * w + x))] = full.at<std::uint8_t>(y, x);
            yuyv[static_cast<std::size_t>(2 * (y * 2 * w + x) + 1)] = 128;  // chroma, ignored
        }
    ASSERT_TRUE(decodeFrame(yuyv.data(), yuyv.size(), {kYuyv, 2 * w, h, 0}, StereoLayout::SideBySide, false, left, right).isOk());
    EXPECT_TRUE(same(right, full.colRange(w, 2 * w)));

    cv::Mat colour;
    cv::cvtColor(ramp(64, 16, 0), colour, cv::COLOR_GRAY2BGR);
    std::vector<std::uint8_t> jpeg;
    ASSERT_TRUE(cv::imencode(".jpg", colour, jpeg));
    ASSERT_TRUE(decodeFrame(jpeg.data(), jpeg.size(), {kMjpeg, 64, 16, 0}, StereoLayout::SideBySide, false, left, right).isOk());
    EXPECT_EQ(left.size(), cv::Size(32, 16));
    EXPECT_EQ(left.type(), CV_8UC3);
    // swap=1 exchanges the halves of an MJPG frame too (its branch once returned before the swap)
    cv::Mat swappedLeft, swappedRight;
    ASSERT_TRUE(decodeFrame(jpeg.data(), jpeg.size(), {kMjpeg, 64, 16, 0}, StereoLayout::SideBySide, true, swappedLeft, swappedRight).isOk());
    EXPECT_TRUE(same(swappedLeft, right)) << "swap=1 must exchange MJPG views";
    EXPECT_TRUE(same(swappedRight, left));
    EXPECT_FALSE(same(left, right));  // the ramp makes the halves differ: the check above can fail
    // and of a YUYV frame
    ASSERT_TRUE(decodeFrame(yuyv.data(), yuyv.size(), {kYuyv, 2 * w, h, 0}, StereoLayout::SideBySide, true, left, right).isOk());
    EXPECT_TRUE(same(left, full.colRange(w, 2 * w)));
}

TEST(V4l2Decode, BadBuffersAreRefusedWithReasons) {
    std::vector<std::uint8_t> small(10);
    cv::Mat l, r;
    const Status s = decodeFrame(small.data(), small.size(), {kY16, 8, 4, 0}, StereoLayout::Interleaved, false, l, r);
    ASSERT_FALSE(s.isOk());
    EXPECT_NE(s.message().find("buffer holds 10 bytes, needs 64"), std::string::npos) << s.message();
    EXPECT_FALSE(decodeFrame(small.data(), small.size(), {fourcc('R', 'G', 'B', '3'), 2, 1, 0}, StereoLayout::SideBySide, false, l, r).isOk());
    EXPECT_FALSE(decodeFrame(small.data(), small.size(), {kMjpeg, 4, 4, 0}, StereoLayout::SideBySide, false, l, r).isOk());
    std::vector<std::uint8_t> odd(3 * 2);
    EXPECT_NE(decodeFrame(odd.data(), odd.size(), {kGrey, 3, 2, 0}, StereoLayout::SideBySide, false, l, r).message().find("odd"),
              std::string::npos);
    std::vector<std::uint8_t> y8i(16);
    EXPECT_FALSE(decodeFrame(y8i.data(), y8i.size(), {kY8I, 4, 2, 0}, StereoLayout::SideBySide, false, l, r).isOk());
    EXPECT_EQ(fourccText(kY16), "Y16 ");
}

TEST(V4l2Device, MissingDeviceGivesClearError) {
    auto s = capture::openSource("v4l2:/dev/video_parallax_missing?layout=y16");
    ASSERT_FALSE(s.isOk());
    EXPECT_NE(s.error().find("/dev/video_parallax_missing: cannot open: no such device"), std::string::npos) << s.error();
    auto two = capture::openSource("v4l2:/dev/video_parallax_a,/dev/video_parallax_b");
    ASSERT_FALSE(two.isOk());
    EXPECT_NE(two.error().find("/dev/video_parallax_a"), std::string::npos);
    EXPECT_NE(capture::openSource("v4l2:/dev/null").error().find("not a V4L2 device"), std::string::npos);
    EXPECT_NE(capture::openSource("v4l2:/dev/video0?layout=diagonal").error().find("layout 'diagonal'"), std::string::npos);
}

TEST(V4l2Device, RealDeviceStreamsWhenPresent) {
    const auto devices = listDevices();
    if (devices.empty()) GTEST_SKIP() << "no V4L2 capture device on this machine (/dev/video*); the real-device test needs one";
    const auto& d = devices.front();
    auto src = capture::openSource("v4l2:" + d.path + "?layout=sbs");
    if (!src.isOk() && src.error().find("busy") != std::string::npos) GTEST_SKIP() << src.error();
    ASSERT_TRUE(src.isOk()) << src.error();
    for (int i = 0; i < 3; ++i) {
        auto f = (*src)->read();
        ASSERT_TRUE(f.isOk()) << f.error();
        ASSERT_TRUE(f->has_value());
        EXPECT_FALSE((*f)->left.empty());
        EXPECT_EQ((*f)->left.size(), (*f)->right.size());
    }
}
