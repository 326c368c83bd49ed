// SIMD kernels of the SAD and census/SHD matchers, compiled once per Highway target and picked at
// run time. Layout: every cost array is [x][k] with the disparity index k contiguous, so all the
// work (raw costs, column sums, window sums, minimum search, right-view minimum) is vectorised over
// disparities. The right image row is stored reversed so that R(x - d) for increasing d is a plain
// contiguous load. Cost per pixel does not depend on the window: column sums are updated by one
// entering and one leaving row, window sums by one entering and one leaving column.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "stereo/local/local_kernels_hwy.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>
#include <hwy/targets.h>

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <vector>

#include "stereo/disparity.hpp"
#include "stereo/local/local_kernels.hpp"

HWY_BEFORE_NAMESPACE();
namespace parallax::stereo::local {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

/// Valid output region: the aggregation window and, for census, the census window must lie inside
/// both images for every searched disparity.
struct Region {
    int xs, xe, ys, ye;
};

Region validRegion(const MatchJob& j) {
    const int margin = j.radius + (j.kind == CostKind::Census ? j.censusRadius : 0);
    const int dmax = j.minDisparity + j.numDisparities - 1;
    return {margin + std::max(0, dmax), j.width - 1 - margin + std::min(0, j.minDisparity), margin, j.height - 1 - margin};
}

template <typename RawT, typename SumT>
class BandMatcher {
public:
    using DSum = hn::ScalableTag<SumT>;
    using DRaw = hn::Rebind<RawT, DSum>;

    explicit BandMatcher(const MatchJob& job) : m_job(job), m_region(validRegion(job)) {
        const DSum ds;
        m_lanes = static_cast<int>(hn::Lanes(ds));
        m_D = job.numDisparities;
        m_Dp = (m_D + m_lanes - 1) / m_lanes * m_lanes;
        m_r = job.radius;
        m_empty = m_region.xs > m_region.xe || m_region.ys > m_region.ye;
        if (m_empty) return;
        m_x0 = m_region.xs - m_r;
        m_cols = m_region.xe + m_r - m_x0 + 1;
        m_pad = m_Dp + 256 + job.width;
        const std::size_t rowLen = static_cast<std::size_t>(m_cols) * m_Dp;
        m_ring.assign(rowLen * (2 * m_r + 1), 0);
        m_colSums.assign(rowLen, 0);
        m_costs.assign(static_cast<std::size_t>(m_region.xe - m_region.xs + 1) * m_Dp, 0);
        const int planes = job.kind == CostKind::Census ? job.censusPlanes : 1;
        m_reversed.assign(static_cast<std::size_t>(planes) * (job.width + 2 * m_pad), 0);
        m_rightBestCost.assign(static_cast<std::size_t>(job.width + 2 * m_pad), 0);
        m_rightBestK.assign(static_cast<std::size_t>(job.width + 2 * m_pad), 0);
    }

    void run() {
        const MatchJob& j = m_job;
        const int y0 = std::max(j.rowBegin, m_region.ys), y1 = std::min(j.rowEnd - 1, m_region.ye);
        for (int y = j.rowBegin; y < j.rowEnd; ++y) {
            if (m_empty || y < y0 || y > y1) fillInvalid(y);
        }
        if (m_empty || y0 > y1) return;
        for (int yy = y0 - m_r; yy <= y0 + m_r; ++yy) enterRow(yy, /*leaving=*/false);
        for (int y = y0; y <= y1; ++y) {
            if (y > y0) enterRow(y + m_r, /*leaving=*/true);
            aggregateRow();
            decideRow(y);
        }
    }

private:
    void fillInvalid(int y) {
        std::int16_t* out = m_job.disparity + static_cast<std::size_t>(y) * m_job.width;
        std::fill(out, out + m_job.width, kInvalidDisparity);
    }

    /// Reverses image row yy of the right view (or each census plane) into m_reversed.
    void reverseRight(int yy) {
        const MatchJob& j = m_job;
        const std::size_t stride = static_cast<std::size_t>(j.width + 2 * m_pad);
        if (j.kind == CostKind::Census) {
            for (int p = 0; p < j.censusPlanes; ++p) {
                const std::uint8_t* src = j.censusRight + p * j.planeSize + static_cast<std::size_t>(yy) * j.width;
                RawT* dst = m_reversed.data() + p * stride + m_pad;
                for (int i = 0; i < j.width; ++i) dst[i] = static_cast<RawT>(src[j.width - 1 - i]);
            }
        } else if (j.kind == CostKind::Sad8) {
            const std::uint8_t* src = j.right8 + static_cast<std::size_t>(yy) * j.imageStride;
            RawT* dst = m_reversed.data() + m_pad;
            for (int i = 0; i < j.width; ++i) dst[i] = static_cast<RawT>(src[j.width - 1 - i]);
        } else {
            const std::uint16_t* src = j.right16 + static_cast<std::size_t>(yy) * j.imageStride;
            RawT* dst = m_reversed.data() + m_pad;
            for (int i = 0; i < j.width; ++i) dst[i] = static_cast<RawT>(src[j.width - 1 - i]);
        }
    }

    /// Raw costs of image row yy for every column and disparity, added to the column sums; when
    /// `leaving`, the row that drops out of the window (stored in the same ring slot) is subtracted.
    void enterRow(int yy, bool leaving) {
        const MatchJob& j = m_job;
        const DSum ds;
        const DRaw dr;
        reverseRight(yy);
        const std::size_t rowLen = static_cast<std::size_t>(m_cols) * m_Dp;
        RawT* slot = m_ring.data() + static_cast<std::size_t>(((yy % (2 * m_r + 1)) + (2 * m_r + 1)) % (2 * m_r + 1)) * rowLen;
        const std::size_t revStride = static_cast<std::size_t>(j.width + 2 * m_pad);
        for (int c = 0; c < m_cols; ++c) {
            const int x = m_x0 + c;
            const std::size_t base = static_cast<std::size_t>(m_pad + (j.width - 1 - x + j.minDisparity));
            RawT* raw = slot + static_cast<std::size_t>(c) * m_Dp;
            SumT* col = m_colSums.data() + static_cast<std::size_t>(c) * m_Dp;
            for (int k = 0; k < m_Dp; k += m_lanes) {
                hn::Vec<DRaw> cost;
                if (j.kind == CostKind::Census) {
                    cost = hn::Zero(dr);
                    for (int p = 0; p < j.censusPlanes; ++p) {
                        const auto l = hn::Set(dr, static_cast<RawT>(j.censusLeft[p * j.planeSize + static_cast<std::size_t>(yy) * j.width + x]));
                        const auto rr = hn::LoadU(dr, m_reversed.data() + p * revStride + base + k);
                        cost = hn::Add(cost, hn::PopulationCount(hn::Xor(l, rr)));
                    }
                } else {
                    const RawT lv = j.kind == CostKind::Sad8 ? static_cast<RawT>(j.left8[static_cast<std::size_t>(yy) * j.imageStride + x])
                                                            : static_cast<RawT>(j.left16[static_cast<std::size_t>(yy) * j.imageStride + x]);
                    const auto l = hn::Set(dr, lv);
                    const auto rr = hn::LoadU(dr, m_reversed.data() + base + k);
                    cost = hn::Or(hn::SaturatedSub(l, rr), hn::SaturatedSub(rr, l));
                }
                auto sum = hn::Add(hn::LoadU(ds, col + k), hn::PromoteTo(ds, cost));
                if (leaving) sum = hn::Sub(sum, hn::PromoteTo(ds, hn::LoadU(dr, raw + k)));
                hn::StoreU(sum, ds, col + k);
                hn::StoreU(cost, dr, raw + k);
            }
        }
    }

    /// Window sums for every valid x: the first from 2r+1 columns, the rest by sliding.
    void aggregateRow() {
        const DSum ds;
        const int n = m_region.xe - m_region.xs + 1;
        SumT* first = m_costs.data();
        for (int k = 0; k < m_Dp; k += m_lanes) {
            auto acc = hn::Zero(ds);
            for (int c = 0; c <= 2 * m_r; ++c) acc = hn::Add(acc, hn::LoadU(ds, m_colSums.data() + static_cast<std::size_t>(c) * m_Dp + k));
            hn::StoreU(acc, ds, first + k);
        }
        for (int i = 1; i < n; ++i) {
            const SumT* prev = m_costs.data() + static_cast<std::size_t>(i - 1) * m_Dp;
            SumT* cur = m_costs.data() + static_cast<std::size_t>(i) * m_Dp;
            const SumT* enter = m_colSums.data() + static_cast<std::size_t>(i + 2 * m_r) * m_Dp;
            const SumT* leave = m_colSums.data() + static_cast<std::size_t>(i - 1) * m_Dp;
            for (int k = 0; k < m_Dp; k += m_lanes)
                hn::StoreU(hn::Sub(hn::Add(hn::LoadU(ds, prev + k), hn::LoadU(ds, enter + k)), hn::LoadU(ds, leave + k)), ds, cur + k);
        }
    }

    /// Smallest cost among k in [0, D) outside [skipLo, skipHi]; its first index through `at`.
    SumT minimum(const SumT* c, int skipLo, int skipHi, int* at) const {
        const DSum ds;
        const auto big = hn::Set(ds, std::numeric_limits<SumT>::max());
        auto vmin = big;
        for (int k = 0; k < m_Dp; k += m_lanes) {
            const auto idx = hn::Iota(ds, static_cast<SumT>(k));
            auto keep = hn::FirstN(ds, static_cast<std::size_t>(m_D - k));
            if (skipHi >= skipLo) {
                // idx in [lo, hi]  <=>  (idx - lo) < (hi - lo + 1) in wrapping unsigned arithmetic
                const int lo = std::max(skipLo, 0);
                const auto inside = hn::Lt(hn::Sub(idx, hn::Set(ds, static_cast<SumT>(lo))), hn::Set(ds, static_cast<SumT>(skipHi - lo + 1)));
                keep = hn::AndNot(inside, keep);
            }
            vmin = hn::Min(vmin, hn::IfThenElse(keep, hn::LoadU(ds, c + k), big));
        }
        const SumT m = hn::GetLane(hn::MinOfLanes(ds, vmin));
        if (at) {
            *at = -1;
            for (int k = 0; k < m_Dp && *at < 0; k += m_lanes) {
                const auto hit = hn::And(hn::Eq(hn::LoadU(ds, c + k), hn::Set(ds, m)), hn::FirstN(ds, static_cast<std::size_t>(m_D - k)));
                const intptr_t i = hn::FindFirstTrue(ds, hit);
                if (i >= 0) *at = k + static_cast<int>(i);
            }
        }
        return m;
    }

    /// Right-view winners: for each right pixel the first k with the smallest cost(x = xr + dmin + k, k).
    void rightWinners() {
        const MatchJob& j = m_job;
        const DSum ds;
        std::fill(m_rightBestCost.begin(), m_rightBestCost.end(), std::numeric_limits<SumT>::max());
        for (int x = m_region.xs; x <= m_region.xe; ++x) {
            const SumT* c = m_costs.data() + static_cast<std::size_t>(x - m_region.xs) * m_Dp;
            // Reversed right index W-1-xr = W-1-x+dmin+k: contiguous in k.
            const std::size_t base = static_cast<std::size_t>(m_pad + j.width - 1 - x + j.minDisparity);
            for (int k = 0; k < m_Dp; k += m_lanes) {
                const auto cost = hn::LoadU(ds, c + k);
                const auto best = hn::LoadU(ds, m_rightBestCost.data() + base + k);
                const auto bestK = hn::LoadU(ds, m_rightBestK.data() + base + k);
                const auto better = hn::And(hn::Lt(cost, best), hn::FirstN(ds, static_cast<std::size_t>(m_D - k)));
                hn::StoreU(hn::IfThenElse(better, cost, best), ds, m_rightBestCost.data() + base + k);
                hn::StoreU(hn::IfThenElse(better, hn::Iota(ds, static_cast<SumT>(k)), bestK), ds, m_rightBestK.data() + base + k);
            }
        }
    }

    void decideRow(int y) {
        const MatchJob& j = m_job;
        std::int16_t* out = j.disparity + static_cast<std::size_t>(y) * j.width;
        std::fill(out, out + m_region.xs, kInvalidDisparity);
        std::fill(out + m_region.xe + 1, out + j.width, kInvalidDisparity);
        if (j.lrMaxDiff >= 0) rightWinners();
        for (int x = m_region.xs; x <= m_region.xe; ++x) {
            const SumT* c = m_costs.data() + static_cast<std::size_t>(x - m_region.xs) * m_Dp;
            int k = 0;
            const SumT best = minimum(c, 0, -1, &k);
            bool valid = true;
            if (j.uniqueness > 0 && m_D > 3) {
                const SumT second = minimum(c, k - 1, k + 1, nullptr);
                if (static_cast<std::uint64_t>(second) * static_cast<std::uint64_t>(100 - j.uniqueness) <
                    static_cast<std::uint64_t>(best) * 100u)
                    valid = false;
            }
            if (valid && j.texture && j.texture[static_cast<std::size_t>(y) * j.width + x] < j.textureThreshold) valid = false;
            if (valid && j.lrMaxDiff >= 0) {
                const int xr = x - j.minDisparity - k;
                const int kr = static_cast<int>(m_rightBestK[static_cast<std::size_t>(m_pad + j.width - 1 - xr)]);
                if (std::abs(kr - k) > j.lrMaxDiff) valid = false;
            }
            if (!valid) {
                out[x] = kInvalidDisparity;
                continue;
            }
            int d16 = (j.minDisparity + k) * kDisparityScale;
            if (j.subpixel && k > 0 && k < m_D - 1) {
                const long long cm = c[k - 1], cp = c[k + 1], c0 = best;
                const long long denom = cm + cp - 2 * c0;
                if (denom > 0) {
                    // Parabola through the three costs: offset = (cm - cp) / (2 denom) px, in 1/16 px, rounded half away from zero.
                    const long long num = (cm - cp) * (kDisparityScale / 2);
                    const long long q = (std::llabs(num) * 2 + denom) / (2 * denom);
                    d16 += static_cast<int>(num < 0 ? -q : q);
                }
            }
            out[x] = static_cast<std::int16_t>(d16);
        }
    }

    const MatchJob& m_job;
    Region m_region;
    bool m_empty = false;
    int m_lanes = 0, m_D = 0, m_Dp = 0, m_r = 0, m_x0 = 0, m_cols = 0, m_pad = 0;
    std::vector<RawT> m_ring;
    std::vector<SumT> m_colSums, m_costs;
    std::vector<RawT> m_reversed;
    std::vector<SumT> m_rightBestCost, m_rightBestK;
};

void MatchRowsImpl(const MatchJob& job) {
    const bool wide = needsWideSums(job);
    if (job.kind == CostKind::Sad16) {
        BandMatcher<std::uint16_t, std::uint32_t>(job).run();
    } else if (wide) {
        BandMatcher<std::uint8_t, std::uint32_t>(job).run();
    } else {
        BandMatcher<std::uint8_t, std::uint16_t>(job).run();
    }
}

void CensusTransformImpl(const std::uint16_t* image, std::size_t stride, int width, int height, int radius, std::uint8_t* planes,
                         std::size_t planeSize) {
    const int side = 2 * radius + 1;
    const int bits = side * side - 1;
    const int planeCount = (bits + 7) / 8;
    std::vector<int> dxs, dys;
    for (int dy = -radius; dy <= radius; ++dy)
        for (int dx = -radius; dx <= radius; ++dx)
            if (dx != 0 || dy != 0) {
                dxs.push_back(dx);
                dys.push_back(dy);
            }
    std::fill(planes, planes + planeSize * planeCount, std::uint8_t{0});
    const hn::ScalableTag<std::uint16_t> d16;
    const hn::Rebind<std::uint8_t, decltype(d16)> d8;
    const hn::RebindToSigned<decltype(d16)> di16;  // DemoteTo to u8 takes i16 lanes (values here are <= 255)
    const int lanes = static_cast<int>(hn::Lanes(d16));
    for (int y = radius; y < height - radius; ++y) {
        const std::uint16_t* row = image + static_cast<std::size_t>(y) * stride;
        int x = radius;
        for (; x + lanes <= width - radius; x += lanes) {
            const auto centre = hn::LoadU(d16, row + x);
            for (int p = 0; p < planeCount; ++p) {
                auto acc = hn::Zero(d16);
                for (int b = 0; b < 8 && p * 8 + b < bits; ++b) {
                    const int n = p * 8 + b;
                    const auto nb = hn::LoadU(d16, image + static_cast<std::ptrdiff_t>(y + dys[n]) * static_cast<std::ptrdiff_t>(stride) + x + dxs[n]);
                    acc = hn::Or(acc, hn::IfThenElseZero(hn::Lt(nb, centre), hn::Set(d16, static_cast<std::uint16_t>(1u << b))));
                }
                hn::StoreU(hn::DemoteTo(d8, hn::BitCast(di16, acc)), d8, planes + p * planeSize + static_cast<std::size_t>(y) * width + x);
            }
        }
        for (; x < width - radius; ++x) {
            for (int p = 0; p < planeCount; ++p) {
                std::uint8_t v = 0;
                for (int b = 0; b < 8 && p * 8 + b < bits; ++b) {
                    const int n = p * 8 + b;
                    if (image[static_cast<std::size_t>(y + dys[n]) * stride + x + dxs[n]] < row[x]) v |= static_cast<std::uint8_t>(1u << b);
                }
                planes[p * planeSize + static_cast<std::size_t>(y) * width + x] = v;
            }
        }
    }
}

std::int64_t TargetImpl() { return HWY_TARGET; }

}  // namespace HWY_NAMESPACE
}  // namespace parallax::stereo::local
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace parallax::stereo::local {

HWY_EXPORT(MatchRowsImpl);
HWY_EXPORT(CensusTransformImpl);
HWY_EXPORT(TargetImpl);

bool needsWideSums(const MatchJob& job) {
    const std::uint64_t side = 2 * static_cast<std::uint64_t>(job.radius) + 1;
    std::uint64_t maxRaw = 255;
    if (job.kind == CostKind::Census) {
        const std::uint64_t c = 2 * static_cast<std::uint64_t>(job.censusRadius) + 1;
        maxRaw = c * c - 1;
    }
    if (job.kind == CostKind::Sad16) return true;
    return side * side * maxRaw > 0xFFFF;
}

void matchRows(const MatchJob& job) { HWY_DYNAMIC_DISPATCH(MatchRowsImpl)(job); }

void censusTransform(const std::uint16_t* image, std::size_t stride, int width, int height, int radius, std::uint8_t* planes,
                     std::size_t planeSize) {
    HWY_DYNAMIC_DISPATCH(CensusTransformImpl)(image, stride, width, height, radius, planes, planeSize);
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
