#pragma once
#include <opencv2/core/mat.hpp>

#include "stereo/disparity.hpp"

namespace parallax::stereo {

/// BGR picture of a disparity map for people: TURBO colormap over [minDisparity, minDisparity +
/// numDisparities), near = warm; invalid pixels black.
cv::Mat colorizeDisparity(const DisparityMap& d);

}  // namespace parallax::stereo
