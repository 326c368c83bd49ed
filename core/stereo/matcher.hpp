#pragma once
/// Matcher: computes a DisparityMap from a rectified 8-bit grey pair. Implementations are
/// created from the registry's params; a new algorithm is one more case in createMatcher().
#include <memory>
#include <string>

#include "base/status.hpp"
#include "base/thread_pool.hpp"
#include "stereo/disparity.hpp"
#include "stereo/stereo_params.hpp"

namespace parallax::stereo {

class Matcher {
public:
    virtual ~Matcher() = default;
    virtual std::string name() const = 0;
    /// left/right: rectified grey images of equal size, CV_8UC1 or CV_16UC1.
    virtual Status compute(const cv::Mat& left, const cv::Mat& right, DisparityMap& out) = 0;
};

/// The pool splits each frame into row bands for Parallax's own matchers (one caller at a time: the matchers of one
/// pipeline share it, and a pipeline matches one frame at a time). Without one, the matcher makes its own of
/// stereo.threads. OpenCV's matchers use OpenCV's threads.
using SharedPool = std::shared_ptr<ThreadPool>;
Result<std::unique_ptr<Matcher>> createMatcher(const MatcherSettings& settings, SharedPool pool = {});

/// The smallest image the matcher can work on: one window high, and wide enough for the window plus the whole
/// disparity search (a 3x3 image would otherwise "succeed" with every sector seen and free). origin names the
/// calibration or source in the message.
Status checkImageFitsMatcher(cv::Size size, const MatcherSettings& settings, const std::string& origin);
/// The disparities to search for a camera with rectified f B (px m) and images of `size`: what
/// StereoParams::disparitiesFor asks, lowered in steps of 16 (never below stereo.num_disparities) while the
/// image is too narrow for it.
int searchedDisparities(const MatcherSettings& settings, cv::Size size, double focalBaselinePxM);

/// Parallax's own matchers (stereo/local): SAD, and census + SHD.
std::unique_ptr<Matcher> createSadMatcher(const StereoParams& stereo, const SadParams& sad, const RefineParams& refine, SharedPool pool = {});
std::unique_ptr<Matcher> createCensusMatcher(const StereoParams& stereo, const CensusParams& census, const ShdParams& shd,
                                             const RefineParams& refine, SharedPool pool = {});
/// Parallax's semi-global matcher (stereo/sgm) over census costs.
std::unique_ptr<Matcher> createSgmMatcher(const StereoParams& stereo, const CensusParams& census, const SgmParams& sgm, const RefineParams& refine,
                                          SharedPool pool = {});
/// OpenCV's reference matchers.
std::unique_ptr<Matcher> createBmMatcher(const StereoParams& stereo, const BmParams& bm);
std::unique_ptr<Matcher> createSgbmMatcher(const StereoParams& stereo, const SgbmParams& sgbm);

/// Grey at the source's own depth (CV_8UC1 or CV_16UC1), the matchers' input.
cv::Mat toGray(const cv::Mat& image);

/// Converts any source image (8/16-bit, grey/BGR) to the 8-bit grey the matchers take. 16-bit
/// images are scaled by their bit depth (10, 12 or 16 bits, judged from the largest value).
cv::Mat toGray8(const cv::Mat& image);

}  // namespace parallax::stereo
