#pragma once
/// Ground-truth disparity in the encodings of the public benchmarks, read into one form:
/// CV_32FC1 in px, +inf where unknown.
#include <string>

#include <opencv2/core/mat.hpp>

#include "base/status.hpp"

namespace parallax::eval {

/// PFM: values as stored, inf (or non-finite) = unknown. PNG/PGM: disparity = value / scale, 0 = unknown
/// (Middlebury 2001/2003: Tsukuba 16, Venus 8, quarter-size 2003 scenes 4; KITTI 16-bit: 256). scale 0 means
/// "not given": PFM needs none, a PNG/PGM is refused without one (a guessed scale gives plausible wrong numbers);
/// a NaN, infinite or negative scale is refused.
Result<cv::Mat> readGroundTruth(const std::string& path, double scale = 0);

/// Occlusion mask: non-zero = evaluate (non-occluded). Must match the ground truth's size.
Result<cv::Mat> readMask(const std::string& path);

}  // namespace parallax::eval
