// SIMD kernel of the semi-global matcher (definition in sgm_kernels.hpp), compiled once per Highway target and
// picked at run time. Layout: every array is [x][k] with the disparity index k contiguous, so each path update
// is a handful of vector operations per block of disparities:
//   L = C + min(prev[k], prev[k-1] + P1, prev[k+1] + P1, minPrev + P2') - minPrev
// Path values and costs live in bytes where they fit (pathValuesFitInByte: census bits + P2 <= 255, exact, twice
// the lanes and half the memory traffic of 16 bits), else in 16-bit lanes; the sums over the paths are 16-bit.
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
#include <array>
#include <type_traits>
#include <cstdlib>
#include <limits>
#include <vector>

#include "stereo/disparity.hpp"
#include "stereo/local/local_kernels.hpp"
#include "stereo/sgm/sgm_kernels.hpp"

HWY_BEFORE_NAMESPACE();
namespace parallax::stereo::sgm {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

/// The smallest lane of a vector of 16-bit values. On x86 the vector is halved down to 128 bits for SSE4's
/// phminposuw: Highway 1.0's own reduction goes through 32-bit lanes and took a quarter of the path updates.
template <class V>
HWY_INLINE std::uint16_t minLane(V v) {
#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX2
#if HWY_TARGET <= HWY_AVX3
    const hn::Full256<std::uint16_t> d256;
    const auto v256 = hn::Min(hn::LowerHalf(d256, v), hn::UpperHalf(d256, v));
#else
    const auto v256 = v;
#endif
    const hn::Full128<std::uint16_t> d128;
    const auto v128 = hn::Min(hn::LowerHalf(d128, v256), hn::UpperHalf(d128, v256));
    return static_cast<std::uint16_t>(_mm_cvtsi128_si32(_mm_minpos_epu16(v128.raw)));  // (Highway broadcasts it first)
#else
    return hn::GetLane(hn::MinOfLanes(hn::ScalableTag<std::uint16_t>(), v));
#endif
}

/// Byte path vectors: on AVX-512 half width (256 bits, as many lanes as a 512-bit vector of 16-bit sums), so one
/// instruction widens them for the sums and disparities pad to 32, not 64 (80 -> 96, not 128). Elsewhere full
/// width, widened in two halves: a half-width vector on a 128- or 256-bit target would halve every step's lanes.
#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX3
inline constexpr bool kHalfWidthBytes = true;
#else
inline constexpr bool kHalfWidthBytes = false;
#endif

#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX3
/// 16-bit costs (at most 255) to bytes in one AVX-512BW vpmovwb; Highway 1.0's DemoteTo packs and permutes lanes,
/// which held up the cost stores.
HWY_INLINE hn::Vec256<std::uint8_t> narrowCosts(hn::Vec512<std::uint16_t> v) { return hn::Vec256<std::uint8_t>{_mm512_cvtepi16_epi8(v.raw)}; }
#endif

/// One band's aggregation with path values and costs of type T (std::uint8_t where pathValuesFitInByte, else
/// std::uint16_t); sums, minima and the winner search are 16-bit either way.
template <class T>
class BandAggregator {
public:
    using D16 = hn::ScalableTag<std::uint16_t>;
    using DT = std::conditional_t<sizeof(T) == 1 && kHalfWidthBytes, hn::Rebind<std::uint8_t, D16>, hn::ScalableTag<T>>;
    static constexpr bool kBytes = sizeof(T) == 1;
    static constexpr bool kSplit = kBytes && !kHalfWidthBytes;  ///< byte vectors widen to 16 bits in two halves
    static constexpr T kMaxT = std::numeric_limits<T>::max();
    static constexpr std::uint16_t kMax = std::numeric_limits<std::uint16_t>::max();
    static constexpr int kEntryPad = 8;  ///< elements before and after each pixel's path values (at least 1)

    explicit BandAggregator(const SgmJob& job) : m_job(job), m_set(pathSet(job.paths)) {
        m_lanesT = static_cast<int>(hn::Lanes(DT()));
        m_lanes = static_cast<int>(hn::Lanes(D16()));
        m_D = job.numDisparities;
        m_Dp = (m_D + m_lanesT - 1) / m_lanesT * m_lanesT;  // a whole number of T and of 16-bit vectors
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
                m_vertical[v][row].assign(W * m_entry, kMaxT);
                m_verticalMin[v][row].assign(W, 0);
            }
        for (auto& h : m_horizontal) h.assign(2 * static_cast<std::size_t>(m_entry), kMaxT);
        if (m_set.bottomUp) m_stored.assign(static_cast<std::size_t>(r1 - r0) * W * m_Dp, 0);
        const int rc = job.censusRadius, dmax = job.minDisparity + m_D - 1;
        m_xe = job.width - 1 - rc + std::min(0, job.minDisparity);
        m_xs = job.partialLeftBorder ? rc + std::max(0, job.minDisparity) : rc + std::max(0, dmax);
        m_rightBestCost.assign(W + 2 * local::kReversedPad + m_Dp, kMax);
        m_rightBestK.assign(m_rightBestCost.size(), 0);
        m_best.resize(W);
        m_worstCosts.assign(static_cast<std::size_t>(m_Dp), kMaxT);
        std::fill(m_worstCosts.begin(), m_worstCosts.begin() + m_D, static_cast<T>(job.censusBits));
        for (int step = 0; step < 256; ++step) m_p2OfStep[static_cast<std::size_t>(step)] = effectiveP2(job, step, 0);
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

    /// Hamming distances of one pixel's census (kWords words, each broadcast once for all of the pixel's
    /// disparity blocks: at most 8, census 11x11) to the reversed right row's at `right` + k, for every block k.
    /// `block(k, distances)` takes each block's vector. Sizeless SVE vectors cannot live in an array, hence the names.
    template <int kWords, class Block>
    HWY_INLINE void pixelDistances(const std::uint16_t* left, const std::uint16_t* right, std::size_t planeStride, const Block& block) const {
        static_assert(kWords >= 1 && kWords <= 8);
        const D16 d;
        const std::size_t ps = m_job.planeSize;
        auto word = [&](int p) { return hn::Set(d, left[p < kWords ? p * ps : 0]); };
        const auto w0 = word(0), w1 = word(1), w2 = word(2), w3 = word(3), w4 = word(4), w5 = word(5), w6 = word(6), w7 = word(7);
        const int Dp = m_Dp, lanes = m_lanes;  // (locals: the byte stores may alias the members)
        for (int k = 0; k < Dp; k += lanes) {
            const std::uint16_t* r = right + k;
            auto term = [&](auto w, int p) { return hn::PopulationCount(hn::Xor(w, hn::LoadU(d, r + p * planeStride))); };
            auto even = term(w0, 0), odd = hn::Zero(d);  // two chains of adds
            if constexpr (kWords > 1) odd = term(w1, 1);
            if constexpr (kWords > 2) even = hn::Add(even, term(w2, 2));
            if constexpr (kWords > 3) odd = hn::Add(odd, term(w3, 3));
            if constexpr (kWords > 4) even = hn::Add(even, term(w4, 4));
            if constexpr (kWords > 5) odd = hn::Add(odd, term(w5, 5));
            if constexpr (kWords > 6) even = hn::Add(even, term(w6, 6));
            if constexpr (kWords > 7) odd = hn::Add(odd, term(w7, 7));
            block(k, hn::Add(even, odd));
        }
    }

    template <bool kAllInside, class V>
    HWY_INLINE V masked(V cost, int k, V lo, V hi, V worst) const {
        const D16 d;
        if (!kAllInside || k + m_lanes > m_D) {
            const auto idx = hn::Iota(d, static_cast<std::uint16_t>(k));
            if (!kAllInside) cost = hn::IfThenElse(hn::And(hn::Not(hn::Lt(idx, lo)), hn::Lt(idx, hi)), cost, worst);
            cost = hn::IfThenElse(hn::Lt(idx, hn::Set(d, static_cast<std::uint16_t>(m_D))), cost, hn::Set(d, static_cast<std::uint16_t>(kMaxT)));
        }
        return cost;
    }

    /// One pixel's costs, every disparity block: `worst` outside [lo, hi) unless kAllInside (all of 0 .. D - 1
    /// inside), the maximum of T past D.
    template <int kWords, bool kAllInside, class V>
    HWY_INLINE void storeCosts(T* c, const std::uint16_t* left, const std::uint16_t* right, std::size_t planeStride, V lo, V hi, V worst) const {
        if constexpr (kBytes) {
#if HWY_TARGET != HWY_SCALAR  // (one lane: bytes are never used there)
            // Costs are at most 120 (census 11x11), 255 past D: the narrowing is exact.
            const DT dt;
            if constexpr (kSplit) {
                // Two 16-bit blocks make one byte block: the lower half waits for the upper.
                const hn::Half<DT> dh;
                const hn::RebindToSigned<D16> di;
                const int lanes = m_lanes;
                auto lower = hn::Zero(dh);
                bool upper = false;  // the blocks alternate: lower half, upper half
                pixelDistances<kWords>(left, right, planeStride, [&](int k, auto distances) {
                    const auto half = hn::DemoteTo(dh, hn::BitCast(di, masked<kAllInside>(distances, k, lo, hi, worst)));
                    if (upper) hn::StoreU(hn::Combine(dt, half, lower), dt, c + k - lanes);
                    else lower = half;
                    upper = !upper;
                });
            } else {
#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX3  // (the targets of half-width byte vectors)
                pixelDistances<kWords>(left, right, planeStride, [&](int k, auto distances) {
                    hn::StoreU(narrowCosts(masked<kAllInside>(distances, k, lo, hi, worst)), dt, c + k);
                });
#endif
            }
#endif
        } else {
            const D16 d;
            pixelDistances<kWords>(left, right, planeStride, [&](int k, auto distances) {
                hn::StoreU(masked<kAllInside>(distances, k, lo, hi, worst), d, c + k);
            });
        }
    }

    /// Costs of row y for every x and k (the worst, censusBits, where either census is undefined; the maximum of T
    /// past D, so that the saturating path arithmetic keeps the maximum there without a mask).
    void computeCosts(int y) {
        switch (m_job.censusWords) {  // the word counts of census windows 3, 5, 7, 9 and 11
            case 1: return computeCostsOf<1>(y);
            case 2: return computeCostsOf<2>(y);
            case 3: return computeCostsOf<3>(y);
            case 5: return computeCostsOf<5>(y);
            case 8: return computeCostsOf<8>(y);
            default: HWY_ASSERT(false);  // (SgmMatcher refuses other census windows before matching)
        }
    }

    template <int kWords>
    void computeCostsOf(int y) {
        const SgmJob& j = m_job;
        const D16 d;
        const int rc = j.censusRadius;
        const auto worst = hn::Set(d, static_cast<std::uint16_t>(j.censusBits));
        const bool rowValid = y >= rc && y < j.height - rc;
        const std::size_t planeStride = static_cast<std::size_t>(j.height) * j.reversedStride;
        for (int x = 0; x < j.width; ++x) {
            T* c = m_cost.data() + static_cast<std::size_t>(x) * m_Dp;
            // Right pixel x - minD - k must lie in [rc, width - 1 - rc]: k in [kLo, kHi).
            const int kLo = std::max(0, x - j.minDisparity - (j.width - 1 - rc));
            const int kHi = std::min(m_D, x - j.minDisparity - rc + 1);
            if (!rowValid || x < rc || x >= j.width - rc || kLo >= kHi) {
                std::copy(m_worstCosts.begin(), m_worstCosts.end(), c);
                continue;
            }
            const std::uint16_t* left = j.censusLeft + static_cast<std::size_t>(y) * j.width + x;
            const std::uint16_t* right = j.reversedRight + static_cast<std::size_t>(y) * j.reversedStride +
                                         static_cast<std::size_t>(j.width - 1 - x + j.minDisparity + local::kReversedPad);
            const auto lo = hn::Set(d, static_cast<std::uint16_t>(kLo)), hi = hn::Set(d, static_cast<std::uint16_t>(kHi));
            if (kLo == 0 && kHi == m_D) storeCosts<kWords, true>(c, left, right, planeStride, lo, hi, worst);
            else storeCosts<kWords, false>(c, left, right, planeStride, lo, hi, worst);
        }
    }

    /// L of one block of disparities from the costs and the predecessor's entry at the block.
    template <class V>
    static HWY_INLINE V pathValues(V cost, const T* prev, V vP1, V jump, V vMinPrev) {
        const DT dt;
        // min(L[k-1] + P1, L[k+1] + P1) as min(L[k-1], L[k+1]) + P1: one add fewer (saturation keeps the order).
        const auto neighbours = hn::SaturatedAdd(hn::Min(hn::LoadU(dt, prev - 1), hn::LoadU(dt, prev + 1)), vP1);
        const auto m = hn::Min(hn::Min(hn::LoadU(dt, prev), jump), neighbours);
        return hn::SaturatedAdd(cost, hn::Sub(m, vMinPrev));  // exact below D; keeps the maximum past D
    }

    /// min_k of a vector of path values.
    template <class V>
    static HWY_INLINE std::uint16_t minValue(V v) {
        if constexpr (kBytes) {
#if HWY_TARGET != HWY_SCALAR
            if constexpr (kSplit) return minLane(hn::Min(lo(v), hi(v)));
            else return minLane(hn::PromoteTo(D16(), v));
#endif
        } else {
            return minLane(v);
        }
    }

#if HWY_TARGET != HWY_SCALAR
    /// The lower and upper halves of a vector of byte path values, widened to 16 bits.
    template <class V>
    static HWY_INLINE auto lo(V v) { return hn::PromoteTo(D16(), hn::LowerHalf(hn::Half<DT>(), v)); }
    template <class V>
    static HWY_INLINE auto hi(V v) { return hn::PromoteTo(D16(), hn::UpperHalf(hn::Half<DT>(), v)); }
#endif

    /// The 16-bit sum of kCount (1, 3 or 4) blocks of path values a, b, c, e (the first kCount of them), plus what
    /// `sum` holds (kAdd), stored at `sum` (`lanes`: a vector of sums).
    template <bool kAdd, int kCount, class V>
    static HWY_INLINE void storeSum(V a, V b, V c, V e, std::uint16_t* sum, int lanes) {
        static_assert(kCount == 1 || kCount == 3 || kCount == 4);
        const D16 d;
        if constexpr (kSplit) {
#if HWY_TARGET != HWY_SCALAR
            // Byte vectors as wide as the sums': each widens into a lower and an upper vector of sums.
            auto lower = lo(a), upper = hi(a);
            if constexpr (kCount >= 3) {
                lower = hn::Add(hn::Add(lower, lo(b)), lo(c));
                upper = hn::Add(hn::Add(upper, hi(b)), hi(c));
            }
            if constexpr (kCount == 4) {
                lower = hn::Add(lower, lo(e));
                upper = hn::Add(upper, hi(e));
            }
            if constexpr (kAdd) {
                lower = hn::Add(lower, hn::LoadU(d, sum));
                upper = hn::Add(upper, hn::LoadU(d, sum + lanes));
            }
            hn::StoreU(lower, d, sum);
            hn::StoreU(upper, d, sum + lanes);
#endif
        } else {
            // One vector of sums per block: half-width bytes widened, or the 16-bit values themselves.
            auto total = wide(a);
            if constexpr (kCount >= 3) total = hn::Add(hn::Add(total, wide(b)), wide(c));
            if constexpr (kCount == 4) total = hn::Add(total, wide(e));
            if constexpr (kAdd) total = hn::Add(total, hn::LoadU(d, sum));
            hn::StoreU(total, d, sum);
        }
        (void)lanes;
    }

    /// Path values as 16-bit sums where a vector of them is as wide in lanes (half-width bytes, or 16 bits).
    template <class V>
    static HWY_INLINE auto wide(V v) {
        if constexpr (kBytes) return hn::PromoteTo(D16(), v);
        else return v;
    }

    /// The steps of the three vertical paths and (kWithLeft) the one from the left into an inner pixel x (all
    /// linked) in one pass over k: the cost is loaded once and the values are summed in registers.
    template <bool kAdd, bool kWithLeft>
    HWY_INLINE void jointSteps(int x, int prevSlot, const std::uint8_t* g, const std::uint8_t* gq, std::uint16_t& leftMin) {
        const DT dt;
        const std::size_t xs = static_cast<std::size_t>(x);
        const T* cost = m_cost.data() + xs * m_Dp;
        std::uint16_t* sum = m_sum.data() + xs * m_Dp;
        const T* p0 = entry(m_vertical[0][prevSlot], x - 1);
        const T* p1 = entry(m_vertical[1][prevSlot], x);
        const T* p2 = entry(m_vertical[2][prevSlot], x + 1);
        const T* p3 = entry(m_horizontal[0], (x - 1) & 1);  // (only read kWithLeft)
        T* o0 = entry(m_vertical[0][m_flip], x);
        T* o1 = entry(m_vertical[1][m_flip], x);
        T* o2 = entry(m_vertical[2][m_flip], x);
        T* o3 = entry(m_horizontal[0], x & 1);
        const std::uint16_t m0 = m_verticalMin[0][prevSlot][xs - 1], m1 = m_verticalMin[1][prevSlot][xs],
                            m2 = m_verticalMin[2][prevSlot][xs + 1], m3 = leftMin;
        const auto vP1 = hn::Set(dt, static_cast<T>(m_job.p1));
        const auto j0 = hn::Set(dt, static_cast<T>(m0 + p2Between(gq[x - 1], g[x])));
        const auto j1 = hn::Set(dt, static_cast<T>(m1 + p2Between(gq[x], g[x])));
        const auto j2 = hn::Set(dt, static_cast<T>(m2 + p2Between(gq[x + 1], g[x])));
        const auto j3 = hn::Set(dt, static_cast<T>(m3 + (kWithLeft ? p2Between(g[x - 1], g[x]) : 0)));
        const auto v0 = hn::Set(dt, static_cast<T>(m0)), v1 = hn::Set(dt, static_cast<T>(m1));
        const auto v2 = hn::Set(dt, static_cast<T>(m2)), v3 = hn::Set(dt, static_cast<T>(m3));
        auto min0 = hn::Set(dt, kMaxT), min1 = min0, min2 = min0, min3 = min0;
        // Locals: the byte stores below may alias the members, which would be reloaded after each one.
        const int Dp = m_Dp, lanesT = m_lanesT, lanes = m_lanes;
        for (int k = 0; k < Dp; k += lanesT) {
            const auto c = hn::LoadU(dt, cost + k);
            const auto L0 = pathValues(c, p0 + k, vP1, j0, v0);
            const auto L1 = pathValues(c, p1 + k, vP1, j1, v1);
            const auto L2 = pathValues(c, p2 + k, vP1, j2, v2);
            const auto L3 = kWithLeft ? pathValues(c, p3 + k, vP1, j3, v3) : c;
            hn::StoreU(L0, dt, o0 + k);
            hn::StoreU(L1, dt, o1 + k);
            hn::StoreU(L2, dt, o2 + k);
            if constexpr (kWithLeft) hn::StoreU(L3, dt, o3 + k);
            min0 = hn::Min(min0, L0);
            min1 = hn::Min(min1, L1);
            min2 = hn::Min(min2, L2);
            if constexpr (kWithLeft) min3 = hn::Min(min3, L3);
            storeSum<kAdd, kWithLeft ? 4 : 3>(L0, L1, L2, L3, sum + k, lanes);
        }
        m_verticalMin[0][m_flip][xs] = minValue(min0);
        m_verticalMin[1][m_flip][xs] = minValue(min1);
        m_verticalMin[2][m_flip][xs] = minValue(min2);
        if constexpr (kWithLeft) leftMin = minValue(min3);
    }

    /// One path's step into a pixel in one pass over k: from its predecessor's entry `prev` (k = 0) with minimum
    /// `minPrev` and the step's P2 (kLinked; otherwise the path starts here, L = C), writes L to `out` (lanes past
    /// D hold the maximum) and sets the sum to it or adds it (kAdd). Returns min_k L. In bytes every value is
    /// exact: min_j L <= census bits, so minPrev + P2' <= 255, and the saturated predecessor terms only ever lose
    /// to that jump. (For the path from the right and the pixels jointSteps does not take: the row's ends, the first
    /// row, the 4-path set.)
    template <bool kLinked, bool kAdd>
    HWY_INLINE std::uint16_t stepInto(const T* cost, const T* prev, std::uint16_t minPrev, int p2, T* out, std::uint16_t* sum) const {
        const DT dt;
        const auto vP1 = hn::Set(dt, static_cast<T>(m_job.p1));
        const auto jump = hn::Set(dt, static_cast<T>(minPrev + p2));
        const auto vMinPrev = hn::Set(dt, static_cast<T>(minPrev));
        auto vmin = hn::Set(dt, kMaxT);
        const int Dp = m_Dp, lanesT = m_lanesT, lanes = m_lanes;  // (as in jointSteps)
        for (int k = 0; k < Dp; k += lanesT) {
            auto L = hn::LoadU(dt, cost + k);
            if constexpr (kLinked) L = pathValues(L, prev + k, vP1, jump, vMinPrev);
            hn::StoreU(L, dt, out + k);
            vmin = hn::Min(vmin, L);
            storeSum<kAdd, 1>(L, L, L, L, sum + k, lanes);
        }
        return minValue(vmin);
    }

    /// stepInto with the start of a path (prev == null) and the first path into the sum picked at run time.
    HWY_INLINE std::uint16_t step(const T* cost, const T* prev, std::uint16_t minPrev, int p2, T* out, std::uint16_t* sum, bool add) const {
        if (prev) return add ? stepInto<true, true>(cost, prev, minPrev, p2, out, sum) : stepInto<true, false>(cost, prev, minPrev, p2, out, sum);
        return add ? stepInto<false, true>(cost, prev, 0, 0, out, sum) : stepInto<false, false>(cost, prev, 0, 0, out, sum);
    }

    const std::uint8_t* guideRow(int y) const { return m_job.guide + static_cast<std::size_t>(y) * m_job.guideStride; }
    int p2Between(int from, int to) const {
        return m_job.p2Adaptive ? m_p2OfStep[static_cast<std::size_t>(std::abs(from - to))] : m_job.p2;
    }
    T* entry(std::vector<T>& row, int x) const { return row.data() + static_cast<std::size_t>(x) * m_entry + kEntryPad; }

    /// Aggregates row y along the directions in `dirs`, the vertical ones from row y - dy (dy = +1 top-down,
    /// -1 bottom-up) when `hasPrevRow`, into m_sum, in one pass over the row: step x goes into pixel x along the
    /// vertical paths and the one from the left, and into pixel W - 1 - x along the one from the right. (The two
    /// horizontal paths are chains from pixel to pixel; interleaved, each hides the other's latency.)
    /// `search`: each pixel's winner is searched (searchPixel) as soon as its sum is final, while it is in the cache.
    void aggregateRow(int y, int dy, unsigned dirs, bool hasPrevRow, bool search = false) {
        const int W = m_job.width;
        const unsigned vertical[3] = {dy > 0 ? kFromTopLeft : kFromBottomLeft, dy > 0 ? kFromTop : kFromBottom,
                                      dy > 0 ? kFromTopRight : kFromBottomRight};
        int active[3], nVertical = 0;
        for (int v = 0; v < 3; ++v)
            if (dirs & vertical[v]) active[nVertical++] = v;
        const int prevSlot = m_flip ^ 1;
        const bool fromLeft = (dirs & kFromLeft) != 0, fromRight = (dirs & kFromRight) != 0;
        const bool forward = (dirs & ~kFromRight) != 0;
        const std::uint8_t* g = guideRow(y);
        const std::uint8_t* gq = hasPrevRow ? guideRow(y - dy) : g;
        const bool joint = nVertical == 3 && hasPrevRow;
        std::uint16_t leftMin = 0, rightMin = 0;
        for (int x = 0; x < W; ++x) {
            const T* cost = m_cost.data() + static_cast<std::size_t>(x) * m_Dp;
            std::uint16_t* sum = m_sum.data() + static_cast<std::size_t>(x) * m_Dp;
            // Whichever pass reaches a pixel first sets its sum: the one from the right was at x in step W - 1 - x.
            bool add = fromRight && W - 1 - x < x;
            const bool forwardIsLast = forward && (!fromRight || add);
            if (joint && x > 0 && x < W - 1) {
                if (fromLeft) {
                    if (add) jointSteps<true, true>(x, prevSlot, g, gq, leftMin);
                    else jointSteps<false, true>(x, prevSlot, g, gq, leftMin);
                } else {
                    if (add) jointSteps<true, false>(x, prevSlot, g, gq, leftMin);
                    else jointSteps<false, false>(x, prevSlot, g, gq, leftMin);
                }
            } else {
            for (int a = 0; a < nVertical; ++a) {
                const int v = active[a], xq = x + v - 1;
                const bool linked = hasPrevRow && xq >= 0 && xq < W;
                std::uint16_t& minOut = m_verticalMin[v][m_flip][static_cast<std::size_t>(x)];
                minOut = step(cost, linked ? entry(m_vertical[v][prevSlot], xq) : nullptr,
                              linked ? m_verticalMin[v][prevSlot][static_cast<std::size_t>(xq)] : std::uint16_t{0},
                              linked ? p2Between(gq[xq], g[x]) : 0, entry(m_vertical[v][m_flip], x), sum, add);
                add = true;
            }
            if (fromLeft) {
                leftMin = step(cost, x > 0 ? entry(m_horizontal[0], (x - 1) & 1) : nullptr, leftMin, x > 0 ? p2Between(g[x - 1], g[x]) : 0,
                               entry(m_horizontal[0], x & 1), sum, add);
            }
            }
            if (search && forwardIsLast && x >= m_xs && x <= m_xe) searchPixel(x);
            if (!fromRight) continue;
            const int xr = W - 1 - x;
            const bool rightIsLast = forward && xr <= x;
            rightMin = step(m_cost.data() + static_cast<std::size_t>(xr) * m_Dp, xr < W - 1 ? entry(m_horizontal[1], (xr + 1) & 1) : nullptr, rightMin,
                            xr < W - 1 ? p2Between(g[xr + 1], g[xr]) : 0, entry(m_horizontal[1], xr & 1),
                            m_sum.data() + static_cast<std::size_t>(xr) * m_Dp, rightIsLast);
            if (search && rightIsLast && xr >= m_xs && xr <= m_xe) searchPixel(xr);
        }
        m_flip ^= 1;
    }

    void topDownPass() {
        const std::size_t rowLen = static_cast<std::size_t>(m_job.width) * m_Dp;
        for (int y = m_top; y < m_r1; ++y) {
            computeCosts(y);
            // Rows above the band only start its vertical paths: the horizontal ones would reach no sum used. Without
            // a bottom-up pass the sums are final here, and each pixel's winner is searched as its sum is completed.
            const int rc = m_job.censusRadius;  // rows within the census radius of a border come out invalid
            const bool output = y >= m_r0, search = output && !m_set.bottomUp && y >= rc && y < m_job.height - rc;
            if (search) beginRowSearch();
            aggregateRow(y, +1, output ? m_set.topDown : m_set.topDown & ~(kFromLeft | kFromRight), y > m_top, search);
            if (!output) continue;
            if (m_set.bottomUp) std::copy(m_sum.begin(), m_sum.end(), m_stored.begin() + static_cast<std::ptrdiff_t>((y - m_r0) * rowLen));
            else finishRow(y);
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
        const int rc = m_job.censusRadius;
        if (y >= rc && y < m_job.height - rc) {  // (other rows come out invalid)
            beginRowSearch();
            for (int x = m_xs; x <= m_xe; ++x) searchPixel(x);
        }
        finishRow(y);
    }

    /// Before a row's searchPixel calls: no right pixel has a best match yet.
    void beginRowSearch() {
        if (m_job.lrMaxDiff < 0) return;
        std::fill(m_rightBestCost.begin(), m_rightBestCost.end(), kMax);
        std::fill(m_rightBestK.begin(), m_rightBestK.end(), 0);
    }

    /// The winner of pixel x (m_xs <= x <= m_xe) from its final sums into m_best[x], and the pixel's bid for the right
    /// view's best matches. Pixels may come in any order: on equal sums the right view keeps the smaller disparity.
    HWY_INLINE void searchPixel(int x) {
        const SgmJob& j = m_job;
        const D16 d;
        const bool lr = j.lrMaxDiff >= 0;
        const auto big = hn::Set(d, kMax);
        const auto step = hn::Set(d, static_cast<std::uint16_t>(m_lanes));
        {
            std::uint16_t* s = m_sum.data() + static_cast<std::size_t>(x) * m_Dp;
            const int limit = searchLimit(x);
            const std::size_t rbOffset = static_cast<std::size_t>(j.width - 1 - x + j.minDisparity + local::kReversedPad);
            std::uint16_t* rb = m_rightBestCost.data() + rbOffset;
            std::uint16_t* rbK = m_rightBestK.data() + rbOffset;
            auto vmin = big, idx = hn::Iota(d, 0);
            for (int k = 0; k < limit; k += m_lanes) {
                const auto v = hn::LoadU(d, s + k);
                const auto masked = k + m_lanes <= limit ? v : hn::IfThenElse(hn::FirstN(d, static_cast<std::size_t>(limit - k)), v, big);
                vmin = hn::Min(masked, vmin);
                if (lr && !j.lrFromWinners) {
                    const auto best = hn::LoadU(d, rb + k), bestK = hn::LoadU(d, rbK + k);
                    hn::StoreU(hn::Min(masked, best), d, rb + k);
                    const auto kept = hn::IfThenElse(hn::Eq(masked, best), hn::Min(idx, bestK), bestK);
                    hn::StoreU(hn::IfThenElse(hn::Lt(masked, best), idx, kept), d, rbK + k);
                }
                idx = hn::Add(idx, step);
            }
            const std::uint16_t m = minLane(vmin);
            // The first disparity with the minimum: a second look at the sums (in the cache), stopping at it.
            int k = 0;
            for (const auto vm = hn::Set(d, m);; k += m_lanes) {
                const intptr_t at = hn::FindFirstTrue(d, hn::Eq(hn::LoadU(d, s + k), vm));
                if (at >= 0) {
                    k += static_cast<int>(at);
                    break;
                }
            }
            if (lr && j.lrFromWinners && (m < rb[k] || (m == rb[k] && k < rbK[k]))) {
                rb[k] = m;
                rbK[k] = static_cast<std::uint16_t>(k);
            }
            Best& b = m_best[static_cast<std::size_t>(x)];
            b.k = k;
            b.c0 = m;
            b.cm = k > 0 ? s[k - 1] : m;
            b.cp = k + 1 < limit ? s[k + 1] : m;
            b.unique = true;
            if (j.uniqueness > 0) {
                // Second best outside k - 1 .. k + 1: the minimum once those are overwritten (the sums of this
                // pixel are not read again).
                for (int kk = std::max(0, k - 1); kk <= std::min(limit - 1, k + 1); ++kk) s[kk] = kMax;
                auto second = big;
                for (int kk = 0; kk < limit; kk += m_lanes) {
                    const auto v = hn::LoadU(d, s + kk);
                    second = hn::Min(second, kk + m_lanes <= limit ? v : hn::IfThenElse(hn::FirstN(d, static_cast<std::size_t>(limit - kk)), v, big));
                }
                const std::uint16_t sb = minLane(second);
                b.unique = sb == kMax || passesUniqueness(sb, m, j.uniqueness);
            }
        }
    }

    /// The refinements of row y's winners (every searchPixel of the row done) into the output row.
    void finishRow(int y) {
        const SgmJob& j = m_job;
        std::int16_t* out = j.disparity + static_cast<std::size_t>(y) * j.width;
        std::fill(out, out + j.width, kInvalidDisparity);
        const int rc = j.censusRadius;
        if (y < rc || y >= j.height - rc || m_xs > m_xe) return;
        const bool lr = j.lrMaxDiff >= 0;
        for (int x = m_xs; x <= m_xe; ++x) {
            const Best& b = m_best[static_cast<std::size_t>(x)];
            bool valid = b.unique;
            if (valid && j.texture && j.texture[static_cast<std::size_t>(y) * j.width + x] < j.textureThreshold) valid = false;
            const int dd = j.minDisparity + b.k;
            const bool refine = j.subpixel && b.k > 0 && b.k < searchLimit(x) - 1;
            const int t = j.subpixelPenalty;
            const int d16 = refine ? subpixelDisparity16(dd, std::max<int>(b.c0, b.cm - t), b.c0, std::max<int>(b.c0, b.cp - t)) : dd * kDisparityScale;
            if (valid && lr) {
                // Both indices lie within this pixel's searched range, so every right pixel they name was seen; only
                // with lrFromWinners may no winner have landed there (its cost still kMax), and then it does not object.
                auto agrees = [&](int k) {
                    const std::size_t at = static_cast<std::size_t>(j.width - 1 - (x - j.minDisparity - k) + local::kReversedPad);
                    return m_rightBestCost[at] == kMax || std::abs(m_rightBestK[at] - k) <= j.lrMaxDiff;
                };
                if (!agrees(b.k) && !(j.lrSubpixelNeighbour && agrees(subpixelNeighbour(b.k, dd, d16)))) valid = false;
            }
            if (valid) out[x] = static_cast<std::int16_t>(d16);
        }
    }

    const SgmJob& m_job;
    PathSet m_set;
    int m_lanesT = 0;  ///< lanes of a vector of path values
    int m_lanes = 0;   ///< lanes of a vector of 16-bit sums
    int m_D = 0, m_Dp = 0, m_entry = 0;
    int m_r0 = 0, m_r1 = 0, m_top = 0, m_bottom = 0, m_xs = 0, m_xe = 0;
    int m_flip = 0;  ///< which of the two vertical rows is the current one
    std::vector<T> m_cost, m_worstCosts;
    std::vector<std::uint16_t> m_sum, m_stored;
    std::vector<T> m_vertical[3][2];
    std::vector<std::uint16_t> m_verticalMin[3][2];
    std::vector<T> m_horizontal[2];
    std::vector<std::uint16_t> m_rightBestCost, m_rightBestK;
    std::vector<Best> m_best;
    std::array<int, 256> m_p2OfStep{};  ///< effectiveP2 by |I(p) - I(q)| (a division per step otherwise)
};

void MatchBandImpl(const SgmJob& job) {
#if HWY_TARGET == HWY_SCALAR
    BandAggregator<std::uint16_t>(job).run();  // one lane of each width: nothing to gain from bytes
#else
    if (pathValuesFitInByte(job)) BandAggregator<std::uint8_t>(job).run();
    else BandAggregator<std::uint16_t>(job).run();
#endif
}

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
    const std::size_t value = pathValuesFitInByte(job) ? 1 : 2;  // bytes of a path value and a cost
    const std::size_t lanes = 64 / value;  // lanes of the widest target (AVX-512) bound the padding
    const std::size_t W = static_cast<std::size_t>(job.width), Dp = (static_cast<std::size_t>(job.numDisparities) + lanes - 1) / lanes * lanes;
    const auto [r0, r1] = bandRows(job.height, job.band);
    std::size_t bytes = W * Dp * (value + 2)            // costs and sums of one row
                        + 6 * W * (Dp + 16) * value     // two rows of each path from above (or below), 8-element pads
                        + 2 * (W + 2 * local::kReversedPad + Dp) * 2;
    if (pathSet(job.paths).bottomUp) bytes += static_cast<std::size_t>(r1 - r0) * W * Dp * 2;
    return bytes;
}

}  // namespace parallax::stereo::sgm
#endif
