#pragma once
/// The scores as pictures (`parallax-cli eval --images`): where a matcher's disparity is wrong or missing, and where
/// the pipeline's classes differ from the truth's. BGR, the size of the truth; pixels without truth show the left
/// image, dimmed. Green is always "right", blue always "nothing there".
#include <opencv2/core/mat.hpp>

namespace parallax::eval {

/// Disparity against its ground truth (both CV_32FC1 px, non-finite = none): green within 2 px (kBadThresholds[2]),
/// red wrong by more, blue where the matcher gave none.
cv::Mat disparityErrorImage(const cv::Mat& disparity, const cv::Mat& groundTruth, const cv::Mat& leftGrey);

/// The picture of scoreClasses: over truth road, green where classed road, yellow where classed obstacle, blue where
/// left unclassed; over truth obstacle, teal where classed obstacle, red where classed road (what the sectors would
/// miss), magenta where left unclassed.
cv::Mat classErrorImage(const cv::Mat& predicted, const cv::Mat& truth, const cv::Mat& leftGrey);

}  // namespace parallax::eval
