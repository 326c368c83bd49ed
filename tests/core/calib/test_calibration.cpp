#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <fstream>
#include <sstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "calib/calibrate.hpp"
#include "calib/calibration.hpp"
#include "calib/rectifier.hpp"
#include "capture/image_sources.hpp"
#include "support/test_support.hpp"

using namespace parallax;
using namespace parallax::calib;

namespace {

/// A plausible distorted, slightly rotated stereo rig (640x480, f ~ 500 px, B = 0.12 m).
StereoCalibration exampleRig() {
    StereoCalibration c;
    c.imageSize = {640, 480};
    c.K1 = (cv::Mat_<double>(3, 3) << 505, 0, 322, 0, 503, 238, 0, 0, 1);
    c.K2 = (cv::Mat_<double>(3, 3) << 498, 0, 318, 0, 499, 243, 0, 0, 1);
    c.D1 = (cv::Mat_<double>(1, 5) << -0.28, 0.09, 0.001, -0.0005, 0);
    c.D2 = (cv::Mat_<double>(1, 5) << -0.27, 0.08, -0.0008, 0.0004, 0);
    cv::Rodrigues(cv::Vec3d(0.01, -0.02, 0.005), c.R);
    c.T = (cv::Mat_<double>(3, 1) << -0.12, 0.002, -0.001);
    c.origin = "example rig";
    return c;
}

bool sameMat(const cv::Mat& a, const cv::Mat& b, double tol = 0) {
    return a.size() == b.size() && cv::norm(a, b, cv::NORM_INF) <= tol;
}

/// Independent model of OpenCV's radial-tangential projection (k1 k2 p1 p2 k3).
cv::Point2d projectRadtan(const cv::Vec3d& X, const cv::Mat& K, const cv::Mat& D) {
    const double x = X[0] / X[2], y = X[1] / X[2];
    const double k1 = D.at<double>(0), k2 = D.at<double>(1), p1 = D.at<double>(2), p2 = D.at<double>(3), k3 = D.at<double>(4);
    const double r2 = x * x + y * y;
    const double radial = 1 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
    const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    const double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    return {K.at<double>(0, 0) * xd + K.at<double>(0, 2), K.at<double>(1, 1) * yd + K.at<double>(1, 2)};
}

}  // namespace

TEST(Calibration, OpenCvYamlAndXmlRoundTrip) {
    const std::string dir = test::scratchDir();
    const StereoCalibration c = exampleRig();
    for (const char* ext : {".yaml", ".xml"}) {
        ASSERT_TRUE(saveCalibration(c, dir + "/calib" + std::string(ext)).isOk());
        auto back = loadCalibration(dir + "/calib" + std::string(ext));
        ASSERT_TRUE(back.isOk()) << back.error();
        EXPECT_EQ(back->imageSize, c.imageSize);
        for (auto [a, b] : {std::pair{&back->K1, &c.K1}, {&back->D1, &c.D1}, {&back->K2, &c.K2}, {&back->D2, &c.D2}, {&back->R, &c.R},
                            {&back->T, &c.T}})
            EXPECT_TRUE(sameMat(*a, *b, 1e-12)) << ext;
        EXPECT_FALSE(back->isRectified());
    }
}

TEST(Calibration, RectifiedFormGivesPassThroughAndQ) {
    const std::string dir = test::scratchDir();
    std::ofstream(dir + "/r.yaml") << "%YAML:1.0\n---\nimage_width: 320\nimage_height: 240\nfocal_px: 280.5\nbaseline_m: 0.12\n"
                                      "cx: 159.5\ncy: 119.5\n";
    auto c = loadCalibration(dir + "/r.yaml");
    ASSERT_TRUE(c.isOk()) << c.error();
    EXPECT_TRUE(c->isRectified());
    Rectifier r;
    ASSERT_TRUE(r.configure(*c, {}).isOk());
    EXPECT_TRUE(r.passThrough());
    EXPECT_DOUBLE_EQ(r.focalPx(), 280.5);
    EXPECT_NEAR(r.baselineM(), 0.12, 1e-12);
    // Q reprojects disparity d at the principal point to Z = f B / d.
    const cv::Mat p = r.Q() * (cv::Mat_<double>(4, 1) << 159.5, 119.5, 10.0, 1.0);
    EXPECT_NEAR(p.at<double>(2) / p.at<double>(3), 280.5 * 0.12 / 10.0, 1e-9);
    cv::Mat img(240, 320, CV_8U, cv::Scalar(7)), ol, orr;
    ASSERT_TRUE(r.rectify(img, img, ol, orr).isOk());
    EXPECT_TRUE(sameMat(ol, img));
    cv::Mat wrong(100, 100, CV_8U);
    const Status s = r.rectify(wrong, wrong, ol, orr);
    ASSERT_FALSE(s.isOk());
    EXPECT_NE(s.message().find("does not match the calibration's 320x240"), std::string::npos);
}

TEST(Calibration, KalibrCamchain) {
    const std::string dir = test::scratchDir();
    std::ofstream(dir + "/camchain.yaml") << R"(cam0:
  camera_model: pinhole
  intrinsics: [458.6, 457.3, 367.2, 248.4]
  distortion_model: radtan
  distortion_coeffs: [-0.28, 0.07, 0.0002, 0.00002]
  resolution: [752, 480]
cam1:
  T_cn_cnm1:
  - [0.99999, 0.0023, 0.0003, -0.1101]
  - [-0.0023, 0.99992, 0.0140, 0.0004]
  - [-0.0003, -0.0140, 0.99990, -0.0009]
  - [0.0, 0.0, 0.0, 1.0]
  camera_model: pinhole
  intrinsics: [457.6, 456.1, 380.0, 255.2]
  distortion_model: radtan
  distortion_coeffs: [-0.28, 0.075, -0.0001, -0.00003]
  resolution: [752, 480]
)";
    auto c = loadCalibration(dir + "/camchain.yaml");
    ASSERT_TRUE(c.isOk()) << c.error();
    EXPECT_EQ(c->imageSize, cv::Size(752, 480));
    EXPECT_DOUBLE_EQ(c->K2.at<double>(0, 2), 380.0);
    EXPECT_DOUBLE_EQ(c->T.at<double>(0), -0.1101);
    EXPECT_DOUBLE_EQ(c->R.at<double>(1, 2), 0.0140);
    std::ofstream(dir + "/bad.yaml") << "cam0:\n  camera_model: omni\n  intrinsics: [1,1,1,1]\ncam1: {}\n";
    auto bad = loadCalibration(dir + "/bad.yaml");
    ASSERT_FALSE(bad.isOk());
    EXPECT_NE(bad.error().find("cam0.camera_model 'omni' is not supported"), std::string::npos) << bad.error();
}

TEST(Calibration, BadFilesNameTheProblem) {
    const std::string dir = test::scratchDir();
    EXPECT_NE(loadCalibration(dir + "/none.yaml").error().find("no such calibration file"), std::string::npos);
    std::ofstream(dir + "/partial.yaml") << "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n";
    EXPECT_NE(loadCalibration(dir + "/partial.yaml").error().find("missing K1 (or M1)"), std::string::npos);
    StereoCalibration c = exampleRig();
    c.T = cv::Mat::zeros(3, 1, CV_64F);
    EXPECT_NE(saveCalibration(c, dir + "/zero.yaml").message().find("baseline T is zero"), std::string::npos);
    // Out-of-memory-sized requests are refused at validation, not attempted.
    std::ofstream(dir + "/huge.yaml") << "%YAML:1.0\n---\nfocal_px: 500\nbaseline_m: 0.1\ncx: 50000\ncy: 50000\n"
                                         "image_width: 100000\nimage_height: 100000\n";
    EXPECT_NE(loadCalibration(dir + "/huge.yaml").error().find("image size 100000x100000 is not plausible"), std::string::npos);
    std::ofstream(dir + "/bigmatrix.yaml") << "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
                                              "K1: !!opencv-matrix\n   rows: 100000\n   cols: 100000\n   dt: d\n   data: [ 1. ]\n";
    EXPECT_NE(loadCalibration(dir + "/bigmatrix.yaml").error().find("K1 declares 100000x100000, not a calibration matrix"), std::string::npos);
    // Plain YAML with a calibration's keys reads as OpenCV YAML would (OpenCV's parser wants a "%YAML:1.0" line);
    // a config, a self mask or one EuRoC camera given as the calibration is named for what it is.
    std::ofstream(dir + "/plain.yaml") << "focal_px: 721.5\nbaseline_m: 0.54\ncx: 609.6\ncy: 172.9\nimage_width: 1242\nimage_height: 375\n";
    const auto plain = loadCalibration(dir + "/plain.yaml");
    ASSERT_TRUE(plain.isOk()) << plain.error();
    EXPECT_DOUBLE_EQ(plain->K1.at<double>(0, 0), 721.5);
    EXPECT_DOUBLE_EQ(plain->baselineM(), 0.54);
    EXPECT_EQ(plain->imageSize, cv::Size(1242, 375));
    std::ofstream(dir + "/dashes.yaml") << "\xEF\xBB\xBF---\r\nfocal_px: 500\r\nbaseline_m: 0.1\r\ncx: 319.5\r\ncy: 239.5\r\n"
                                           "image_width: 640\r\nimage_height: 480\r\n";
    const auto dashes = loadCalibration(dir + "/dashes.yaml");  // a byte-order mark, a document start, CRLF lines
    ASSERT_TRUE(dashes.isOk()) << dashes.error();
    EXPECT_DOUBLE_EQ(dashes->K1.at<double>(0, 0), 500.0);
    std::ofstream(dir + "/config.yaml") << "schema_version: 1\nstereo:\n  algorithm: sgm\n";
    EXPECT_NE(loadCalibration(dir + "/config.yaml").error().find("a Parallax config (schema_version), not a calibration"), std::string::npos);
    std::ofstream(dir + "/mask.yaml") << "self_mask_right:\n  - [0, 200, 320, 180, 320, 240, 0, 240]\n";
    EXPECT_NE(loadCalibration(dir + "/mask.yaml").error().find("a self mask (self_mask_left/right), not a calibration"), std::string::npos);
    std::ofstream(dir + "/sensor.yaml") << "%YAML:1.0\n---\nsensor_type: camera\nT_BS:\n  cols: 4\n  rows: 4\n"
                                           "  data: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n";
    EXPECT_NE(loadCalibration(dir + "/sensor.yaml").error().find("a single EuRoC sensor.yaml (one camera)"), std::string::npos);
    // Structures yaml-cpp did not expect come back as errors naming the file, not exceptions.
    std::ofstream(dir + "/list.yaml") << "- a\n- b\n";
    EXPECT_NE(loadCalibration(dir + "/list.yaml").error().find("list.yaml"), std::string::npos);
}

TEST(Rectifier, MapsMatchAnIndependentProjectionModel) {
    const StereoCalibration c = exampleRig();
    Rectifier r;
    ASSERT_TRUE(r.configure(c, {}).isOk());
    ASSERT_FALSE(r.passThrough());
    for (int view = 0; view < 2; ++view) {
        const cv::Mat& K = view == 0 ? c.K1 : c.K2;
        const cv::Mat& D = view == 0 ? c.D1 : c.D2;
        const cv::Mat Pinv = r.P(view)(cv::Rect(0, 0, 3, 3)).inv();
        const cv::Mat Rt = r.Rrect(view).t();
        double worst = 0;
        for (int v = 10; v < 480; v += 37)
            for (int u = 10; u < 640; u += 41) {
                const cv::Mat ray = Rt * Pinv * (cv::Mat_<double>(3, 1) << u, v, 1.0);
                const cv::Point2d expected = projectRadtan({ray.at<double>(0), ray.at<double>(1), ray.at<double>(2)}, K, D);
                const cv::Point2d got(r.mapX(view).at<float>(v, u), r.mapY(view).at<float>(v, u));
                worst = std::max(worst, cv::norm(expected - got));
            }
        EXPECT_LT(worst, 2e-3) << "view " << view;
    }
    // Rectified rows are aligned: both P share fy, cy; Q recovers the baseline.
    EXPECT_DOUBLE_EQ(r.P(0).at<double>(1, 2), r.P(1).at<double>(1, 2));
    EXPECT_NEAR(r.baselineM(), cv::norm(c.T), 1e-9);
}

TEST(Rectifier, BadCalibrationKeepsThePreviousState) {
    Rectifier r;
    ASSERT_TRUE(r.configure(exampleRig(), {}).isOk());
    const double f = r.focalPx();
    StereoCalibration bad = exampleRig();
    bad.K1 = cv::Mat();
    EXPECT_FALSE(r.configure(bad, {}).isOk());
    EXPECT_DOUBLE_EQ(r.focalPx(), f);
}

TEST(EurocImport, RectifiedRowsAlign) {
    PARALLAX_REQUIRE_SHARED(root, "euroc_mav/V1_01_easy_frames065-094/mav0");
    auto c = loadCalibration(root + "/cam0/sensor.yaml," + root + "/cam1/sensor.yaml");
    ASSERT_TRUE(c.isOk()) << c.error();
    EXPECT_EQ(c->imageSize, cv::Size(752, 480));
    EXPECT_NEAR(c->baselineM(), 0.110, 0.002);
    Rectifier r;
    ASSERT_TRUE(r.configure(*c, {}).isOk());
    auto lefts = capture::listImages(root + "/cam0/data");
    auto rights = capture::listImages(root + "/cam1/data");
    ASSERT_TRUE(lefts.isOk() && rights.isOk());
    const cv::Ptr<cv::ORB> orb = cv::ORB::create(2000);
    const cv::BFMatcher matcher(cv::NORM_HAMMING, true);
    std::vector<double> dyRectified;
    for (std::size_t i = 0; i < lefts->size(); i += 10) {
        const cv::Mat l = cv::imread((*lefts)[i], cv::IMREAD_GRAYSCALE), rr = cv::imread((*rights)[i], cv::IMREAD_GRAYSCALE);
        cv::Mat rl, rrr;
        ASSERT_TRUE(r.rectify(l, rr, rl, rrr).isOk());
        std::vector<cv::KeyPoint> kl, kr;
        cv::Mat dl, dr;
        orb->detectAndCompute(rl, cv::noArray(), kl, dl);
        orb->detectAndCompute(rrr, cv::noArray(), kr, dr);
        std::vector<cv::DMatch> matches;
        matcher.match(dl, dr, matches);
        for (const auto& m : matches) {
            const cv::Point2f a = kl[m.queryIdx].pt, b = kr[m.trainIdx].pt;
            const double disparity = a.x - b.x;
            // Plausible stereo correspondences only: positive disparity within the scene's range.
            if (m.distance < 40 && disparity > 0 && disparity < 80 && std::abs(a.y - b.y) < 8) dyRectified.push_back(std::abs(a.y - b.y));
        }
    }
    ASSERT_GT(dyRectified.size(), 100u);
    std::sort(dyRectified.begin(), dyRectified.end());
    const double median = dyRectified[dyRectified.size() / 2];
    double mean = 0;
    for (double d : dyRectified) mean += d;
    mean /= static_cast<double>(dyRectified.size());
    EXPECT_LT(median, 1.0);
    EXPECT_LT(mean, 1.0);
    RecordProperty("vertical_offset_median_px", std::to_string(median));
}

TEST(Calibrate, ChessboardSetGivesSubPixelRms) {
    PARALLAX_REQUIRE_SHARED(list, "opencv_samples/stereo_calib_chessboard/stereo_calib.xml");
    auto pairs = readImageList(list);
    ASSERT_TRUE(pairs.isOk()) << pairs.error();
    EXPECT_EQ(pairs->size(), 13u);
    auto report = calibrateStereo(*pairs, {{9, 6}, 1.0});
    ASSERT_TRUE(report.isOk()) << report.error();
    EXPECT_EQ(report->pairsUsed, 13);
    EXPECT_LT(report->rmsStereo, 1.0);
    EXPECT_GT(report->rmsStereo, 0.0);
    EXPECT_NEAR(report->calibration.T.at<double>(0), -3.34, 0.2);  // squares, as in the data's README
    EXPECT_NEAR(report->calibration.K1.at<double>(0, 0), 536, 15);
}

TEST(Calibrate, TooFewBoardsIsAClearError) {
    const std::string dir = test::scratchDir();
    cv::imwrite(dir + "/blank.png", cv::Mat(120, 160, CV_8U, cv::Scalar(128)));
    auto report = calibrateStereo({{dir + "/blank.png", dir + "/blank.png"}}, {});
    ASSERT_FALSE(report.isOk());
    EXPECT_NE(report.error().find("at least 3 pairs"), std::string::npos);
    EXPECT_NE(report.error().find("not found"), std::string::npos);
}

// Issue 15, item 2: a calibration with the wrong baseline sign (the views swapped) was accepted, its depths came
// out negative and OBSTACLE_DISTANCE said ~651 m for an obstacle 4.2 m ahead; absurd numbers were accepted too.
TEST(CalibrationPlausibility, RefusesWhatNoStereoCameraHas) {
    struct Case {
        const char* what;
        std::function<void(StereoCalibration&)> spoil;
        const char* message;
    };
    const std::vector<Case> cases = {
        {"positive T_x", [](StereoCalibration& c) { c.T.at<double>(0) = 0.12; }, "the right camera must sit at +x of the left"},
        {"baseline 1e30", [](StereoCalibration& c) { c.T.at<double>(0) = -1e30; }, "is not a stereo camera's"},
        {"baseline 0.1 mm", [](StereoCalibration& c) { c.T = (cv::Mat_<double>(3, 1) << -1e-4, 0, 0); }, "is not a stereo camera's"},
        {"vertical rig", [](StereoCalibration& c) { c.T = (cv::Mat_<double>(3, 1) << -0.01, -0.12, 0); }, "not a horizontal stereo pair"},
        {"focal 1e-300", [](StereoCalibration& c) { c.K1.at<double>(0, 0) = 1e-300; }, "K1: focal length fx"},
        {"focal 1e9", [](StereoCalibration& c) { c.K2.at<double>(0, 0) = c.K2.at<double>(1, 1) = 1e9; }, "K2: focal length fx"},
        {"fy far from fx", [](StereoCalibration& c) { c.K1.at<double>(1, 1) *= 5; }, "is not within a factor 2 of fx"},
        {"principal point far out", [](StereoCalibration& c) { c.K1.at<double>(0, 2) = 1e6; }, "far outside the"},
        {"not a camera matrix", [](StereoCalibration& c) { c.K1.at<double>(2, 0) = 0.5; }, "is not a camera matrix"},
        {"scaled rotation", [](StereoCalibration& c) { c.R *= 2; }, "R is not a rotation"},
        {"reflection", [](StereoCalibration& c) { c.R.at<double>(2, 2) = -c.R.at<double>(2, 2); }, "R is not a rotation"},
        {"NaN distortion", [](StereoCalibration& c) { c.D1.at<double>(0) = std::nan(""); }, "D1 holds a non-finite value"},
    };
    for (const auto& k : cases) {
        StereoCalibration c = exampleRig();
        ASSERT_TRUE(c.check().isOk()) << c.check().message();
        k.spoil(c);
        const Status s = c.check();
        ASSERT_FALSE(s.isOk()) << k.what;
        EXPECT_NE(s.message().find(k.message), std::string::npos) << k.what << ": " << s.message();
        EXPECT_FALSE(Rectifier().configure(c, {}).isOk()) << k.what << ": the rectifier must refuse it too";
    }
    // Through a file: a negative baseline_m and a positive T_x are refused where they are read.
    const std::string dir = test::scratchDir();
    std::ofstream(dir + "/neg.yaml") << "%YAML:1.0\n---\nfocal_px: 500\nbaseline_m: -0.1\ncx: 320\ncy: 240\nimage_width: 640\nimage_height: 480\n";
    EXPECT_FALSE(loadCalibration(dir + "/neg.yaml").isOk());
    StereoCalibration swapped = rectifiedCalibration({640, 480}, 500, 0.1, 320, 240);
    swapped.T.at<double>(0) = 0.1;
    const std::string file = dir + "/swapped.yaml";
    EXPECT_FALSE(saveCalibration(swapped, file).isOk());
    std::ofstream(file) << "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
                           "K1: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]\n"
                           "K2: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]\n"
                           "D1: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\n"
                           "D2: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\n"
                           "R: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]\n"
                           "T: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ 0.1, 0., 0. ]\n";
    const auto loaded = loadCalibration(file);
    ASSERT_FALSE(loaded.isOk());
    EXPECT_NE(loaded.error().find("swapped.yaml: T_x = 0.1 m"), std::string::npos) << loaded.error();
}

TEST(CalibrationPlausibility, UnusualButPossibleNumbersAreWarnings) {
    StereoCalibration wide = rectifiedCalibration({640, 480}, 500, 3.0, 320, 240);  // a 3 m baseline
    ASSERT_TRUE(wide.check().isOk());
    ASSERT_EQ(wide.warnings().size(), 1u);
    EXPECT_NE(wide.warnings()[0].find("baseline 3 m is unusual"), std::string::npos) << wide.warnings()[0];
    StereoCalibration offImage = rectifiedCalibration({640, 480}, 500, 0.1, 700, 240);
    ASSERT_TRUE(offImage.check().isOk());
    ASSERT_EQ(offImage.warnings().size(), 2u);  // K1 and K2
    EXPECT_NE(offImage.warnings()[0].find("principal point (700, 240) px lies outside"), std::string::npos);
    EXPECT_TRUE(rectifiedCalibration({640, 480}, 500, 0.1, 320, 240).warnings().empty());
    EXPECT_TRUE(exampleRig().warnings().empty());
}

// Found by the plausibility fuzzer: a right camera turned 155 deg about x passed (only a warning beyond 15 deg),
// and its rectification came out with a negative focal length, i.e. every depth behind the camera.
TEST(CalibrationPlausibility, CamerasFacingApartAreNotAStereoPair) {
    StereoCalibration c = rectifiedCalibration({320, 240}, 300, 0.1, 160, 120);
    cv::Rodrigues(cv::Vec3d(2.7, 0, 0), c.R);
    const Status s = c.check();
    ASSERT_FALSE(s.isOk());
    EXPECT_NE(s.message().find("not a stereo pair (at most 45 deg)"), std::string::npos) << s.message();
    cv::Rodrigues(cv::Vec3d(0.5, 0, 0), c.R);  // 28.6 deg: possible, with a warning
    EXPECT_TRUE(c.check().isOk());
    EXPECT_EQ(c.warnings().size(), 1u);
}

namespace {

std::string writeFile(const std::string& name, const std::string& text) {
    const std::string path = test::scratchDir() + "/" + name;
    std::ofstream(path) << text;
    return path;
}

/// A KITTI-style rectified projection row-major: [f 0 cx f*tx; 0 f cy 0; 0 0 1 0].
std::string projection(double f, double cx, double cy, double ftx) {
    std::ostringstream s;
    s << f << " 0 " << cx << " " << ftx << " 0 " << f << " " << cy << " 0 0 0 1 0";
    return s.str();
}

}  // namespace

TEST(DatasetCalibration, KarlsruheUsesTheRoiProjectionsAndSize) {
    PARALLAX_REQUIRE_SHARED(path, "karlsruhe_sequences/2010_03_09_drive_0023_frames000-029/calib.txt");
    auto c = loadCalibration(path);
    ASSERT_TRUE(c.isOk()) << c.error();
    EXPECT_EQ(c->imageSize, cv::Size(1344, 372));  // roi 26..1369 x 70..441, the crop the images are
    EXPECT_TRUE(c->isRectified());
    EXPECT_NEAR(c->K1.at<double>(0, 0), 645.2401, 1e-4);
    EXPECT_NEAR(c->K1.at<double>(0, 2), 635.9587, 1e-4);  // P1_roi, not P1's 661.96
    EXPECT_NEAR(c->K1.at<double>(1, 2), 194.1291, 1e-4);
    EXPECT_NEAR(c->baselineM(), 368.2632 / 645.2401, 1e-6);
    EXPECT_TRUE(c->warnings().empty());
}

TEST(DatasetCalibration, KittiExcerptTakesTheImageSizeFromItsSource) {
    PARALLAX_REQUIRE_SHARED(path, "kitti2015/000005_10/Calib.txt");
    auto withoutSize = loadCalibration(path);
    ASSERT_FALSE(withoutSize.isOk());
    EXPECT_NE(withoutSize.error().find("no image size"), std::string::npos) << withoutSize.error();
    auto c = loadCalibration(path, {1242, 375});
    ASSERT_TRUE(c.isOk()) << c.error();
    EXPECT_EQ(c->imageSize, cv::Size(1242, 375));
    EXPECT_NEAR(c->K1.at<double>(0, 0), 721.5377, 1e-4);
    EXPECT_NEAR(c->K1.at<double>(0, 2), 609.5593, 1e-4);
    EXPECT_NEAR(c->K1.at<double>(1, 2), 172.854, 1e-4);
    EXPECT_NEAR(c->baselineM(), (44.85728 + 339.5242) / 721.5377, 1e-6);  // P_rect_02 / P_rect_03, 0.533 m
}

TEST(DatasetCalibration, KittiRawCamToCamPrefersTheColourPairAndItsSize) {
    const std::string text = "calib_time: 09-Jan-2012 13:57:47\ncorner_dist: 9.950000e-02\n"
                             "S_rect_00: 1.242000e+03 3.750000e+02\nP_rect_00: " + projection(721.5, 609.5, 172.8, 0) +
                             "\nP_rect_01: " + projection(721.5, 609.5, 172.8, -387.5) + "\nS_rect_02: 1.242000e+03 3.750000e+02\nP_rect_02: " +
                             projection(721.5, 609.5, 172.8, 44.86) + "\nP_rect_03: " + projection(721.5, 609.5, 172.8, -339.5) + "\n";
    auto c = loadCalibration(writeFile("calib_cam_to_cam.txt", text));
    ASSERT_TRUE(c.isOk()) << c.error();
    EXPECT_EQ(c->imageSize, cv::Size(1242, 375));
    EXPECT_NEAR(c->baselineM(), (44.86 + 339.5) / 721.5, 1e-9);  // the 02/03 pair, not 00/01's 0.537
}

TEST(DatasetCalibration, KittiOdometryUsesTheGreyPair) {
    const std::string text = "P0: " + projection(718.856, 607.19, 185.22, 0) + "\nP1: " + projection(718.856, 607.19, 185.22, -386.14) +
                             "\nP2: " + projection(718.856, 607.19, 185.22, 45.38) + "\nP3: " + projection(718.856, 607.19, 185.22, -337.28) +
                             "\nTr: 1 0 0 0 0 1 0 0 0 0 1 0\n";
    auto c = loadCalibration(writeFile("calib.txt", text), {1241, 376});
    ASSERT_TRUE(c.isOk()) << c.error();
    EXPECT_NEAR(c->baselineM(), 386.14 / 718.856, 1e-9);
    EXPECT_NEAR(c->K1.at<double>(1, 2), 185.22, 1e-9);
}

TEST(DatasetCalibration, SwappedOrUnrectifiedProjectionsAreRefusedByName) {
    const std::string swapped = "P_rect_02: " + projection(721.5, 609.5, 172.8, -339.5) + "\nP_rect_03: " + projection(721.5, 609.5, 172.8, 44.86) + "\n";
    auto a = loadCalibration(writeFile("swapped.txt", swapped), {1242, 375});
    ASSERT_FALSE(a.isOk());
    EXPECT_NE(a.error().find("P_rect_03 is not to the right of P_rect_02"), std::string::npos) << a.error();
    const std::string differing = "P_rect_02: " + projection(721.5, 609.5, 172.8, 44.86) + "\nP_rect_03: " + projection(700, 609.5, 172.8, -339.5) + "\n";
    auto b = loadCalibration(writeFile("differing.txt", differing), {1242, 375});
    ASSERT_FALSE(b.isOk());
    EXPECT_NE(b.error().find("not a rectified pair"), std::string::npos) << b.error();
    auto c = loadCalibration(writeFile("short.txt", "P_rect_02: 1 2 3\nP_rect_03: " + projection(721.5, 609.5, 172.8, 44.86) + "\n"), {1242, 375});
    ASSERT_FALSE(c.isOk());
    EXPECT_NE(c.error().find("P_rect_02 must hold 12 numbers, found 3"), std::string::npos) << c.error();
}

TEST(DatasetCalibration, MiddleburyDisparityOffsetBecomesZeroAfterRectification) {
    // Middlebury 2014: the right principal point sits doffs px further right, Z = B f / (d + doffs).
    const double f = 1758.23, cx0 = 953.34, doffs = 106.5, baselineMm = 97.99;
    std::ostringstream text;
    text << "cam0=[" << f << " 0 " << cx0 << "; 0 " << f << " 552.29; 0 0 1]\ncam1=[" << f << " 0 " << cx0 + doffs << "; 0 " << f
         << " 552.29; 0 0 1]\ndoffs=" << doffs << "\nbaseline=" << baselineMm << "\nwidth=1920\nheight=1080\nndisp=290\nvmin=33\nvmax=264\n";
    auto c = loadCalibration(writeFile("calib.txt", text.str()));
    ASSERT_TRUE(c.isOk()) << c.error();
    EXPECT_EQ(c->imageSize, cv::Size(1920, 1080));
    EXPECT_NEAR(c->baselineM(), baselineMm / 1000, 1e-12);
    Rectifier r;
    ASSERT_TRUE(r.configure(*c, {}).isOk());
    // A point 3 m ahead: its Middlebury disparity is B f / Z - doffs; after rectification Parallax's f' B / d' gives Z back.
    const double z = 3.0, xLeft = cx0 + 40, xRight = xLeft - (baselineMm / 1000 * f / z - doffs);
    std::vector<cv::Point2f> left{{static_cast<float>(xLeft), 600.f}}, right{{static_cast<float>(xRight), 600.f}}, l2, r2;
    cv::undistortPoints(left, l2, c->K1, c->D1, r.Rrect(0), r.P(0));
    cv::undistortPoints(right, r2, c->K2, c->D2, r.Rrect(1), r.P(1));
    EXPECT_NEAR(r.focalPx() * r.baselineM() / (l2[0].x - r2[0].x), z, 1e-3);
}
