#include "reference_matcher.hpp"

#include <bit>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <vector>

#include "stereo/disparity.hpp"

namespace parallax::test {
namespace {

int pixel(const cv::Mat& m, int x, int y) { return m.depth() == CV_8U ? m.at<std::uint8_t>(y, x) : m.at<std::uint16_t>(y, x); }

struct Census128 {
    std::uint64_t lo = 0, hi = 0;
};

std::vector<Census128> census(const cv::Mat& img, int r) {
    std::vector<Census128> out(img.total());
    for (int y = r; y < img.rows - r; ++y)
        for (int x = r; x < img.cols - r; ++x) {
            Census128 c;
            int n = 0;
            for (int dy = -r; dy <= r; ++dy)
                for (int dx = -r; dx <= r; ++dx) {
                    if (dx == 0 && dy == 0) continue;
                    if (pixel(img, x + dx, y + dy) < pixel(img, x, y)) (n < 64 ? c.lo : c.hi) |= std::uint64_t{1} << (n % 64);
                    ++n;
                }
            out[static_cast<std::size_t>(y) * img.cols + x] = c;
        }
    return out;
}

}  // namespace

cv::Mat referenceDisparity(const cv::Mat& left, const cv::Mat& right, const ReferenceSettings& s) {
    const int w = left.cols, h = left.rows, r = s.window / 2;
    const int rc = s.cost == ReferenceCost::Census ? s.censusWindow / 2 : 0;
    const int margin = r + rc;
    const int D = s.numDisparities, dmin = s.minDisparity, dmax = dmin + D - 1;
    const int full = margin + std::max(0, dmax);
    const int xs = s.refine.partialLeftBorder ? margin + std::max(0, dmin) : full, xe = w - 1 - margin + std::min(0, dmin);
    // Disparities searched at x: all, or (partial left border) those whose right window stays inside.
    auto limit = [&](int x) { return std::min(D, x - margin - dmin + 1); };
    cv::Mat out(left.size(), CV_16S, cv::Scalar(stereo::kInvalidDisparity));
    if (xs > xe || margin > h - 1 - margin) return out;
    std::vector<Census128> cl, cr;
    if (s.cost == ReferenceCost::Census) {
        cl = census(left, rc);
        cr = census(right, rc);
    }
    // 8-bit SAD drops low bits of |L - R| for windows over 15 so sums fit 16 bits (stereo::local::sadShift).
    int shift = 0;
    if (s.cost == ReferenceCost::Sad && left.depth() == CV_8U)
        while (s.window * s.window * (255 >> shift) > 0xFFFF) ++shift;
    auto raw = [&](int x, int y, int d) -> long long {
        if (s.cost == ReferenceCost::Sad) return std::abs(pixel(left, x, y) - pixel(right, x - d, y)) >> shift;
        const Census128& a = cl[static_cast<std::size_t>(y) * w + x];
        const Census128& b = cr[static_cast<std::size_t>(y) * w + x - d];
        return std::popcount(a.lo ^ b.lo) + std::popcount(a.hi ^ b.hi);
    };
    std::vector<long long> cost(static_cast<std::size_t>(w) * D);
    for (int y = margin; y <= h - 1 - margin; ++y) {
        for (int x = xs; x <= xe; ++x)
            for (int k = 0; k < limit(x); ++k) {
                long long sum = 0;
                for (int dy = -r; dy <= r; ++dy)
                    for (int dx = -r; dx <= r; ++dx) sum += raw(x + dx, y + dy, dmin + k);
                cost[static_cast<std::size_t>(x) * D + k] = sum;
            }
        // Right-view winner of each right pixel: first smallest cost over the left pixels that see it.
        std::vector<long long> rightCost(static_cast<std::size_t>(w), std::numeric_limits<long long>::max());
        std::vector<int> rightK(static_cast<std::size_t>(w), -1);
        for (int x = xs; x <= xe; ++x)
            for (int k = 0; k < limit(x); ++k) {
                const int xr = x - dmin - k;
                const long long c = cost[static_cast<std::size_t>(x) * D + k];
                if (c < rightCost[static_cast<std::size_t>(xr)] || (c == rightCost[static_cast<std::size_t>(xr)] && k < rightK[static_cast<std::size_t>(xr)])) {
                    rightCost[static_cast<std::size_t>(xr)] = c;
                    rightK[static_cast<std::size_t>(xr)] = k;
                }
            }
        for (int x = xs; x <= xe; ++x) {
            const long long* c = &cost[static_cast<std::size_t>(x) * D];
            const int n = limit(x);
            int best = 0;
            for (int k = 1; k < n; ++k)
                if (c[k] < c[best]) best = k;
            bool valid = true;
            if (s.refine.uniqueness > 0)
                for (int k = 0; k < n; ++k)
                    if (std::abs(k - best) > 1 && c[k] * (100 - s.refine.uniqueness) < c[best] * 100) valid = false;
            if (s.refine.textureThreshold > 0) {
                long long texture = 0;
                for (int dy = -r; dy <= r; ++dy)
                    for (int dx = -r; dx <= r; ++dx) {
                        const int xx = x + dx, yy = y + dy;
                        if (xx + 1 < w) texture += std::abs(pixel(left, xx + 1, yy) - pixel(left, xx, yy));
                    }
                if (texture < s.refine.textureThreshold) valid = false;
            }
            if (s.refine.lrCheck >= 0 && std::abs(rightK[static_cast<std::size_t>(x - dmin - best)] - best) > s.refine.lrCheck) valid = false;
            if (!valid) continue;
            double d = (dmin + best) * 16.0;
            if (s.refine.subpixel && best > 0 && best < n - 1) {
                const long long cm = c[best - 1], cp = c[best + 1], denom = cm + cp - 2 * c[best];
                if (denom > 0) {
                    // offset in 1/16 px = 8 (cm - cp) / denom, rounded half away from zero
                    const long long num = 8 * (cm - cp);
                    const long long q = (std::llabs(num) * 2 + denom) / (2 * denom);
                    d += static_cast<double>(num < 0 ? -q : q);
                }
            }
            out.at<std::int16_t>(y, x) = static_cast<std::int16_t>(d);
        }
    }
    return out;
}

}  // namespace parallax::test
