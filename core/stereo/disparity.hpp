#pragma once
/// The engine's disparity representation, shared by every matcher.
#include <cstdint>
#include <limits>

#include <opencv2/core/mat.hpp>

namespace parallax::stereo {

/// Fixed point: disparity16 = round(d * 16). Left-view disparity d: left (x, y) matches right (x - d, y).
inline constexpr int kDisparityScale = 16;
/// The one invalid value in disparity16 (also marked 0 in the validity mask).
inline constexpr std::int16_t kInvalidDisparity = std::numeric_limits<std::int16_t>::min();

/// The winner's refinements shared by Parallax's matchers (local and semi-global) and their references.
/// Uniqueness: the best cost must beat the second best (outside k-1..k+1) by `percent`: second * (100 - percent) >= best * 100.
inline bool passesUniqueness(std::uint64_t second, std::uint64_t best, int percent) {
    return second * static_cast<std::uint64_t>(100 - percent) >= best * 100u;
}
/// Flat costs (refine.flat_cost_share): the best of `count` costs summing to `sum` must lie below `percent` of their mean,
/// best * 100 * count < percent * sum; a window whose costs are all 0 (a flat, noiseless patch) passes.
inline bool hasDistinctMinimum(std::uint64_t best, std::uint64_t sum, int count, int percent) {
    return percent <= 0 || sum == 0 || best * 100u * static_cast<std::uint64_t>(count) < static_cast<std::uint64_t>(percent) * sum;
}
/// Subpixel disparity in 1/16 px: the parabola through the costs at k - 1, k, k + 1 around the integer disparity d,
/// offset (cm - cp) / (2 (cm + cp - 2 c0)) px, rounded half away from zero; d itself when the costs are flat.
inline int subpixelDisparity16(int d, long long cm, long long c0, long long cp) {
    int d16 = d * kDisparityScale;
    const long long denom = cm + cp - 2 * c0;
    if (denom > 0) {
        const long long num = (cm - cp) * (kDisparityScale / 2);
        const long long q = ((num < 0 ? -num : num) * 2 + denom) / (2 * denom);
        d16 += static_cast<int>(num < 0 ? -q : q);
    }
    return d16;
}

/// The left-right check's second chance (refine.lr_subpixel_neighbour): the disparity index next to the winner k on the
/// side the subpixel refinement moved it to (d16 against the integer disparity d; k itself when it did not move). With
/// it a pixel passes when the right view agrees at either of the two right pixels its refined disparity lies between,
/// as StereoSGBM's disp12MaxDiff does.
inline int subpixelNeighbour(int k, int d, int d16) {
    if (d16 > d * kDisparityScale) return k + 1;
    if (d16 < d * kDisparityScale) return k - 1;
    return k;
}

struct DisparityMap {
    cv::Mat disparity16;  ///< CV_16S, 1/16 px; kInvalidDisparity where invalid
    cv::Mat valid;        ///< CV_8U, 255 where disparity16 is valid
    int minDisparity = 0;
    int numDisparities = 0;

    /// Disparity in px as float, +inf where invalid (the Middlebury PFM convention).
    cv::Mat toFloat() const;
    /// 16-bit PNG encoding: d * 16, 0 where invalid (and for d <= 0).
    cv::Mat toPng16() const;
    /// From float px and a mask (non-zero = valid), rounded to 1/16 px.
    static DisparityMap fromFloat(const cv::Mat& disparity, const cv::Mat& valid, int minDisparity, int numDisparities);
};

/// Drops the disparities that see the vehicle's own parts (calib/self_mask.hpp): a left pixel inside the left view's
/// mask, and one whose match (x - d, to the nearest pixel) lies inside the right view's. Either mask may be empty;
/// both are CV_8U of the map's size, non-zero = the vehicle. Returns the count dropped.
int rejectSelfOccluded(DisparityMap& map, const cv::Mat& leftMask, const cv::Mat& rightMask);

}  // namespace parallax::stereo
