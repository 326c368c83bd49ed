#include "reference_matcher.hpp"

#include <bit>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <limits>
#include <vector>

#include "stereo/disparity.hpp"
#include "stereo/matcher.hpp"
#include "stereo/sgm/sgm_kernels.hpp"

namespace parallax::test {
namespace {

int pixel(const cv::Mat& m, int x, int y) { return m.depth() == CV_8U ? m.at<std::uint8_t>(y, x) : m.at<std::uint16_t>(y, x); }

/// 255 for 8-bit images; 2^bits - 1 for deeper ones, bits the fewest that hold the pair's largest value (as the
/// matchers judge a 10-, 12- or 16-bit sensor).
int whiteLevel(const cv::Mat& left, const cv::Mat& right) {
    if (left.depth() == CV_8U) return 255;
    int largest = 0;
    for (const cv::Mat* m : {&left, &right})
        for (int y = 0; y < m->rows; ++y)
            for (int x = 0; x < m->cols; ++x) largest = std::max(largest, pixel(*m, x, y));
    int bits = 1;
    while (bits < 16 && largest >= (1 << bits)) ++bits;
    return (1 << bits) - 1;
}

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

/// Where and over which disparities a row's winners are chosen.
struct RowGeometry {
    int width, D, dmin, xs, xe;
    int textureRadius;  ///< also the window refine.reject_clipped judges
    int white;          ///< the white level of refine.reject_clipped
    std::function<int(int)> limit;  ///< disparities searched at x
};

/// What only the semi-global matcher's definition adds to decideRow.
struct SgmRowRules {
    long long subpixelPenalty = 0;  ///< taken off both neighbours of the winner for the parabola, never below the winner's cost
    bool rightFromWinners = false;  ///< sgm.lr_from_winners: the right view from the left pixels' winners only
};

/// The winners of row y from cost[x * D + k] and the refinements (uniqueness, texture, left-right, subpixel): the
/// definition shared by the local matchers' and the semi-global matcher's references.
void decideRow(const std::vector<long long>& cost, int y, const RowGeometry& g, const cv::Mat& left, const stereo::RefineParams& refine,
               cv::Mat& out, const SgmRowRules& sgm = {}) {
    const int w = g.width, D = g.D, dmin = g.dmin, r = g.textureRadius;
    // Each pixel's winner: the first smallest cost.
    std::vector<int> winner(static_cast<std::size_t>(w), 0);
    for (int x = g.xs; x <= g.xe; ++x) {
        const long long* c = &cost[static_cast<std::size_t>(x) * D];
        for (int k = 1; k < g.limit(x); ++k)
            if (c[k] < c[winner[static_cast<std::size_t>(x)]]) winner[static_cast<std::size_t>(x)] = k;
    }
    // Right-view winner of each right pixel: the first smallest cost over the left pixels that see it (with
    // rightFromWinners, over the left pixels whose winner lands on it); -1 where none does.
    std::vector<long long> rightCost(static_cast<std::size_t>(w), std::numeric_limits<long long>::max());
    std::vector<int> rightK(static_cast<std::size_t>(w), -1);
    for (int x = g.xs; x <= g.xe; ++x)
        for (int k = 0; k < g.limit(x); ++k) {
            if (sgm.rightFromWinners && k != winner[static_cast<std::size_t>(x)]) continue;
            const int xr = x - dmin - k;
            const long long c = cost[static_cast<std::size_t>(x) * D + k];
            if (c < rightCost[static_cast<std::size_t>(xr)] || (c == rightCost[static_cast<std::size_t>(xr)] && k < rightK[static_cast<std::size_t>(xr)])) {
                rightCost[static_cast<std::size_t>(xr)] = c;
                rightK[static_cast<std::size_t>(xr)] = k;
            }
        }
    const long long subpixelPenalty = sgm.subpixelPenalty;
    for (int x = g.xs; x <= g.xe; ++x) {
        const long long* c = &cost[static_cast<std::size_t>(x) * D];
        const int n = g.limit(x);
        const int best = winner[static_cast<std::size_t>(x)];
        bool valid = true;
        if (refine.uniqueness > 0)
            for (int k = 0; k < n; ++k)
                if (std::abs(k - best) > 1 && c[k] * (100 - refine.uniqueness) < c[best] * 100) valid = false;
        if (refine.flatCostShare > 0) {
            long long sum = 0;
            for (int k = 0; k < n; ++k) sum += c[k];
            if (sum > 0 && c[best] * 100 * n >= refine.flatCostShare * sum) valid = false;
        }
        if (refine.textureThreshold > 0) {
            long long texture = 0;
            for (int dy = -r; dy <= r; ++dy)
                for (int dx = -r; dx <= r; ++dx) {
                    const int xx = x + dx, yy = y + dy;
                    if (xx + 1 < w) texture += std::abs(pixel(left, xx + 1, yy) - pixel(left, xx, yy));
                }
            if (texture < refine.textureThreshold) valid = false;
        }
        if (refine.rejectClipped) {
            bool allWhite = true, allBlack = true;
            for (int dy = -r; dy <= r; ++dy)
                for (int dx = -r; dx <= r; ++dx) {
                    allWhite &= pixel(left, x + dx, y + dy) == g.white;
                    allBlack &= pixel(left, x + dx, y + dy) == 0;
                }
            if (allWhite || allBlack) valid = false;
        }
        double d = (dmin + best) * 16.0;
        int towards = best;  // the other integer disparity the refined one lies towards
        if (refine.subpixel && best > 0 && best < n - 1) {
            const long long cm = std::max(c[best], c[best - 1] - subpixelPenalty), cp = std::max(c[best], c[best + 1] - subpixelPenalty);
            const long long denom = cm + cp - 2 * c[best];
            if (denom > 0) {
                // offset in 1/16 px = 8 (cm - cp) / denom, rounded half away from zero
                const long long num = 8 * (cm - cp);
                const long long q = (std::llabs(num) * 2 + denom) / (2 * denom);
                d += static_cast<double>(num < 0 ? -q : q);
                if (q > 0) towards = num < 0 ? best - 1 : best + 1;
            }
        }
        // Left-right: the right view's winner must agree at the winner's right pixel, or (lrSubpixelNeighbour) at the
        // other of the two right pixels the refined disparity lies between. A right pixel no winner landed on (only
        // with rightFromWinners) does not object.
        auto agrees = [&](int k) {
            const int rk = rightK[static_cast<std::size_t>(x - dmin - k)];
            return rk < 0 || std::abs(rk - k) <= refine.lrCheck;
        };
        if (refine.lrCheck >= 0 && !agrees(best) && !(refine.lrSubpixelNeighbour && agrees(towards))) valid = false;
        if (!valid) continue;
        out.at<std::int16_t>(y, x) = static_cast<std::int16_t>(d);
    }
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
    const int white = whiteLevel(left, right);
    for (int y = margin; y <= h - 1 - margin; ++y) {
        for (int x = xs; x <= xe; ++x)
            for (int k = 0; k < limit(x); ++k) {
                long long sum = 0;
                for (int dy = -r; dy <= r; ++dy)
                    for (int dx = -r; dx <= r; ++dx) sum += raw(x + dx, y + dy, dmin + k);
                cost[static_cast<std::size_t>(x) * D + k] = sum;
            }
        decideRow(cost, y, {w, D, dmin, xs, xe, r, white, limit}, left, s.refine, out);
    }
    return out;
}

cv::Mat referenceSgm(const cv::Mat& left, const cv::Mat& right, const SgmReferenceSettings& s) {
    const int w = left.cols, h = left.rows, rc = s.censusWindow / 2, bits = s.censusWindow * s.censusWindow - 1;
    const int D = s.numDisparities, dmin = s.minDisparity, dmax = dmin + D - 1;
    const int xs = s.refine.partialLeftBorder ? rc + std::max(0, dmin) : rc + std::max(0, dmax), xe = w - 1 - rc + std::min(0, dmin);
    auto limit = [&](int x) { return std::min(D, x - rc - dmin + 1); };
    cv::Mat out(left.size(), CV_16S, cv::Scalar(stereo::kInvalidDisparity));
    const int white = whiteLevel(left, right);
    const std::vector<Census128> cl = census(left, rc), cr = census(right, rc);
    const cv::Mat guide8 = left.depth() == CV_8U ? left : stereo::toGray8(left);
    // C(x, y, k): Hamming distance where both census strings exist, else the bit count.
    auto cost = [&](int x, int y, int k) -> int {
        const int xr = x - dmin - k;
        if (y < rc || y >= h - rc || x < rc || x >= w - rc || xr < rc || xr > w - 1 - rc) return bits;
        const Census128& a = cl[static_cast<std::size_t>(y) * w + x];
        const Census128& b = cr[static_cast<std::size_t>(y) * w + xr];
        return std::popcount(a.lo ^ b.lo) + std::popcount(a.hi ^ b.hi);
    };
    auto p2 = [&](int xq, int yq, int x, int y) {
        if (!s.p2Adaptive) return s.p2;
        const int step = std::abs(guide8.at<std::uint8_t>(yq, xq) - guide8.at<std::uint8_t>(y, x));
        return std::max(s.p1, s.p2 * 16 / (16 + step));
    };
    struct Dir {
        int dx, dy;  ///< the predecessor is (x - dx, y - dy)
    };
    std::vector<Dir> topDown = {{1, 0}, {-1, 0}}, bottomUp;
    if (s.paths == 4) {
        topDown.push_back({0, 1});
        bottomUp = {{0, -1}};
    } else {
        topDown.insert(topDown.end(), {{1, 1}, {0, 1}, {-1, 1}});
        if (s.paths == 8) bottomUp = {{1, -1}, {0, -1}, {-1, -1}};
    }
    // The bands of the definition (sgm_kernels.hpp): ceil(h / kBandRows), paths starting kOverlapRows outside.
    constexpr int kBandRows = stereo::sgm::kBandRows, kOverlap = stereo::sgm::kOverlapRows;
    const int bands = std::max(1, (h + kBandRows - 1) / kBandRows);
    for (int band = 0; band < bands; ++band) {
        const int r0 = h * band / bands, r1 = h * (band + 1) / bands;
        const int top = std::max(0, r0 - kOverlap), bottom = bottomUp.empty() ? r1 - 1 : std::min(h - 1, r1 - 1 + kOverlap);
        std::vector<long long> S(static_cast<std::size_t>(r1 - r0) * w * D, 0);
        // One path direction over rows [first, last] (in its order), the textbook recurrence, into S.
        auto aggregate = [&](const Dir& r) {
            const bool down = r.dy >= 0;
            std::vector<long long> L(static_cast<std::size_t>(bottom - top + 1) * w * D, 0);
            auto at = [&](int x, int y, int k) -> long long& { return L[(static_cast<std::size_t>(y - top) * w + x) * D + k]; };
            const int yBegin = down ? top : bottom, yEnd = down ? r1 : r0 - 1, yStep = down ? 1 : -1;
            for (int y = yBegin; y != yEnd; y += yStep) {
                const int xBegin = r.dx >= 0 ? 0 : w - 1, xEnd = r.dx >= 0 ? w : -1, xStep = r.dx >= 0 ? 1 : -1;
                for (int x = xBegin; x != xEnd; x += xStep) {
                    const int xq = x - r.dx, yq = y - r.dy;
                    // Linked when the predecessor was visited before in this pass: the row loop follows dx, the
                    // row order dy; the path starts again at the image border and at the pass's first row.
                    const bool hasPredecessor = xq >= 0 && xq < w && (r.dy == 0 || (down ? yq >= top : yq <= bottom));
                    long long minPrev = 0;
                    if (hasPredecessor) {
                        minPrev = at(xq, yq, 0);
                        for (int k = 1; k < D; ++k) minPrev = std::min(minPrev, at(xq, yq, k));
                    }
                    for (int k = 0; k < D; ++k) {
                        long long v = cost(x, y, k);
                        if (hasPredecessor) {
                            long long m = std::min<long long>(at(xq, yq, k), minPrev + p2(xq, yq, x, y));
                            if (k > 0) m = std::min(m, at(xq, yq, k - 1) + s.p1);
                            if (k + 1 < D) m = std::min(m, at(xq, yq, k + 1) + s.p1);
                            v += m - minPrev;
                        }
                        at(x, y, k) = v;
                        if (y >= r0 && y < r1) S[(static_cast<std::size_t>(y - r0) * w + x) * D + k] += v;
                    }
                }
            }
        };
        for (const Dir& r : topDown) aggregate(r);
        for (const Dir& r : bottomUp) aggregate(r);
        for (int y = std::max(r0, rc); y < std::min(r1, h - rc); ++y) {
            if (xs > xe) break;
            std::vector<long long> row(S.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(y - r0) * w * D),
                                       S.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(y - r0 + 1) * w * D));
            decideRow(row, y, {w, D, dmin, xs, xe, rc, white, limit}, left, s.refine, out,
                      {s.paths * s.p1 * s.subpixelP1Share / 100, s.lrFromWinners});
        }
    }
    return out;
}

}  // namespace parallax::test
