// The vehicle's own parts in view (calib/self_mask.hpp): read, checked, kept through a calibration file, and carried
// into the rectified views.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "calib/calibration.hpp"
#include "calib/rectifier.hpp"
#include "calib/self_mask.hpp"
#include "support/test_support.hpp"

using namespace parallax;
using namespace parallax::calib;

namespace {

std::string writeText(const std::string& name, const std::string& text) {
    const std::string path = test::scratchDir() + "/" + name;
    std::ofstream(path) << text;
    return path;
}

}  // namespace

TEST(SelfMask, ReadsPolygonsOfBothViews) {
    const std::string path = writeText("mask.yaml",
                                       "self_mask_left: [[600, 480, 640, 440, 640, 480]]\n"
                                       "self_mask_right:\n  - [0, 470, 640, 400, 640, 480, 0, 480]\n  - [10, 10, 20, 10, 20.5, 20]\n");
    auto m = loadSelfMask(path);
    ASSERT_TRUE(m.isOk()) << m.error();
    ASSERT_EQ(m->left.size(), 1u);
    ASSERT_EQ(m->right.size(), 2u);
    EXPECT_EQ(m->left[0].size(), 3u);
    EXPECT_EQ(m->right[0].size(), 4u);
    EXPECT_EQ(m->right[1][2], cv::Point2f(20.5f, 20));
    EXPECT_TRUE(checkSelfMask(*m, {640, 480}, path).isOk());
}

TEST(SelfMask, BadFilesNameTheKeyAndThePolygon) {
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"self_mask_right: [[0, 0, 10, 0, 10]]\n", "self_mask_right polygon 1: an odd count"},
        {"self_mask_left: [[0, 0, 10, 0, 10, 10], [0, 0, 1, 1]]\n", "self_mask_left polygon 2: 2 points"},
        {"self_mask_left: [[0, 0, x, 0, 10, 10]]\n", "self_mask_left: not a number"},
        {"self_mask_left: [0, 0, 10, 0, 10, 10]\n", "self_mask_left: expected a list of polygons"},
        {"self_mask_rigth: [[0, 0, 10, 0, 10, 10]]\n", "unknown key 'self_mask_rigth'"},
        {"other: 1\n", "unknown key 'other'"},
        {"{}\n", "no polygon"},
    };
    for (const auto& [text, expected] : cases) {
        const std::string path = writeText("bad_mask.yaml", text);
        auto m = loadSelfMask(path);
        ASSERT_FALSE(m.isOk()) << text;
        EXPECT_NE(m.error().find(path), std::string::npos) << m.error();
        EXPECT_NE(m.error().find(expected), std::string::npos) << m.error();
    }
    EXPECT_FALSE(loadSelfMask(test::scratchDir() + "/missing.yaml").isOk());
    // A polygon drawn for a larger camera is refused, not clipped.
    SelfMask wide;
    wide.right = {{{0, 0}, {700, 0}, {700, 10}}};
    const Status s = checkSelfMask(wide, {640, 480}, "mask.yaml");
    ASSERT_FALSE(s.isOk());
    EXPECT_NE(s.message().find("self_mask_right polygon 1 has the point (700"), std::string::npos) << s.message();
    EXPECT_NE(s.message().find("outside the 640x480 image"), std::string::npos) << s.message();
}

TEST(SelfMask, TheSizeItWasDrawnForAndAnImageGivenInstead) {
    const std::string sized = writeText("sized.yaml", "image_width: 752\nimage_height: 480\nself_mask_right: [[0, 470, 752, 400, 752, 480]]\n");
    auto m = loadSelfMask(sized);
    ASSERT_TRUE(m.isOk()) << m.error();
    EXPECT_EQ(m->drawnFor, cv::Size(752, 480));
    EXPECT_TRUE(checkSelfMask(*m, {752, 480}, "calib").isOk());
    const Status other = checkSelfMask(*m, {1504, 960}, "calib");  // every point would fit: only the size tells
    ASSERT_FALSE(other.isOk());
    EXPECT_NE(other.message().find(sized + ": drawn for 752x480 images, but the camera gives 1504x960"), std::string::npos) << other.message();
    auto half = loadSelfMask(writeText("half.yaml", "image_width: 752\nself_mask_right: [[0, 470, 752, 400, 752, 480]]\n"));
    ASSERT_FALSE(half.isOk());
    EXPECT_NE(half.error().find("image_width and image_height must both be given"), std::string::npos) << half.error();
    const std::string png = test::scratchDir() + "/mask.png";
    std::ofstream(png, std::ios::binary) << std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16);
    auto image = loadSelfMask(png);
    ASSERT_FALSE(image.isOk());
    EXPECT_NE(image.error().find("an image or other binary file; a self mask is a YAML file of polygons"), std::string::npos) << image.error();
}

TEST(SelfMask, RasterisesInsideAndOnTheOutline) {
    const cv::Mat m = rasterise({{{10, 20}, {19, 20}, {19, 29}, {10, 29}}}, {40, 40});
    EXPECT_EQ(cv::countNonZero(m), 100);  // a 10x10 square, its outline included
    EXPECT_EQ(m.at<std::uint8_t>(20, 10), 255);
    EXPECT_EQ(m.at<std::uint8_t>(29, 19), 255);
    EXPECT_EQ(m.at<std::uint8_t>(30, 19), 0);
    EXPECT_EQ(m.at<std::uint8_t>(19, 10), 0);
    EXPECT_NEAR(coveredShare({{{0, 0}, {39, 0}, {39, 19}, {0, 19}}}, {40, 40}), 0.5, 1e-9);
}

TEST(SelfMask, TravelsThroughTheCalibrationFileAndItsCheck) {
    StereoCalibration c = rectifiedCalibration({640, 480}, 500, 0.12, 319.5, 239.5);
    c.origin = "rig";
    c.selfMask.left = {{{600, 480}, {640, 440}, {640, 480}}};
    c.selfMask.right = {{{0, 470.25f}, {640, 400}, {640, 480}, {0, 480}}};
    for (const char* ext : {".yaml", ".xml"}) {
        const std::string path = test::scratchDir() + "/masked" + ext;
        ASSERT_TRUE(saveCalibration(c, path).isOk()) << ext;
        auto back = loadCalibration(path);
        ASSERT_TRUE(back.isOk()) << back.error();
        EXPECT_EQ(back->selfMask, c.selfMask) << ext;
    }
    // A calibration whose mask leaves its image is refused as a whole (export and fly take only checked ones).
    c.selfMask.right[0][1] = {641, 400};
    const Status s = c.check();
    ASSERT_FALSE(s.isOk());
    EXPECT_NE(s.message().find("self_mask_right polygon 1"), std::string::npos) << s.message();
    const std::string path = test::scratchDir() + "/outside.yaml";
    EXPECT_FALSE(saveCalibration(c, path).isOk());
    // A misspelt mask key in a calibration file would fly without the mask: refused by name.
    c.selfMask.right[0][1] = {640, 400};
    const std::string good = test::scratchDir() + "/masked.yaml";
    ASSERT_TRUE(saveCalibration(c, good).isOk());
    std::ofstream(good, std::ios::app) << "self_mask_lefft: [[0, 0, 1, 0, 1, 1]]\n";
    auto typo = loadCalibration(good);
    ASSERT_FALSE(typo.isOk());
    EXPECT_NE(typo.error().find("unknown key 'self_mask_lefft'"), std::string::npos) << typo.error();
}

TEST(SelfMask, AMaskOverHalfAViewIsAWarningNamingTheMaskFile) {
    StereoCalibration c = rectifiedCalibration({640, 480}, 500, 0.12, 319.5, 239.5);
    c.origin = "rig.yaml";
    c.selfMask.left = {{{0, 0}, {640, 0}, {640, 300}, {0, 300}}};
    c.selfMask.origin = "airframe.yaml";
    ASSERT_TRUE(c.check().isOk());
    const auto w = c.warnings();
    ASSERT_EQ(w.size(), 1u);
    EXPECT_NE(w[0].find("airframe.yaml: self_mask_left covers 63 % of the view"), std::string::npos) << w[0];
    c.selfMask.left = {{{0, 0}, {640, 0}, {640, 200}, {0, 200}}};  // 42 %: a band of the view, as an airframe fills
    EXPECT_TRUE(c.warnings().empty());
}

TEST(SelfMask, RectifiedWithTheView) {
    // Pass-through: the mask is the drawn one. Rectifying: it moves with the view's map, by nearest neighbour.
    StereoCalibration flat = rectifiedCalibration({640, 480}, 500, 0.12, 319.5, 239.5);
    flat.selfMask.right = {{{0, 400}, {639, 400}, {639, 479}, {0, 479}}};
    Rectifier r;
    ASSERT_TRUE(r.configure(flat, {}).isOk());
    EXPECT_TRUE(r.selfMask(0).empty());
    EXPECT_EQ(cv::countNonZero(r.selfMask(1)), 640 * 80);

    StereoCalibration rig = flat;
    rig.K2 = (cv::Mat_<double>(3, 3) << 498, 0, 318, 0, 499, 243, 0, 0, 1);
    rig.D2 = (cv::Mat_<double>(1, 5) << -0.27, 0.08, -0.0008, 0.0004, 0);
    cv::Rodrigues(cv::Vec3d(0.01, -0.02, 0.005), rig.R);
    rig.T = (cv::Mat_<double>(3, 1) << -0.12, 0.002, -0.001);
    ASSERT_FALSE(rig.isRectified());
    ASSERT_TRUE(r.configure(rig, {}).isOk());
    const cv::Mat& m = r.selfMask(1);
    ASSERT_EQ(m.size(), cv::Size(640, 480));
    ASSERT_EQ(m.type(), CV_8UC1);
    // Each rectified pixel is masked exactly when its source pixel in the raw view is.
    int checked = 0;
    for (int y = 0; y < 480; y += 7)
        for (int x = 0; x < 640; x += 7) {
            const int sx = cvRound(r.mapX(1).at<float>(y, x)), sy = cvRound(r.mapY(1).at<float>(y, x));
            if (sx < 0 || sy < 0 || sx >= 640 || sy >= 480) continue;
            EXPECT_EQ(m.at<std::uint8_t>(y, x) != 0, sy >= 400) << x << "," << y;
            ++checked;
        }
    EXPECT_GT(checked, 5000);
    EXPECT_GT(cv::countNonZero(m), 640 * 60);
}

TEST(SelfMask, SavedAndReadBackTheSame) {
    SelfMask mask;
    mask.left = {{{600.25f, 480}, {640, 440.5f}, {640, 480}}};
    mask.right = {{{0, 470}, {640, 400}, {640, 480}, {0, 480}}, {{10, 10}, {20, 10}, {20.75f, 20}}};
    mask.drawnFor = {640, 480};
    const std::string path = test::scratchDir() + "/saved-mask.yaml";
    ASSERT_TRUE(saveSelfMask(path, mask, "drawn in a test\nsecond line").isOk());
    auto back = loadSelfMask(path);
    ASSERT_TRUE(back.isOk()) << back.error();
    EXPECT_EQ(*back, mask);
    EXPECT_EQ(back->drawnFor, cv::Size(640, 480));
    EXPECT_EQ(back->origin, path);
    // Only one view drawn: the other has no key, and the file still reads.
    SelfMask rightOnly;
    rightOnly.right = mask.right;
    ASSERT_TRUE(saveSelfMask(path, rightOnly).isOk());
    back = loadSelfMask(path);
    ASSERT_TRUE(back.isOk()) << back.error();
    EXPECT_EQ(*back, rightOnly);
    EXPECT_TRUE(back->drawnFor.empty());
    // Nothing to save: refused, and the file written before stays.
    const Status refused = saveSelfMask(path, SelfMask{});
    EXPECT_FALSE(refused.isOk());
    EXPECT_NE(refused.message().find("no polygon"), std::string::npos) << refused.message();
    back = loadSelfMask(path);
    ASSERT_TRUE(back.isOk());
    EXPECT_EQ(*back, rightOnly);
}

TEST(SelfMask, PointsMapBetweenTheRawAndTheRectifiedView) {
    // The desk app draws a mask on the rectified view and stores it in raw px: both directions must agree with the
    // maps the images are rectified with.
    StereoCalibration rig = rectifiedCalibration({640, 480}, 500, 0.12, 319.5, 239.5);
    Rectifier r;
    ASSERT_TRUE(r.configure(rig, {}).isOk());
    EXPECT_EQ(r.rawPixelOf(CameraView::Right, {12.5f, 400}), cv::Point2f(12.5f, 400));  // pass-through
    EXPECT_EQ(r.rectifiedPixelOf(CameraView::Left, {3, 4}), cv::Point2f(3, 4));
    rig.K2 = (cv::Mat_<double>(3, 3) << 498, 0, 318, 0, 499, 243, 0, 0, 1);
    rig.D2 = (cv::Mat_<double>(1, 5) << -0.27, 0.08, -0.0008, 0.0004, 0);
    cv::Rodrigues(cv::Vec3d(0.01, -0.02, 0.005), rig.R);
    rig.T = (cv::Mat_<double>(3, 1) << -0.12, 0.002, -0.001);
    ASSERT_TRUE(r.configure(rig, {}).isOk());
    for (CameraView view : kCameraViews) {
        const int v = view == CameraView::Left ? 0 : 1;
        for (int y = 1; y < 478; y += 36)  // to the corners, where the lens bends most
            for (int x = 1; x < 638; x += 49) {
                const cv::Point2f raw = r.rawPixelOf(view, cv::Point2f(static_cast<float>(x), static_cast<float>(y)));
                EXPECT_FLOAT_EQ(raw.x, r.mapX(v).at<float>(y, x));  // at a pixel: the map itself
                EXPECT_FLOAT_EQ(raw.y, r.mapY(v).at<float>(y, x));
                const cv::Point2f between = r.rawPixelOf(view, {x + 0.5f, y + 0.5f});
                const cv::Point2f back = r.rectifiedPixelOf(view, between);
                EXPECT_NEAR(back.x, x + 0.5, 0.01) << x << "," << y;
                EXPECT_NEAR(back.y, y + 0.5, 0.01) << x << "," << y;
            }
        // The last column and row are the maps' own values too (the interpolation's right and bottom neighbours end there).
        const cv::Point2f corner = r.rawPixelOf(view, {639, 479});
        EXPECT_FLOAT_EQ(corner.x, r.mapX(v).at<float>(479, 639));
        EXPECT_FLOAT_EQ(corner.y, r.mapY(v).at<float>(479, 639));
    }
}
