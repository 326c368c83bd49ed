#pragma once
/// Stereo calibration: intrinsics, distortion and the pose of the right camera relative to the
/// left (X_right = R * X_left + T, metres), as OpenCV's stereoCalibrate defines them.
#include <string>

#include <opencv2/core/mat.hpp>

#include "base/status.hpp"

namespace parallax::calib {

/// Largest image side accepted anywhere (calibrations, sources): 16384 px, beyond any stereo camera.
inline constexpr int kMaxImageSide = 16384;

struct StereoCalibration {
    cv::Size imageSize;
    cv::Mat K1, D1, K2, D2;  ///< 3x3 camera matrices and distortion (CV_64F)
    cv::Mat R, T;            ///< 3x3 and 3x1 (CV_64F)
    std::string origin;      ///< where it was read from, for messages

    /// True when both views are already rectified: no distortion, R = I, equal camera matrices, T along x.
    bool isRectified() const;
    double baselineM() const;  ///< |T|
    Status check() const;      ///< sizes and finiteness; names the bad field
};

/// Reads a calibration, detecting the format:
///  - OpenCV FileStorage YAML/XML with K1 D1 K2 D2 R T (or M1/M2) and image_width/image_height (or image_size);
///  - the same with focal_px, baseline_m, cx, cy for already-rectified input;
///  - a Kalibr camchain YAML (cam0/cam1, pinhole + radtan, cam1.T_cn_cnm1);
///  - "CAM0_SENSOR_YAML,CAM1_SENSOR_YAML": a pair of EuRoC sensor.yaml files (T_BS extrinsics).
Result<StereoCalibration> loadCalibration(const std::string& path);
Result<StereoCalibration> loadEurocCalibration(const std::string& cam0Yaml, const std::string& cam1Yaml);
/// Writes the OpenCV FileStorage form (YAML or XML by extension).
Status saveCalibration(const StereoCalibration& calib, const std::string& path);

/// Calibration of an already-rectified pair: focal length and principal point in px, baseline in m.
StereoCalibration rectifiedCalibration(cv::Size size, double focalPx, double baselineM, double cx, double cy);

}  // namespace parallax::calib
