#pragma once
/// Stereo calibration: intrinsics, distortion and the pose of the right camera relative to the
/// left (X_right = R * X_left + T, metres), as OpenCV's stereoCalibrate defines them.
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "base/image_header.hpp"
#include "base/status.hpp"
#include "calib/self_mask.hpp"

namespace parallax::calib {

/// Largest image side accepted anywhere (base/image_header.hpp).
inline constexpr int kMaxImageSide = parallax::kMaxImageSide;

struct StereoCalibration {
    cv::Size imageSize;
    cv::Mat K1, D1, K2, D2;  ///< 3x3 camera matrices and distortion (CV_64F)
    cv::Mat R, T;            ///< 3x3 and 3x1 (CV_64F)
    std::string origin;      ///< where it was read from, for messages
    SelfMask selfMask;       ///< the vehicle's own parts in view (calib/self_mask.hpp); empty: none

    /// True when both views are already rectified: no distortion, R = I, equal camera matrices, T along x.
    bool isRectified() const;
    double baselineM() const;  ///< |T|
    /// Sizes, finiteness and physical sense (every Plausibility::Error of plausibility()), and the self mask's
    /// polygons within the image; names the bad field.
    Status check() const;
    /// Numbers a camera can have but rarely does (a 3 m baseline, a principal point off the image): `run`
    /// prints them as warnings, `export` and `fly` refuse them. Empty when check() fails.
    std::vector<std::string> warnings() const;
};

/// The same cameras: image size, camera matrices, distortion and pose, exactly (not the self mask, not the origin).
bool sameCameras(const StereoCalibration& a, const StereoCalibration& b);
/// sameCameras and the same self mask: the rectifier built from one serves the other.
bool sameCalibration(const StereoCalibration& a, const StereoCalibration& b);

/// Physical sense of a calibration that has the right shapes and finite numbers. Errors are what no horizontal
/// stereo camera has (the right camera on the left, a baseline of 1e30 m, a focal length of 1e-300 px, a
/// principal point far outside the image, a rotation that is not one); warnings what few have.
enum class Plausibility { Error, Warning };
struct CalibrationFinding {
    Plausibility severity;
    std::string message;  ///< names the field and the value, without the file
};
std::vector<CalibrationFinding> plausibility(const StereoCalibration& c);

/// Reads a calibration, detecting the format:
///  - OpenCV FileStorage YAML/XML with K1 D1 K2 D2 R T (or M1/M2) and image_width/image_height (or image_size),
///    and optionally self_mask_left / self_mask_right (calib/self_mask.hpp);
///  - the same with focal_px, baseline_m, cx, cy for already-rectified input;
///  - a Kalibr camchain YAML (cam0/cam1, pinhole + radtan, cam1.T_cn_cnm1);
///  - "CAM0_SENSOR_YAML,CAM1_SENSOR_YAML": a pair of EuRoC sensor.yaml files (T_BS extrinsics);
///  - the text calibrations of KITTI (calib_cam_to_cam P_rect_0x, odometry P0..P3), the Karlsruhe sequences
///    (P1_roi/P2_roi + roi) and Middlebury 2014 (cam0, cam1, doffs, baseline): calib/dataset_calibrations.hpp.
/// `imageSize` is used only by formats that give none (KITTI); the source's size, or empty.
Result<StereoCalibration> loadCalibration(const std::string& path, cv::Size imageSize = {});
Result<StereoCalibration> loadEurocCalibration(const std::string& cam0Yaml, const std::string& cam1Yaml);
/// Writes the OpenCV FileStorage form (YAML or XML by extension), the self mask included.
Status saveCalibration(const StereoCalibration& calib, const std::string& path);

/// Calibration of an already-rectified pair: focal length and principal point in px, baseline in m.
StereoCalibration rectifiedCalibration(cv::Size size, double focalPx, double baselineM, double cx, double cy);

}  // namespace parallax::calib
