// SIMD kernels of the SAD and census/SHD matchers, compiled once per Highway target and picked at
// run time. Layout: every cost array is [x][k] with the disparity index k contiguous, so all the
// work (raw costs, column sums, window sums, minimum search, right-view minimum) is vectorised over
// disparities. The right image row is stored reversed so that R(x - d) for increasing d is a plain
// contiguous load. Cost per pixel does not depend on the window: column sums are updated by one
// entering and one leaving row, window sums by one entering and one leaving column.
// AVX3_DL (Ice Lake, Zen 4) adds a byte popcount instruction, which the census costs live on.
#ifndef HWY_WANT_AVX3_DL
#define HWY_WANT_AVX3_DL
#endif
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "stereo/local/local_kernels_hwy.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>
#include <hwy/targets.h>

#include <algorithm>
#include <bit>
#include <cstdlib>
#include <limits>
#include <vector>

#include "stereo/disparity.hpp"
#include "stereo/local/local_kernels.hpp"

HWY_BEFORE_NAMESPACE();
namespace parallax::stereo::local {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

/// Output region: the aggregation window and, for census, the census window must lie inside both
/// images for every searched disparity (from x = full on), or for at least the smallest one (from
/// x = xs on, with partialLeftBorder).
struct Region {
    int xs, xe, ys, ye;
    int full;    ///< first x where every disparity is searched
    int margin;  ///< window half-size plus census radius
};

Region validRegion(const MatchJob& j) {
    const int margin = j.radius + (j.kind == CostKind::Census ? j.censusRadius : 0);
    const int dmax = j.minDisparity + j.numDisparities - 1;
    const int full = margin + std::max(0, dmax);
    const int xs = j.partialLeftBorder ? margin + std::max(0, j.minDisparity) : full;
    return {xs, j.width - 1 - margin + std::min(0, j.minDisparity), margin, j.height - 1 - margin, full, margin};
}

constexpr int kRevPad = kReversedPad;

template <typename RawT, typename SumT, bool kCensus>
class BandMatcher {
public:
    using DSum = hn::ScalableTag<SumT>;
    using DRaw = hn::Rebind<RawT, DSum>;
    static constexpr SumT kMax = std::numeric_limits<SumT>::max();

    BandMatcher(const MatchJob& job, const void* reversedRight, std::size_t reversedStride)
        : m_job(job),
          m_region(validRegion(job)),
          m_rev(static_cast<const RawT*>(reversedRight)),
          m_revWords(static_cast<const std::uint16_t*>(reversedRight)),
          m_revStride(reversedStride) {
        const DSum ds;
        m_lanes = static_cast<int>(hn::Lanes(ds));
        m_D = job.numDisparities;
        m_Dp = (m_D + m_lanes - 1) / m_lanes * m_lanes;
        m_r = job.radius;
        m_sadShift = job.kind == CostKind::Sad8 ? sadShift(2 * m_r + 1) : 0;
        m_empty = m_region.xs > m_region.xe || m_region.ys > m_region.ye;
        if (m_empty) return;
        m_x0 = m_region.xs - m_r;
        m_cols = m_region.xe + m_r - m_x0 + 1;
        const std::size_t rowLen = static_cast<std::size_t>(m_cols) * m_Dp;
        if (kCensus) m_ring.assign(rowLen * (2 * m_r + 1), 0);
        m_colSums.assign(rowLen, 0);
        m_cost.assign(static_cast<std::size_t>(m_Dp), 0);
        m_rightBestCost.assign(static_cast<std::size_t>(job.width) + 2 * kRevPad + m_Dp, kMax);
        m_rightBestK.assign(m_rightBestCost.size(), 0);
        m_best.resize(static_cast<std::size_t>(job.width));
    }

    void run() {
        const MatchJob& j = m_job;
        const int y0 = std::max(j.rowBegin, m_region.ys), y1 = std::min(j.rowEnd - 1, m_region.ye);
        for (int y = j.rowBegin; y < j.rowEnd; ++y)
            if (m_empty || y < y0 || y > y1) fillInvalid(y);
        if (m_empty || y0 > y1) return;
        initColumns(y0);
        for (int y = y0; y <= y1; ++y) {
            matchRow(y, /*updateColumns=*/y > y0);
            decideRow(y);
        }
    }

private:
    struct Best {
        int k;
        SumT cm, c0, cp;  ///< costs at k - 1, k, k + 1 (for the parabola)
        bool unique;
        bool distinct;  ///< the best cost lies below refine.flat_cost_share of the mean (hasDistinctMinimum)
    };

    void fillInvalid(int y) {
        std::int16_t* out = m_job.disparity + static_cast<std::size_t>(y) * m_job.width;
        std::fill(out, out + m_job.width, kInvalidDisparity);
    }

    /// Offset of R(x - minDisparity - k) in the reversed right row: contiguous in k.
    std::size_t reversedBase(int x) const { return static_cast<std::size_t>(m_job.width - 1 - x + m_job.minDisparity + kRevPad); }

    RawT leftPixel(int yy, int x) const {
        const std::size_t i = static_cast<std::size_t>(yy) * m_job.imageStride + x;
        if constexpr (sizeof(RawT) == 1) return m_job.left8[i];
        else return m_job.left16[i];
    }

    /// Where the raw costs of one image row at one column come from; set up once per column so the
    /// disparity loop holds no branches or scalar loads.
    struct RawSource {
        const RawT* reversed;              ///< SAD: reversed right row at k = 0
        const std::uint16_t* reversedWords;  ///< census: plane 0 of the reversed right row at k = 0
        RawT left;                         ///< SAD: the left pixel
        const std::uint16_t* censusLeft;   ///< census: plane 0 of the left pixel (planes planeSize apart)
    };

    RawSource source(int yy, int x) const {
        const MatchJob& j = m_job;
        RawSource src{};
        if constexpr (kCensus) {
            src.reversedWords = m_revWords + static_cast<std::size_t>(yy) * m_revStride + reversedBase(x);
            src.censusLeft = j.censusLeft + static_cast<std::size_t>(yy) * j.width + x;
        } else {
            src.reversed = m_rev + static_cast<std::size_t>(yy) * m_revStride + reversedBase(x);
            src.left = leftPixel(yy, x);
        }
        return src;
    }

    /// Raw costs for the block of disparities starting at k, in the sums' lane width.
    HWY_INLINE hn::Vec<DSum> rawCost(const RawSource& src, int k) const {
        const DSum ds;
        if constexpr (kCensus) {
            // Hamming distance of 16 census bits per word plane (SumT is u16 for census).
            const MatchJob& j = m_job;
            auto cost = hn::Zero(ds);
            const std::size_t planeStride = static_cast<std::size_t>(j.height) * m_revStride;
            for (int p = 0; p < j.censusWords; ++p) {
                const auto l = hn::Set(ds, src.censusLeft[p * j.planeSize]);
                const auto r = hn::LoadU(ds, src.reversedWords + p * planeStride + k);
                cost = hn::Add(cost, hn::PopulationCount(hn::Xor(l, r)));
            }
            return cost;
        } else {
            const DRaw dr;
            const auto l = hn::Set(dr, src.left);
            const auto r = hn::LoadU(dr, src.reversed + k);
            const auto ad = hn::PromoteTo(ds, hn::Or(hn::SaturatedSub(l, r), hn::SaturatedSub(r, l)));
            if constexpr (sizeof(RawT) == 1) return hn::ShiftRightSame(ad, m_sadShift);
            else return ad;
        }
    }

    /// Census raw costs (<= 120) kept in the ring as bytes.
    HWY_INLINE void storeRaw(const hn::Vec<DSum>& v, RawT* p) const {
        const DRaw dr;
        const hn::RebindToSigned<DSum> di;
        hn::StoreU(hn::DemoteTo(dr, hn::BitCast(di, v)), dr, p);
    }
    HWY_INLINE hn::Vec<DSum> loadRaw(const RawT* p) const {
        const DSum ds;
        const DRaw dr;
        return hn::PromoteTo(ds, hn::LoadU(dr, p));
    }

    RawT* ringRow(int yy) {
        const int slots = 2 * m_r + 1;
        return m_ring.data() + static_cast<std::size_t>(yy % slots) * m_cols * m_Dp;
    }

    /// Column sums over rows [y0 - r, y0 + r] for every column of the band's first row.
    void initColumns(int y0) {
        const DSum ds;
        std::fill(m_colSums.begin(), m_colSums.end(), SumT{0});
        for (int yy = y0 - m_r; yy <= y0 + m_r; ++yy) {
            RawT* ring = kCensus ? ringRow(yy) : nullptr;
            for (int c = 0; c < m_cols; ++c) {
                SumT* col = m_colSums.data() + static_cast<std::size_t>(c) * m_Dp;
                const RawSource src = source(yy, m_x0 + c);
                for (int k = 0; k < m_Dp; k += m_lanes) {
                    const auto raw = rawCost(src, k);
                    if constexpr (kCensus) storeRaw(raw, ring + static_cast<std::size_t>(c) * m_Dp + k);
                    hn::StoreU(hn::Add(hn::LoadU(ds, col + k), raw), ds, col + k);
                }
            }
        }
    }

    /// Per-column state for moving its sum from rows [y - r - 1, y + r - 1] to [y - r, y + r].
    struct ColumnStep {
        SumT* col;
        RawSource entering, leaving;  ///< leaving: SAD only (recomputed: cheaper than storing)
        RawT* ring;                   ///< census: the ring slot shared by the leaving and entering rows
    };

    ColumnStep columnStep(int c, int y) {
        ColumnStep s{};
        s.col = m_colSums.data() + static_cast<std::size_t>(c) * m_Dp;
        s.entering = source(y + m_r, m_x0 + c);
        if constexpr (kCensus) s.ring = m_ringIn + static_cast<std::size_t>(c) * m_Dp;
        else s.leaving = source(y - m_r - 1, m_x0 + c);
        return s;
    }

    HWY_INLINE hn::Vec<DSum> advance(const ColumnStep& s, int k) {
        const DSum ds;
        const auto entering = rawCost(s.entering, k);
        hn::Vec<DSum> leaving;
        if constexpr (kCensus) {
            leaving = loadRaw(s.ring + k);
            storeRaw(entering, s.ring + k);
        } else {
            leaving = rawCost(s.leaving, k);
        }
        const auto sum = hn::Sub(hn::Add(hn::LoadU(ds, s.col + k), entering), leaving);
        hn::StoreU(sum, ds, s.col + k);
        return sum;
    }

    int searchLimit(int x) const { return std::min(m_D, x - m_region.margin - m_job.minDisparity + 1); }

    /// Smallest cost over the lanes and, among equal costs, the smallest disparity index.
    static HWY_INLINE void firstMinimum(hn::Vec<DSum> vmin, hn::Vec<DSum> vidx, SumT& m, int& k) {
        const DSum ds;
#if HWY_TARGET != HWY_SCALAR
        if constexpr (sizeof(SumT) == 2) {
            // One reduction instead of two: (cost << 16 | index) as 32-bit lanes, minimum of those.
            const hn::RepartitionToWide<DSum> dw;
            const auto lo = hn::ZipLower(dw, vidx, vmin), hi = hn::ZipUpper(dw, vidx, vmin);
            const std::uint32_t packed = hn::GetLane(hn::MinOfLanes(dw, hn::Min(lo, hi)));
            m = static_cast<SumT>(packed >> 16);
            k = static_cast<int>(packed & 0xFFFF);
            return;
        }
#endif
        {
            m = hn::GetLane(hn::MinOfLanes(ds, vmin));
            k = static_cast<int>(hn::GetLane(hn::MinOfLanes(ds, hn::IfThenElse(hn::Eq(vmin, hn::Set(ds, m)), vidx, hn::Set(ds, kMax)))));
        }
    }

    /// Sum of this pixel's costs over the searched disparities [0, limit) (refine.flat_cost_share's mean): 16-bit costs
    /// widened to 32-bit lanes in pairs, then added up.
    static HWY_INLINE std::uint64_t costSum(const SumT* cost, int limit) {
        std::uint64_t sum = 0;
        int k = 0;
#if HWY_TARGET != HWY_SCALAR
        if constexpr (sizeof(SumT) == 2) {
            const DSum ds;
            const int lanes = static_cast<int>(hn::Lanes(ds));
            const hn::RepartitionToWide<DSum> dw;
            const auto zero = hn::Zero(ds);
            auto acc = hn::Zero(dw);  // each lane takes two costs a block: far from 2^32 at any disparity count
            for (; k + lanes <= limit; k += lanes) {
                const auto v = hn::LoadU(ds, cost + k);
                acc = hn::Add(acc, hn::Add(hn::ZipLower(dw, v, zero), hn::ZipUpper(dw, v, zero)));
            }
            sum = hn::GetLane(hn::SumOfLanes(dw, acc));
        }
#endif
        for (; k < limit; ++k) sum += cost[k];
        return sum;
    }

    void matchRow(int y, bool updateColumns) {
        const bool lr = m_job.lrMaxDiff >= 0;
        if (updateColumns) {
            if (lr) matchRowImpl<true, true>(y);
            else matchRowImpl<true, false>(y);
        } else {
            if (lr) matchRowImpl<false, true>(y);
            else matchRowImpl<false, false>(y);
        }
    }

    /// One output row in one pass over x: column sums advanced as they enter the window, the window
    /// sum slid along x, then the first minimum over k and the right-view winners updated.
    template <bool kUpdate, bool kLeftRight>
    void matchRowImpl(int y) {
        const MatchJob& j = m_job;
        const DSum ds;
        if constexpr (kCensus && kUpdate) m_ringIn = ringRow(y + m_r);
        if constexpr (kLeftRight) std::fill(m_rightBestCost.begin(), m_rightBestCost.end(), kMax);
        SumT* cost = m_cost.data();
        const auto big = hn::Set(ds, kMax);
        const auto step = hn::Set(ds, static_cast<SumT>(m_lanes));

        // First window of the row: its 2r+1 columns, each advanced to this row.
        std::fill(m_cost.begin(), m_cost.end(), SumT{0});
        for (int c = 0; c <= 2 * m_r; ++c) {
            if constexpr (kUpdate) {
                const ColumnStep st = columnStep(c, y);
                for (int k = 0; k < m_Dp; k += m_lanes) hn::StoreU(hn::Add(hn::LoadU(ds, cost + k), advance(st, k)), ds, cost + k);
            } else {
                const SumT* col = m_colSums.data() + static_cast<std::size_t>(c) * m_Dp;
                for (int k = 0; k < m_Dp; k += m_lanes) hn::StoreU(hn::Add(hn::LoadU(ds, cost + k), hn::LoadU(ds, col + k)), ds, cost + k);
            }
        }
        for (int x = m_region.xs; x <= m_region.xe; ++x) {
            const int i = x - m_region.xs;
            const int limit = searchLimit(x);
            const bool slide = i > 0;
            ColumnStep st{};
            const SumT* enterCol = m_colSums.data() + static_cast<std::size_t>(i + 2 * m_r) * m_Dp;
            const SumT* leaveCol = slide ? m_colSums.data() + static_cast<std::size_t>(i - 1) * m_Dp : nullptr;
            if constexpr (kUpdate) {
                if (slide) st = columnStep(i + 2 * m_r, y);
            }
            const std::size_t rbOffset = static_cast<std::size_t>(j.width - 1 - x + j.minDisparity + kRevPad);
            SumT* rb = m_rightBestCost.data() + rbOffset;
            SumT* rbK = m_rightBestK.data() + rbOffset;
            auto vmin = big;
            auto vidx = hn::Zero(ds);
            auto idx = hn::Iota(ds, SumT{0});
            for (int k = 0; k < m_Dp; k += m_lanes) {
                auto v = hn::LoadU(ds, cost + k);
                if (slide) {
                    hn::Vec<DSum> in;
                    if constexpr (kUpdate) in = advance(st, k);
                    else in = hn::LoadU(ds, enterCol + k);
                    v = hn::Sub(hn::Add(v, in), hn::LoadU(ds, leaveCol + k));
                    hn::StoreU(v, ds, cost + k);
                }
                if (k >= limit) {
                    idx = hn::Add(idx, step);
                    continue;  // beyond the searched range (padding, or the left border): slide only
                }
                const auto masked = k + m_lanes <= limit ? v : hn::IfThenElse(hn::FirstN(ds, static_cast<std::size_t>(limit - k)), v, big);
                // First minimum: on ties the earlier block keeps its index.
                const auto lower = hn::Min(masked, vmin);
                vidx = hn::IfThenElse(hn::Eq(lower, vmin), vidx, idx);
                vmin = lower;
                if constexpr (kLeftRight) {
                    // Right pixel xr = x - dmin - k sees this cost; x grows, so ties keep the smaller k.
                    const auto best = hn::LoadU(ds, rb + k);
                    const auto better = hn::Min(masked, best);
                    hn::StoreU(better, ds, rb + k);
                    hn::StoreU(hn::IfThenElse(hn::Eq(better, best), hn::LoadU(ds, rbK + k), idx), ds, rbK + k);
                }
                idx = hn::Add(idx, step);
            }
            SumT m;
            int k;
            firstMinimum(vmin, vidx, m, k);
            Best& b = m_best[static_cast<std::size_t>(x)];
            b.k = k;
            b.c0 = m;
            b.cm = k > 0 ? cost[k - 1] : m;
            b.cp = k + 1 < limit ? cost[k + 1] : m;
            b.unique = true;
            b.distinct = j.flatCostShare <= 0 || hasDistinctMinimum(m, costSum(cost, limit), limit, j.flatCostShare);
            if (j.uniqueness > 0 && (k >= 2 || k + 2 < limit)) {
                SumT second = kMax;
                for (int kk = 0; kk < limit; ++kk)
                    if ((kk < k - 1 || kk > k + 1) && cost[kk] < second) second = cost[kk];
                b.unique = passesUniqueness(second, m, j.uniqueness);
            }
        }
    }

    void decideRow(int y) {
        const MatchJob& j = m_job;
        std::int16_t* out = j.disparity + static_cast<std::size_t>(y) * j.width;
        std::fill(out, out + m_region.xs, kInvalidDisparity);
        std::fill(out + m_region.xe + 1, out + j.width, kInvalidDisparity);
        for (int x = m_region.xs; x <= m_region.xe; ++x) {
            const Best& b = m_best[static_cast<std::size_t>(x)];
            bool valid = b.unique && b.distinct;
            if (valid && j.texture && j.texture[static_cast<std::size_t>(y) * j.width + x] < j.textureThreshold) valid = false;
            const int d = j.minDisparity + b.k;
            const bool refine = j.subpixel && b.k > 0 && b.k < searchLimit(x) - 1;
            const int d16 = refine ? subpixelDisparity16(d, b.cm, b.c0, b.cp) : d * kDisparityScale;
            if (valid && j.lrMaxDiff >= 0) {
                // Both indices lie within this pixel's searched range, so this row's winners saw their right pixels.
                auto agrees = [&](int k) {
                    const int xr = x - j.minDisparity - k;
                    return std::abs(static_cast<int>(m_rightBestK[static_cast<std::size_t>(j.width - 1 - xr + kRevPad)]) - k) <= j.lrMaxDiff;
                };
                if (!agrees(b.k) && !(j.lrSubpixelNeighbour && agrees(subpixelNeighbour(b.k, d, d16)))) valid = false;
            }
            out[x] = valid ? static_cast<std::int16_t>(d16) : kInvalidDisparity;
        }
    }

    const MatchJob& m_job;
    Region m_region;
    const RawT* m_rev;                 ///< SAD
    const std::uint16_t* m_revWords;   ///< census
    std::size_t m_revStride;
    bool m_empty = false;
    int m_sadShift = 0;
    int m_lanes = 0, m_D = 0, m_Dp = 0, m_r = 0, m_x0 = 0, m_cols = 0;
    RawT* m_ringIn = nullptr;
    std::vector<RawT> m_ring;
    std::vector<SumT> m_colSums, m_cost;
    std::vector<SumT> m_rightBestCost, m_rightBestK;
    std::vector<Best> m_best;
};

void MatchRowsImpl(const MatchJob& job) {
    if (job.kind == CostKind::Sad16) {
        BandMatcher<std::uint16_t, std::uint32_t, false>(job, job.reversedRight, job.reversedStride).run();
    } else if (job.kind == CostKind::Census) {
        // Census sums always fit 16 bits: 21 x 21 windows of at most 120 differing bits.
        BandMatcher<std::uint8_t, std::uint16_t, true>(job, job.reversedRight, job.reversedStride).run();
    } else {
        BandMatcher<std::uint8_t, std::uint16_t, false>(job, job.reversedRight, job.reversedStride).run();  // see sadShift
    }
}

void CensusTransformImpl(const std::uint16_t* image, std::size_t stride, int width, int height, int radius, std::uint16_t* planes,
                         std::size_t planeSize, int rowBegin, int rowEnd) {
    const int side = 2 * radius + 1;
    const int bits = side * side - 1;
    const int words = (bits + 15) / 16;
    // Neighbour n (row-major, centre skipped) is bit n % 16 of word n / 16; offsets from the centre pixel.
    std::vector<std::ptrdiff_t> offsets;
    for (int dy = -radius; dy <= radius; ++dy)
        for (int dx = -radius; dx <= radius; ++dx)
            if (dx != 0 || dy != 0) offsets.push_back(static_cast<std::ptrdiff_t>(dy) * static_cast<std::ptrdiff_t>(stride) + dx);
    const hn::ScalableTag<std::uint16_t> d16;
    const int lanes = static_cast<int>(hn::Lanes(d16));
    for (int y = std::max(radius, rowBegin); y < std::min(height - radius, rowEnd); ++y) {
        const std::uint16_t* row = image + static_cast<std::size_t>(y) * stride;
        std::uint16_t* out = planes + static_cast<std::size_t>(y) * width;
        auto vectorAt = [&](int x) {
            const std::uint16_t* c = row + x;
            const auto centre = hn::LoadU(d16, c);
            for (int p = 0; p < words; ++p) {
                // Highest bit first, each step acc = 2 acc + (neighbour < centre): a true mask is all ones (-1).
                const std::ptrdiff_t* off = offsets.data() + p * 16;
                const int count = std::min(16, bits - p * 16);
                auto acc = hn::Zero(d16);
                auto step = [&](int b) { acc = hn::Sub(hn::Add(acc, acc), hn::VecFromMask(d16, hn::Lt(hn::LoadU(d16, c + off[b]), centre))); };
                if (count == 16) {
                    HWY_UNROLL(16)
                    for (int b = 15; b >= 0; --b) step(b);
                } else {
                    for (int b = count - 1; b >= 0; --b) step(b);
                }
                hn::StoreU(acc, d16, out + p * planeSize + x);
            }
        };
        int x = radius;
        for (; x + lanes <= width - radius; x += lanes) vectorAt(x);
        // The last columns: one vector ending at the last one, overlapping pixels already done (same values),
        // instead of a scalar tail 30 times slower per pixel (it took most of the time at 640 px).
        if (x < width - radius && width - radius - lanes >= radius) {
            vectorAt(width - radius - lanes);
            x = width - radius;
        }
        for (; x < width - radius; ++x) {
            for (int p = 0; p < words; ++p) {
                std::uint16_t v = 0;
                for (int b = 0; b < 16 && p * 16 + b < bits; ++b)
                    if (row[x + offsets[static_cast<std::size_t>(p * 16 + b)]] < row[x]) v |= static_cast<std::uint16_t>(1u << b);
                out[p * planeSize + x] = v;
            }
        }
    }
}

std::int64_t TargetImpl() { return HWY_TARGET; }

/// out[i] = Hamming distance of the census strings left[i] and right[i] (words 16-bit planes planeSize apart).
void CensusHammingImpl(const std::uint16_t* left, const std::uint16_t* right, std::size_t planeSize, int words, int count,
                       std::uint16_t* out) {
    const hn::ScalableTag<std::uint16_t> d16;
    const int lanes = static_cast<int>(hn::Lanes(d16));
    int i = 0;
    for (; i + lanes <= count; i += lanes) {
        auto acc = hn::Zero(d16);
        for (int p = 0; p < words; ++p)
            acc = hn::Add(acc, hn::PopulationCount(
                                   hn::Xor(hn::LoadU(d16, left + p * planeSize + i), hn::LoadU(d16, right + p * planeSize + i))));
        hn::StoreU(acc, d16, out + i);
    }
    for (; i < count; ++i) {
        int bits = 0;
        for (int p = 0; p < words; ++p)
            bits += std::popcount(static_cast<std::uint16_t>(left[p * planeSize + i] ^ right[p * planeSize + i]));
        out[i] = static_cast<std::uint16_t>(bits);
    }
}

}  // namespace HWY_NAMESPACE
}  // namespace parallax::stereo::local
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace parallax::stereo::local {

HWY_EXPORT(MatchRowsImpl);
HWY_EXPORT(CensusTransformImpl);
HWY_EXPORT(CensusHammingImpl);
HWY_EXPORT(TargetImpl);

bool needsWideSums(const MatchJob& job) { return job.kind == CostKind::Sad16; }

int sadShift(int side) {
    int shift = 0;
    while (side * side * (255 >> shift) > 0xFFFF) ++shift;
    return shift;
}

void matchRows(const MatchJob& job) { HWY_DYNAMIC_DISPATCH(MatchRowsImpl)(job); }

template <typename T>
void reverseRowsImpl(const T* src, std::size_t srcStride, int width, int height, T* dst) {
    const std::size_t stride = static_cast<std::size_t>(width) + 2 * kReversedPad;
    for (int y = 0; y < height; ++y) {
        const T* in = src + static_cast<std::size_t>(y) * srcStride;
        T* out = dst + static_cast<std::size_t>(y) * stride;
        std::fill(out, out + kReversedPad, T{0});
        for (int i = 0; i < width; ++i) out[kReversedPad + i] = in[width - 1 - i];
        std::fill(out + kReversedPad + width, out + stride, T{0});
    }
}

void reverseRows(const std::uint8_t* src, std::size_t srcStride, int width, int height, std::uint8_t* dst) {
    reverseRowsImpl(src, srcStride, width, height, dst);
}
void reverseRows(const std::uint16_t* src, std::size_t srcStride, int width, int height, std::uint16_t* dst) {
    reverseRowsImpl(src, srcStride, width, height, dst);
}

int censusWordCount(int radius) {
    const int side = 2 * radius + 1;
    return (side * side - 1 + 15) / 16;
}

void censusTransform(const std::uint16_t* image, std::size_t stride, int width, int height, int radius, std::uint16_t* planes,
                     std::size_t planeSize, int rowBegin, int rowEnd) {
    HWY_DYNAMIC_DISPATCH(CensusTransformImpl)(image, stride, width, height, radius, planes, planeSize, rowBegin, rowEnd < 0 ? height : rowEnd);
}

void censusHamming(const std::uint16_t* left, const std::uint16_t* right, std::size_t planeSize, int words, int count,
                   std::uint16_t* out) {
    HWY_DYNAMIC_DISPATCH(CensusHammingImpl)(left, right, planeSize, words, count, out);
}

const char* activeTarget() { return hwy::TargetName(HWY_DYNAMIC_DISPATCH(TargetImpl)()); }

std::vector<std::string> availableTargets() {
    std::vector<std::string> names;
    for (const std::int64_t t : hwy::SupportedAndGeneratedTargets()) names.emplace_back(hwy::TargetName(t));
    return names;
}

bool restrictTarget(const std::string& name) {
    hwy::SetSupportedTargetsForTest(0);
    if (!name.empty()) {
        bool found = false;
        for (const std::int64_t t : hwy::SupportedAndGeneratedTargets())
            if (name == hwy::TargetName(t)) {
                hwy::SetSupportedTargetsForTest(t);
                found = true;
            }
        if (!found) return false;
    }
    hwy::GetChosenTarget().Update(hwy::SupportedTargets());
    return true;
}

}  // namespace parallax::stereo::local
#endif
