#pragma once
/// Plain scalar reference of the SAD and census/SHD matchers: the definition the fast kernels must
/// reproduce bit for bit. Brute force on purpose: direct window sums, no running sums, no SIMD.
#include <opencv2/core/mat.hpp>

#include "stereo/stereo_params.hpp"

namespace parallax::test {

enum class ReferenceCost { Sad, Census };

struct ReferenceSettings {
    ReferenceCost cost = ReferenceCost::Sad;
    int window = 7;         ///< SAD window or SHD window (side)
    int censusWindow = 7;   ///< census only
    int minDisparity = 0;
    int numDisparities = 16;
    stereo::RefineParams refine;
};

/// left/right: CV_8UC1 or CV_16UC1 (census: after any pre-opening). Returns CV_16S, 1/16 px,
/// stereo::kInvalidDisparity where invalid.
cv::Mat referenceDisparity(const cv::Mat& left, const cv::Mat& right, const ReferenceSettings& s);

/// The semi-global matcher's definition (stereo/sgm/sgm_kernels.hpp), by the textbook recurrence: every path
/// direction on its own over the whole band, costs recomputed, no padding, no 16-bit storage.
struct SgmReferenceSettings {
    int censusWindow = 7;
    int minDisparity = 0;
    int numDisparities = 16;
    int paths = 5;
    int p1 = 10, p2 = 120;
    bool p2Adaptive = true;
    stereo::RefineParams refine;
    int subpixelP1Share = 0;  ///< sgm.subpixel_p1_share, %
    bool lrFromWinners = false;  ///< sgm.lr_from_winners
};
cv::Mat referenceSgm(const cv::Mat& left, const cv::Mat& right, const SgmReferenceSettings& s);

}  // namespace parallax::test
