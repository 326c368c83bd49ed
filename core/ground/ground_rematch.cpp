#include "ground/ground_rematch.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "stereo/local/local_kernels.hpp"

namespace parallax::ground {
namespace {

/// The census strings and the sum window of the census matcher's defaults (census.window 9, shd.window 11).
constexpr int kCensusRadius = 4, kSumRadius = 5;
/// Offsets from the ground tried (px), the ones that count as the ground, and how far another must be to compete.
constexpr int kSearchPx = 6, kGroundOffsetPx = 2, kDistinctPx = 3;
constexpr int kOffsets = 2 * kSearchPx + 1;

/// The integer nearest v (halves up), without a library call per pixel; far beyond any image (never tested) clamped.
int nearestInt(double v) {
    const double up = std::clamp(v, -1e6, 1e6) + 0.5;
    const int i = static_cast<int>(up);
    return i - (up < i);
}

/// Census strings of a view extended by its border pixels (so that the rows and columns nearest the border have
/// strings too; the matcher leaves them out), from output row rowBegin on: planes of the padded view, kCensusPad
/// pixels on each side.
constexpr int kCensusPad = kCensusRadius;
struct CensusPlanes {
    std::vector<std::uint16_t> planes;
    std::size_t planeSize = 0;
    int stride = 0, words = 0;
    /// Plane 0 at pixel (x, y) of the view.
    const std::uint16_t* at(int y, int x) const {
        return planes.data() + static_cast<std::size_t>(y + kCensusPad) * stride + (x + kCensusPad);
    }
};

CensusPlanes censusPlanes(const cv::Mat& gray, int rowBegin) {
    cv::Mat padded, wide;
    cv::copyMakeBorder(gray, padded, kCensusPad, kCensusPad, kCensusPad, kCensusPad, cv::BORDER_REPLICATE);
    padded.convertTo(wide, CV_16U);
    CensusPlanes c;
    c.words = stereo::local::censusWordCount(kCensusRadius);
    c.stride = wide.cols;
    c.planeSize = static_cast<std::size_t>(wide.cols) * wide.rows;
    c.planes.assign(c.planeSize * c.words, 0);
    stereo::local::censusTransform(wide.ptr<std::uint16_t>(0), wide.step1(), wide.cols, wide.rows, kCensusRadius, c.planes.data(),
                                   c.planeSize, rowBegin + kCensusPad, wide.rows);
    return c;
}

}  // namespace

Rematch rematchGround(const cv::Mat& leftGray, const cv::Mat& rightGray, const RoadProfile& profile, double tOf, int maxDisparity,
                      double baselineM, const GroundParams& params, cv::Mat& disparity, cv::Mat& valid) {
    Rematch result;
    const int width = leftGray.cols, height = leftGray.rows;
    if (width <= 2 * kSumRadius || height <= 2 * kSumRadius || !(profile.s1 > 0) || !std::isfinite(profile.s1) ||
        !std::isfinite(profile.s0) || !std::isfinite(profile.s2) || !std::isfinite(profile.x0))
        return result;
    const double nearest = std::max(tOf, 1.0);
    // The first row whose ground, at either end of the row, is near enough to be judged; the sums reach kSumRadius above it.
    int firstRow = height;
    for (int y = 0; y < height; ++y)
        if (std::max(profile.at(y, 0), profile.at(y, width - 1)) >= nearest) {
            firstRow = y;
            break;
        }
    if (firstRow >= height) return result;
    const int top = std::max(0, firstRow - kSumRadius);  // first row of the cost planes
    const int rows = height - top;

    const CensusPlanes left = censusPlanes(leftGray, top), right = censusPlanes(rightGray, top);

    result.matched = cv::Mat(height, width, CV_8U, cv::Scalar(0));
    // cost: per pixel, the Hamming distance at one ground offset; a right pixel outside the view costs every bit, so
    // a window that needs it never wins. The windows are cut at the image's border (a constant 0 beyond it): each
    // pixel's windows cover the same pixels at every offset, so their sums compare as they are, and the bottom rows,
    // which the matcher's window cannot reach, are judged too.
    constexpr std::uint16_t kMissing = 80;
    const cv::Size window(2 * kSumRadius + 1, 2 * kSumRadius + 1);
    // Each row's runs of columns whose ground disparity rounds alike (one run unless the camera rolls).
    struct Run {
        int from, to, shift;
    };
    std::vector<std::vector<Run>> runs(static_cast<std::size_t>(rows));
    for (int r = 0; r < rows; ++r)
        for (int x = 0; x < width;) {
            const int g = nearestInt(profile.at(top + r, x));
            int end = x + 1;
            while (end < width && nearestInt(profile.at(top + r, end)) == g) ++end;
            runs[static_cast<std::size_t>(r)].push_back({x, end, g});
            x = end;
        }
    std::array<cv::Mat, kOffsets> sums, costs;
    for (cv::Mat& c : costs) c.create(rows, width, CV_16U);
    // Row by row, every offset: the row's census strings stay in the cache.
    for (int r = 0; r < rows; ++r) {
        const int y = top + r;
        for (int k = 0; k < kOffsets; ++k) {
            const int offset = k - kSearchPx;
            std::uint16_t* out = costs[k].ptr<std::uint16_t>(r);
            for (const Run& run : runs[static_cast<std::size_t>(r)]) {
                const int g = run.shift + offset;
                // Inside the right view: 0 <= x - g < width.
                const int from = std::clamp(g, run.from, run.to), to = std::clamp(width + g, from, run.to);
                std::fill(out + run.from, out + from, kMissing);
                if (to > from)
                    stereo::local::censusHamming(left.at(y, from), right.at(y, from - g), left.planeSize, left.words, to - from,
                                                 out + from);
                std::fill(out + to, out + run.to, kMissing);
            }
        }
    }
    for (int k = 0; k < kOffsets; ++k)
        cv::boxFilter(costs[k], sums[k], CV_16U, window, {-1, -1}, false, cv::BORDER_CONSTANT);  // at most 121 x 80 bits

    for (int y = firstRow; y < height; ++y) {
        const int r = y - top;
        float* d = disparity.ptr<float>(y);
        std::uint8_t* m = valid.ptr<std::uint8_t>(y);
        for (int x = 0; x < width; ++x) {
            if (m[x]) continue;
            const double ground = profile.at(y, x);
            // The window's right pixels must lie inside the view for every offset tried (nearer the left border the
            // right camera does not see the ground the left one does, and a window cut there would favour the offsets
            // that lose fewer of its pixels).
            if (!(ground >= nearest) || ground + kSearchPx > maxDisparity || x - kSumRadius - ground - kSearchPx < 0) continue;
            ++result.tested;
            std::array<float, kOffsets> s;
            int best = 0;
            for (int k = 0; k < kOffsets; ++k) {
                s[k] = sums[k].at<std::uint16_t>(r, x);
                if (s[k] < s[best]) best = k;
            }
            if (std::abs(best - kSearchPx) > kGroundOffsetPx) continue;
            // Rivals: every offset kDistinctPx or more away, and every one the road band leaves out (far off, a
            // fraction of a pixel above the ground is already an obstacle: the ground must beat that too).
            float rival = std::numeric_limits<float>::infinity();
            for (int k = 0; k < kOffsets; ++k)
                if (std::abs(k - best) >= kDistinctPx ||
                    (k != best && !withinRoadBand(profile, y, x, ground + (k - kSearchPx), baselineM, params)))
                    rival = std::min(rival, s[k]);
            if (!(s[best] * 100 < params.rematchDistinctPct * rival)) continue;
            const float below = s[best - 1], above = s[best + 1], curve = below - 2 * s[best] + above;
            const float step = curve > 0 ? std::clamp(0.5f * (below - above) / curve, -0.5f, 0.5f) : 0.0f;
            const double found = ground + (best - kSearchPx) + step;
            if (!withinRoadBand(profile, y, x, found, baselineM, params)) continue;
            d[x] = static_cast<float>(found);
            m[x] = 255;  // the validity masks hold 255 (DisparityMap::valid)
            result.matched.at<std::uint8_t>(y, x) = 255;
            ++result.accepted;
        }
    }
    return result;
}

}  // namespace parallax::ground
