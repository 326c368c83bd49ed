#pragma once
/// Point clouds of a frame for the 3D view and for export: the valid 3D points of the disparity, coloured
/// by image intensity or by depth, voxel-downsampled through PCL so the view stays interactive. The header
/// names no PCL type (PCL's headers cost seconds per translation unit): only cloud.cpp includes them.
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "base/status.hpp"

namespace parallax::cloud {

struct ColoredPoint {
    float x = 0, y = 0, z = 0;  ///< metres, camera frame (x right, y down, z forward)
    std::uint8_t r = 0, g = 0, b = 0;
};

enum class ColorBy { Intensity, Depth };

struct CloudOptions {
    ColorBy colorBy = ColorBy::Intensity;
    float voxelLeafM = 0.05f;  ///< edge of the downsampling voxel; 0 keeps every point
    float maxRangeM = 30.0f;   ///< points farther than this (Euclidean) are left out
};

/// Builds the cloud from a CV_32FC3 point image (metres; non-finite or |z| >= 10000 = missing, as
/// reprojectImageTo3D marks them) and the rectified image (CV_8UC1 or CV_8UC3; CV_16U is scaled) of the same size.
std::vector<ColoredPoint> buildCloud(const cv::Mat& points, const cv::Mat& image, const CloudOptions& options);

/// BGR of the depth colormap used for ColorBy::Depth (TURBO, near = warm) at `rangeM` of `maxRangeM`.
cv::Vec3b depthColor(float rangeM, float maxRangeM);

/// Writes the cloud as binary PCD (.pcd) or PLY (.ply), chosen by the extension.
Status saveCloud(const std::vector<ColoredPoint>& cloud, const std::string& path);

}  // namespace parallax::cloud
