#pragma once
/// Matcher: computes a DisparityMap from a rectified 8-bit grey pair. Implementations are
/// created from the registry's params; a new algorithm is one more case in createMatcher().
#include <memory>
#include <string>

#include "base/status.hpp"
#include "stereo/disparity.hpp"
#include "stereo/stereo_params.hpp"

namespace parallax::stereo {

class Matcher {
public:
    virtual ~Matcher() = default;
    virtual std::string name() const = 0;
    /// left/right: rectified CV_8UC1 of equal size.
    virtual Status compute(const cv::Mat& left, const cv::Mat& right, DisparityMap& out) = 0;
};

Result<std::unique_ptr<Matcher>> createMatcher(const StereoParams& stereo, const BmParams& bm, const SgbmParams& sgbm);

/// Converts any source image (8/16-bit, grey/BGR) to the 8-bit grey the matchers take. 16-bit
/// images are scaled by their bit depth (10, 12 or 16 bits, judged from the largest value).
cv::Mat toGray8(const cv::Mat& image);

}  // namespace parallax::stereo
