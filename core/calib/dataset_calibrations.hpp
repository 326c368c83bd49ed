#pragma once
/// The plain-text calibrations that public stereo datasets ship (not YAML): KITTI's raw
/// calib_cam_to_cam.txt (P_rect_0x), KITTI odometry's calib.txt (P0..P3), the Karlsruhe sequences'
/// calib.txt (P1_roi/P2_roi with roi) and Middlebury 2014's calib.txt (cam0, cam1, doffs, baseline).
/// All describe rectified pairs. Some give no image size: the caller passes the size its source delivers.
#include <optional>
#include <string>

#include "calib/calibration.hpp"

namespace parallax::calib {

enum class DatasetFormat { KittiCamToCam, KittiOdometry, Karlsruhe, Middlebury2014 };

/// Which dataset format `text` is; nullopt when it is none of them (YAML, XML, anything else).
std::optional<DatasetFormat> detectDatasetFormat(const std::string& text);

/// Reads `text` (the content of `path`) in `format`. `imageSize` is used where the file gives none
/// (KITTI without S_rect, odometry); without it such a file is an error that says how to supply it.
Result<StereoCalibration> readDatasetCalibration(DatasetFormat format, const std::string& text, const std::string& path, cv::Size imageSize);

}  // namespace parallax::calib
