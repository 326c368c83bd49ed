// SIMD kernel of the semi-global matcher (definition in sgm_kernels.hpp), compiled once per Highway target and
// picked at run time. Layout: every array is [x][k] with the disparity index k contiguous, so each path update
// is a handful of 16-bit vector operations per block of disparities:
//   L = C + min(prev[k], prev[k-1] + P1, prev[k+1] + P1, minPrev + P2') - minPrev
// Memory: the costs are recomputed from the census planes for each row (one row of W x Dp, never a volume),
// the paths from above keep two rows each, the horizontal paths one pixel; only the two-pass path sets (4, 8)
// store the top-down sum of their output rows for the bottom-up pass. Values stay far below 2^16: a path
// value is at most C + P2 <= 120 + 4000, eight of them at most 32960.
// AVX3_DL (Ice Lake, Zen 4) adds the 16-bit popcount the census costs live on.
#ifndef HWY_WANT_AVX3_DL
#define HWY_WANT_AVX3_DL
#endif
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "stereo/sgm/sgm_kernels_hwy.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>

#include <algorithm>
#include <limits>
#include <vector>

#include "stereo/disparity.hpp"
#include "stereo/local/local_kernels.hpp"
#include "stereo/sgm/sgm_kernels.hpp"

HWY_BEFORE_NAMESPACE();
namespace parallax::stereo::sgm {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

class BandAggregator {
public:
    using D16 = hn::ScalableTag<std::uint16_t>;
    static constexpr std::uint16_t kMax = std::numeric_limits<std::uint16_t>::max();
    static constexpr int kEntryPad = 8;  ///< elements before and after each pixel's path values (at least 1)

    explicit BandAggregator(const SgmJob& job) : m_job(job), m_set(pathSet(job.paths)) {
        const D16 d;
        m_lanes = static_cast<int>(hn::Lanes(d));
        m_D = job.numDisparities;
        m_Dp = (m_D + m_lanes - 1) / m_lanes * m_lanes;
        // [kEntryPad of kMax][Dp path values][kEntryPad of kMax]: the loads at k - 1 and k + 1 stay in the entry. The
        // pads are kept short: these rows are most of the matcher's memory traffic.
        m_entry = m_Dp + 2 * kEntryPad;
        const auto [r0, r1] = bandRows(job.height, job.band);
        m_r0 = r0;
        m_r1 = r1;
        m_top = std::max(0, r0 - kOverlapRows);
        m_bottom = m_set.bottomUp ? std::min(job.height - 1, r1 - 1 + kOverlapRows) : r1 - 1;
        const std::size_t W = static_cast<std::size_t>(job.width);
        m_cost.assign(W * m_Dp, 0);
        m_sum.assign(W * m_Dp, 0);
        for (int v = 0; v < 3; ++v)
            for (int row = 0; row < 2; ++row) {
                m_vertical[v][row].assign(W * m_entry, kMax);
                m_verticalMin[v][row].assign(W, 0);
            }
        for (auto& h : m_horizontal) h.assign(2 * static_cast<std::size_t>(m_entry), kMax);
        if (m_set.bottomUp) m_stored.assign(static_cast<std::size_t>(r1 - r0) * W * m_Dp, 0);
        const int rc = job.censusRadius, dmax = job.minDisparity + m_D - 1;
        m_xe = job.width - 1 - rc + std::min(0, job.minDisparity);
        m_xs = job.partialLeftBorder ? rc + std::max(0, job.minDisparity) : rc + std::max(0, dmax);
        m_rightBestCost.assign(W + 2 * local::kReversedPad + m_Dp, kMax);
        m_rightBestK.assign(m_rightBestCost.size(), 0);
        m_best.resize(W);
    }

    void run() {
        topDownPass();
        if (m_set.bottomUp) bottomUpPass();
    }

private:
    struct Best {
        int k = 0;
        std::uint16_t cm = 0, c0 = 0, cp = 0;
        bool unique = true;
    };

    /// Costs of row y for every x and k (the worst, censusBits, where either census is undefined).
    void computeCosts(int y) {
        const SgmJob& j = m_job;
        const D16 d;
        const int rc = j.censusRadius;
        const auto worst = hn::Set(d, static_cast<std::uint16_t>(j.censusBits));
        const bool rowValid = y >= rc && y < j.height - rc;
        const std::size_t planeStride = static_cast<std::size_t>(j.height) * j.reversedStride;
        const auto step = hn::Set(d, static_cast<std::uint16_t>(m_lanes));
        for (int x = 0; x < j.width; ++x) {
            std::uint16_t* c = m_cost.data() + static_cast<std::size_t>(x) * m_Dp;
            // Right pixel x - minD - k must lie in [rc, width - 1 - rc]: k in [kLo, kHi).
            const int kLo = std::max(0, x - j.minDisparity - (j.width - 1 - rc));
            const int kHi = std::min(m_D, x - j.minDisparity - rc + 1);
            if (!rowValid || x < rc || x >= j.width - rc || kLo >= kHi) {
                for (int k = 0; k < m_Dp; k += m_lanes) hn::StoreU(worst, d, c + k);
                continue;
            }
            const std::uint16_t* left = j.censusLeft + static_cast<std::size_t>(y) * j.width + x;
            const std::uint16_t* right = j.reversedRight + static_cast<std::size_t>(y) * j.reversedStride +
                                         static_cast<std::size_t>(j.width - 1 - x + j.minDisparity + local::kReversedPad);
            const auto lo = hn::Set(d, static_cast<std::uint16_t>(kLo)), hi = hn::Set(d, static_cast<std::uint16_t>(kHi));
            auto idx = hn::Iota(d, 0);
            for (int k = 0; k < m_Dp; k += m_lanes) {
                auto cost = hn::Zero(d);
                for (int p = 0; p < j.censusWords; ++p) {
                    const auto l = hn::Set(d, left[p * j.planeSize]);
                    cost = hn::Add(cost, hn::PopulationCount(hn::Xor(l, hn::LoadU(d, right + p * planeStride + k))));
                }
                const auto inside = hn::And(hn::Not(hn::Lt(idx, lo)), hn::Lt(idx, hi));
                hn::StoreU(hn::IfThenElse(inside, cost, worst), d, c + k);
                idx = hn::Add(idx, step);
            }
        }
    }

    /// One path's step into a pixel: its predecessor's entry (k = 0; null where the path starts) and minimum, the
    /// P2 of that step, and where the new entry and its minimum go.
    struct Link {
        const std::uint16_t* prev;
        std::uint16_t minPrev;
        int p2;
        std::uint16_t* out;
        std::uint16_t* minOut;
    };
    static constexpr int kMaxLinks = 4;  ///< the three from above (or below) and the one from the left

    /// One path's step into a pixel in one pass over k: writes L (lanes past D hold kMax) and sets the sum to it or
    /// adds it (`addToSum`). Returns min_k L. (One pass per path: a fused pass over all paths of a pixel measured no
    /// faster, and would need an array of vectors, which SVE does not allow.)
    HWY_INLINE std::uint16_t step(const std::uint16_t* cost, const Link& l, std::uint16_t* sum, bool addToSum) const {
        const D16 d;
        const auto vP1 = hn::Set(d, static_cast<std::uint16_t>(m_job.p1));
        const auto big = hn::Set(d, kMax);
        const auto jump = hn::Set(d, static_cast<std::uint16_t>(l.minPrev + l.p2));
        const auto vMinPrev = hn::Set(d, l.minPrev);
        auto vmin = big;
        for (int k = 0; k < m_Dp; k += m_lanes) {
            auto L = hn::LoadU(d, cost + k);
            if (l.prev) {
                const auto same = hn::LoadU(d, l.prev + k);
                const auto below = hn::SaturatedAdd(hn::LoadU(d, l.prev + k - 1), vP1);
                const auto above = hn::SaturatedAdd(hn::LoadU(d, l.prev + k + 1), vP1);
                const auto m = hn::Min(hn::Min(same, jump), hn::Min(below, above));
                L = hn::Add(L, hn::Sub(m, vMinPrev));
            }
            if (k + m_lanes > m_D) L = hn::IfThenElse(hn::FirstN(d, static_cast<std::size_t>(m_D - k)), L, big);
            hn::StoreU(L, d, l.out + k);
            vmin = hn::Min(vmin, L);
            hn::StoreU(addToSum ? hn::Add(hn::LoadU(d, sum + k), L) : L, d, sum + k);
        }
        return hn::GetLane(hn::MinOfLanes(d, vmin));
    }

    /// The steps of up to kMaxLinks paths into one pixel; the first sets the sum unless `addToSum`.
    HWY_INLINE void steps(const std::uint16_t* cost, const Link* links, int n, std::uint16_t* sum, bool addToSum) const {
        for (int i = 0; i < n; ++i) *links[i].minOut = step(cost, links[i], sum, addToSum || i > 0);
    }

    int guide(int x, int y) const { return m_job.guide[static_cast<std::size_t>(y) * m_job.guideStride + x]; }
    int p2Between(int xq, int yq, int x, int y) const {
        return m_job.p2Adaptive ? effectiveP2(m_job, guide(xq, yq), guide(x, y)) : m_job.p2;
    }

    /// Aggregates row y along the directions in `dirs`, the vertical ones from row y - dy (dy = +1 top-down,
    /// -1 bottom-up) when `hasPrevRow`, into m_sum: the vertical paths and the one from the left in one pass over
    /// x (left to right), the one from the right in a second pass.
    void aggregateRow(int y, int dy, unsigned dirs, bool hasPrevRow) {
        const SgmJob& j = m_job;
        const int W = j.width;
        const unsigned vertical[3] = {dy > 0 ? kFromTopLeft : kFromBottomLeft, dy > 0 ? kFromTop : kFromBottom,
                                      dy > 0 ? kFromTopRight : kFromBottomRight};
        const int dxOf[3] = {-1, 0, 1};
        const int prevSlot = m_flip ^ 1;
        std::uint16_t leftMin = 0;
        Link links[kMaxLinks];
        const bool fromLeft = (dirs & kFromLeft) != 0;
        for (int x = 0; x < W; ++x) {
            int n = 0;
            for (int v = 0; v < 3; ++v) {
                if (!(dirs & vertical[v])) continue;
                const int xq = x + dxOf[v];
                const bool linked = hasPrevRow && xq >= 0 && xq < W;
                links[n++] = {linked ? m_vertical[v][prevSlot].data() + static_cast<std::size_t>(xq) * m_entry + kEntryPad : nullptr,
                              linked ? m_verticalMin[v][prevSlot][static_cast<std::size_t>(xq)] : std::uint16_t{0},
                              linked ? p2Between(xq, y - dy, x, y) : 0,
                              m_vertical[v][m_flip].data() + static_cast<std::size_t>(x) * m_entry + kEntryPad,
                              &m_verticalMin[v][m_flip][static_cast<std::size_t>(x)]};
            }
            if (fromLeft)
                links[n++] = {x > 0 ? m_horizontal[0].data() + static_cast<std::size_t>((x - 1) & 1) * m_entry + kEntryPad : nullptr, leftMin,
                              x > 0 ? p2Between(x - 1, y, x, y) : 0,
                              m_horizontal[0].data() + static_cast<std::size_t>(x & 1) * m_entry + kEntryPad, &leftMin};
            steps(m_cost.data() + static_cast<std::size_t>(x) * m_Dp, links, n, m_sum.data() + static_cast<std::size_t>(x) * m_Dp, false);
        }
        if (dirs & kFromRight) {
            std::uint16_t rightMin = 0;
            for (int x = W - 1; x >= 0; --x) {
                const Link l{x < W - 1 ? m_horizontal[1].data() + static_cast<std::size_t>((x + 1) & 1) * m_entry + kEntryPad : nullptr, rightMin,
                             x < W - 1 ? p2Between(x + 1, y, x, y) : 0,
                             m_horizontal[1].data() + static_cast<std::size_t>(x & 1) * m_entry + kEntryPad, &rightMin};
                steps(m_cost.data() + static_cast<std::size_t>(x) * m_Dp, &l, 1, m_sum.data() + static_cast<std::size_t>(x) * m_Dp, true);
            }
        }
        m_flip ^= 1;
    }

    void topDownPass() {
        const std::size_t rowLen = static_cast<std::size_t>(m_job.width) * m_Dp;
        for (int y = m_top; y < m_r1; ++y) {
            computeCosts(y);
            aggregateRow(y, +1, m_set.topDown, y > m_top);
            if (y < m_r0) continue;
            if (m_set.bottomUp) std::copy(m_sum.begin(), m_sum.end(), m_stored.begin() + static_cast<std::ptrdiff_t>((y - m_r0) * rowLen));
            else decideRow(y);
        }
    }

    void bottomUpPass() {
        const D16 d;
        const std::size_t rowLen = static_cast<std::size_t>(m_job.width) * m_Dp;
        m_flip = 0;
        for (int y = m_bottom; y >= m_r0; --y) {
            computeCosts(y);
            aggregateRow(y, -1, m_set.bottomUp, y < m_bottom);
            if (y >= m_r1) continue;
            const std::uint16_t* stored = m_stored.data() + static_cast<std::size_t>(y - m_r0) * rowLen;
            for (std::size_t i = 0; i < rowLen; i += static_cast<std::size_t>(m_lanes))
                hn::StoreU(hn::Add(hn::LoadU(d, m_sum.data() + i), hn::LoadU(d, stored + i)), d, m_sum.data() + i);
            decideRow(y);
        }
    }

    int searchLimit(int x) const { return std::min(m_D, x - m_job.censusRadius - m_job.minDisparity + 1); }

    /// The winner of each pixel of row y from m_sum, then the refinements, into the output row.
    void decideRow(int y) {
        const SgmJob& j = m_job;
        const D16 d;
        std::int16_t* out = j.disparity + static_cast<std::size_t>(y) * j.width;
        std::fill(out, out + j.width, kInvalidDisparity);
        const int rc = j.censusRadius;
        if (y < rc || y >= j.height - rc || m_xs > m_xe) return;
        const bool lr = j.lrMaxDiff >= 0;
        if (lr) {
            std::fill(m_rightBestCost.begin(), m_rightBestCost.end(), kMax);
            std::fill(m_rightBestK.begin(), m_rightBestK.end(), 0);
        }
        const auto big = hn::Set(d, kMax);
        const auto step = hn::Set(d, static_cast<std::uint16_t>(m_lanes));
        for (int x = m_xs; x <= m_xe; ++x) {
            const std::uint16_t* s = m_sum.data() + static_cast<std::size_t>(x) * m_Dp;
            const int limit = searchLimit(x);
            const std::size_t rbOffset = static_cast<std::size_t>(j.width - 1 - x + j.minDisparity + local::kReversedPad);
            std::uint16_t* rb = m_rightBestCost.data() + rbOffset;
            std::uint16_t* rbK = m_rightBestK.data() + rbOffset;
            auto vmin = big, vidx = hn::Zero(d), idx = hn::Iota(d, 0);
            for (int k = 0; k < limit; k += m_lanes) {
                const auto v = hn::LoadU(d, s + k);
                const auto masked = k + m_lanes <= limit ? v : hn::IfThenElse(hn::FirstN(d, static_cast<std::size_t>(limit - k)), v, big);
                const auto lower = hn::Min(masked, vmin);
                vidx = hn::IfThenElse(hn::Eq(lower, vmin), vidx, idx);  // ties: the earlier block keeps its index
                vmin = lower;
                if (lr) {
                    const auto best = hn::LoadU(d, rb + k);
                    const auto better = hn::Min(masked, best);
                    hn::StoreU(better, d, rb + k);
                    hn::StoreU(hn::IfThenElse(hn::Eq(better, best), hn::LoadU(d, rbK + k), idx), d, rbK + k);
                }
                idx = hn::Add(idx, step);
            }
            const std::uint16_t m = hn::GetLane(hn::MinOfLanes(d, vmin));
            const int k = hn::GetLane(hn::MinOfLanes(d, hn::IfThenElse(hn::Eq(vmin, hn::Set(d, m)), vidx, big)));
            Best& b = m_best[static_cast<std::size_t>(x)];
            b.k = k;
            b.c0 = m;
            b.cm = k > 0 ? s[k - 1] : m;
            b.cp = k + 1 < limit ? s[k + 1] : m;
            b.unique = true;
            if (j.uniqueness > 0) {
                // Second best outside k - 1 .. k + 1.
                auto second = big;
                auto ix = hn::Iota(d, 0);
                const auto nearLo = hn::Set(d, static_cast<std::uint16_t>(std::max(0, k - 1)));
                const auto nearHi = hn::Set(d, static_cast<std::uint16_t>(k + 2));
                for (int kk = 0; kk < limit; kk += m_lanes) {
                    const auto v = hn::LoadU(d, s + kk);
                    const auto keep = hn::And(hn::Or(hn::Lt(ix, nearLo), hn::Not(hn::Lt(ix, nearHi))), hn::Lt(ix, hn::Set(d, static_cast<std::uint16_t>(limit))));
                    second = hn::Min(second, hn::IfThenElse(keep, v, big));
                    ix = hn::Add(ix, step);
                }
                const std::uint16_t sb = hn::GetLane(hn::MinOfLanes(d, second));
                b.unique = sb == kMax || passesUniqueness(sb, m, j.uniqueness);
            }
        }
        for (int x = m_xs; x <= m_xe; ++x) {
            const Best& b = m_best[static_cast<std::size_t>(x)];
            bool valid = b.unique;
            if (valid && j.texture && j.texture[static_cast<std::size_t>(y) * j.width + x] < j.textureThreshold) valid = false;
            if (valid && lr) {
                const int xr = x - j.minDisparity - b.k;
                const int kr = m_rightBestK[static_cast<std::size_t>(j.width - 1 - xr + local::kReversedPad)];
                if (std::abs(kr - b.k) > j.lrMaxDiff) valid = false;
            }
            if (!valid) continue;
            const int dd = j.minDisparity + b.k;
            const bool refine = j.subpixel && b.k > 0 && b.k < searchLimit(x) - 1;
            out[x] = static_cast<std::int16_t>(refine ? subpixelDisparity16(dd, b.cm, b.c0, b.cp) : dd * kDisparityScale);
        }
    }

    const SgmJob& m_job;
    PathSet m_set;
    int m_lanes = 0, m_D = 0, m_Dp = 0, m_entry = 0;
    int m_r0 = 0, m_r1 = 0, m_top = 0, m_bottom = 0, m_xs = 0, m_xe = 0;
    int m_flip = 0;  ///< which of the two vertical rows is the current one
    std::vector<std::uint16_t> m_cost, m_sum, m_stored;
    std::vector<std::uint16_t> m_vertical[3][2], m_verticalMin[3][2];
    std::vector<std::uint16_t> m_horizontal[2];
    std::vector<std::uint16_t> m_rightBestCost, m_rightBestK;
    std::vector<Best> m_best;
};

void MatchBandImpl(const SgmJob& job) { BandAggregator(job).run(); }

}  // namespace HWY_NAMESPACE
}  // namespace parallax::stereo::sgm
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace parallax::stereo::sgm {

HWY_EXPORT(MatchBandImpl);

void matchBand(const SgmJob& job) { HWY_DYNAMIC_DISPATCH(MatchBandImpl)(job); }

PathSet pathSet(int paths) {
    const unsigned horizontal = kFromLeft | kFromRight;
    switch (paths) {
        case 4: return {horizontal | kFromTop, kFromBottom};
        case 8: return {horizontal | kFromTopLeft | kFromTop | kFromTopRight, kFromBottomLeft | kFromBottom | kFromBottomRight};
        default: return {horizontal | kFromTopLeft | kFromTop | kFromTopRight, 0};
    }
}

int bandCount(int height) { return std::max(1, (height + kBandRows - 1) / kBandRows); }

std::pair<int, int> bandRows(int height, int band) {
    const int n = bandCount(height);
    return {height * band / n, height * (band + 1) / n};
}

std::size_t bandMemoryBytes(const SgmJob& job) {
    const std::size_t lanes = 32;  // u16 lanes of the widest target (AVX-512) bound the padding
    const std::size_t W = static_cast<std::size_t>(job.width), Dp = (static_cast<std::size_t>(job.numDisparities) + lanes - 1) / lanes * lanes;
    const auto [r0, r1] = bandRows(job.height, job.band);
    std::size_t bytes = 2 * W * Dp * 2                  // costs and sums of one row
                        + 6 * W * (Dp + 16) * 2         // two rows of each path from above (or below), 8-element pads
                        + 2 * (W + 2 * local::kReversedPad + Dp) * 2;
    if (pathSet(job.paths).bottomUp) bytes += static_cast<std::size_t>(r1 - r0) * W * Dp * 2;
    return bytes;
}

}  // namespace parallax::stereo::sgm
#endif
