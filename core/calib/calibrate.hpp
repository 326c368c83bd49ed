#pragma once
/// Stereo calibration from chessboard image pairs (OpenCV findChessboardCorners + stereoCalibrate).
#include <string>
#include <utility>
#include <vector>

#include "calib/calibration.hpp"

namespace parallax::calib {

struct ChessboardSpec {
    cv::Size innerCorners{9, 6};
    double squareSizeM = 1.0;  ///< side of one square; the unit of T follows it
};

struct CalibrationReport {
    StereoCalibration calibration;
    double rmsStereo = 0;       ///< px, stereoCalibrate reprojection RMS
    double rmsLeft = 0, rmsRight = 0;
    int pairsUsed = 0;
    std::vector<std::string> skipped;  ///< pairs where the board was not found in both views, with the reason
};

/// Needs at least 3 pairs where the board is found in both images.
Result<CalibrationReport> calibrateStereo(const std::vector<std::pair<std::string, std::string>>& pairs, const ChessboardSpec& board);

/// Reads an OpenCV image-list file (stereo_calib.xml: left, right, left, right, ...); relative names
/// are resolved against the list's folder.
Result<std::vector<std::pair<std::string, std::string>>> readImageList(const std::string& path);

}  // namespace parallax::calib
