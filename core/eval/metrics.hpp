#pragma once
/// Disparity accuracy against ground truth. Pixels without ground truth are ignored; output pixels
/// without a disparity count as errors in the bad-pixel rates (and are reported as `invalid`); the
/// error measures (MAE, RMSE, BMPRE, depth metrics) use pixels where both are known.
#include <array>
#include <cmath>
#include <cstdint>
#include <string>

#include <opencv2/core/mat.hpp>

namespace parallax::eval {

inline constexpr std::array<double, 4> kBadThresholds = {0.5, 1.0, 2.0, 4.0};

struct Metrics {
    long long gtPixels = 0;     ///< pixels with ground truth
    long long validPixels = 0;  ///< of those, pixels where the output has a disparity
    double density = 0;         ///< validPixels / gtPixels
    double invalid = 0;         ///< 1 - density
    std::array<double, 4> bad{};         ///< fraction of gtPixels wrong by more than kBadThresholds (invalid = wrong)
    bool hasNonOccluded = false;
    std::array<double, 4> badNonOccluded{};  ///< the same over the non-occluded mask
    double bmpreDelta = 2.0;
    double bmpre = 0;          ///< sum over valid pixels with error > delta of error / true disparity (the design's BMPRE)
    double bmprePerPixel = 0;  ///< bmpre / validPixels
    double mae = 0, rmse = 0;  ///< px
    // Depth metrics on z = 1 / d (units of f * B): scale-free ones are directly comparable with the literature.
    double absRel = 0, sqRel = 0, rmseLog = 0;
    double delta1 = 0, delta2 = 0, delta3 = 0;  ///< fraction with max(z/z*, z*/z) < 1.25, 1.25^2, 1.25^3
};

/// disparity: CV_32FC1 px, non-finite = no disparity. groundTruth: CV_32FC1, non-finite = unknown.
/// nonOccluded: optional CV_8U mask (non-zero = evaluate).
Metrics evaluate(const cv::Mat& disparity, const cv::Mat& groundTruth, const cv::Mat& nonOccluded = {}, double bmpreDelta = 2.0);

/// Left-right consistency without ground truth: a left pixel x with disparity d is consistent when the right view's
/// disparity at x - d (rounded) is within `tolerancePx` of d. The right view's disparity is given mirrored, as a matcher
/// computes it on the mirrored pair (left' = flip(right), right' = flip(left)): its pixel x' is the right view's
/// W - 1 - x'. Both CV_32FC1 px (DisparityMap::toFloat), non-finite = no disparity (zero and negative disparities are
/// valid: a negative minimum disparity). Pixels whose match falls outside the image are
/// not checked; a checked pixel whose right disparity is missing is inconsistent.
struct LeftRightConsistency {
    std::int64_t checked = 0, consistent = 0;
    double rate() const { return checked > 0 ? static_cast<double>(consistent) / static_cast<double>(checked) : std::nan(""); }
};
LeftRightConsistency leftRightConsistency(const cv::Mat& leftPx, const cv::Mat& mirroredRightPx, double tolerancePx = 1.0);

/// One JSON object with every field (keys as in the struct, snake_case).
std::string toJson(const Metrics& m);

}  // namespace parallax::eval
