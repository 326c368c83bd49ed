#pragma once
/// Rectifier: undistortion + rectification maps and the reprojection matrix Q, rebuilt only when the
/// calibration or the crop changes. For already-rectified calibrations the maps are skipped and
/// frames pass through unchanged (bit-exact).
#include <opencv2/core/mat.hpp>

#include "calib/calibration.hpp"
#include "calib/rectify_params.hpp"

namespace parallax::calib {

class Rectifier {
public:
    /// Builds maps and Q. Fails on an invalid calibration; the previous state stays in force.
    Status configure(const StereoCalibration& calib, const RectifyParams& params);
    bool configured() const { return !m_Q.empty(); }

    /// Rectifies both views; a view whose size differs from the calibration is an error naming both sizes.
    Status rectify(const cv::Mat& left, const cv::Mat& right, cv::Mat& outLeft, cv::Mat& outRight) const;

    /// 4x4 reprojection matrix (OpenCV convention, CV_64F): [x y d 1] -> [X Y Z W].
    const cv::Mat& Q() const { return m_Q; }
    double focalPx() const { return m_Q.empty() ? 0 : m_Q.at<double>(2, 3); }
    double baselineM() const { return m_Q.empty() ? 0 : 1.0 / m_Q.at<double>(3, 2); }
    cv::Point2d principalPoint() const { return m_Q.empty() ? cv::Point2d() : cv::Point2d(-m_Q.at<double>(0, 3), -m_Q.at<double>(1, 3)); }
    bool passThrough() const { return m_passThrough; }
    cv::Size imageSize() const { return m_size; }
    /// Rectification maps (CV_32FC1: source x and y for each rectified pixel); empty in pass-through.
    const cv::Mat& mapX(int view) const { return view == 0 ? m_map1x : m_map2x; }
    const cv::Mat& mapY(int view) const { return view == 0 ? m_map1y : m_map2y; }
    /// The calibration's self mask in the rectified views (CV_8U, 255 = the vehicle); empty where that view has none.
    const cv::Mat& selfMask(int view) const { return view == 0 ? m_selfMaskLeft : m_selfMaskRight; }
    /// Where a point of a rectified view comes from in its raw image: the maps, interpolated (the point is held inside
    /// the view; the result can lie outside the raw image where the view shows its black border). Itself in pass-through.
    cv::Point2f rawPixelOf(CameraView view, cv::Point2f rectified) const;
    /// Where a raw image point lands in the rectified view (the maps' inverse, solved by cv::undistortPoints).
    cv::Point2f rectifiedPixelOf(CameraView view, cv::Point2f raw) const;
    /// Rectified camera matrices (3x4 projections P1, P2) and rotations R1, R2.
    const cv::Mat& P(int view) const { return view == 0 ? m_P1 : m_P2; }
    const cv::Mat& Rrect(int view) const { return view == 0 ? m_R1 : m_R2; }

private:
    cv::Size m_size;
    bool m_passThrough = false;
    cv::Mat m_map1x, m_map1y, m_map2x, m_map2y;
    cv::Mat m_R1, m_R2, m_P1, m_P2, m_Q;
    cv::Mat m_K1, m_D1, m_K2, m_D2;  ///< the raw cameras, for rectifiedPixelOf
    cv::Mat m_selfMaskLeft, m_selfMaskRight;
};

}  // namespace parallax::calib
