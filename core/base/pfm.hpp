#pragma once
/// PFM (portable float map) as Middlebury uses it: single channel "Pf", little-endian (negative
/// scale), rows stored bottom-to-top, +inf for unknown disparity.
#include <string>

#include <opencv2/core/mat.hpp>

#include "base/status.hpp"

namespace parallax {

Status writePfm(const std::string& path, const cv::Mat& image);  ///< CV_32FC1
Result<cv::Mat> readPfm(const std::string& path);                ///< CV_32FC1, top row first

}  // namespace parallax
