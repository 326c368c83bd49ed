// The weighted guided filter (filters.hpp), compiled once per Highway target and picked at run time.
// One pass down the image, keeping only the rows its windows span: window sums are vertical running sums (the row
// entering added, the row leaving subtracted) and then horizontal prefix sums, both in double, so they do not drift;
// pass 1 (the coefficients A, B of the windows centred on row y) runs radius rows behind the input, pass 2 (the
// output of row y - radius) radius rows behind pass 1. The per-pixel terms are rounded to float once, as the
// filter's definition has them; every later step is double, vectorised over x, with the prefix sums (a chain along
// the row) in scalar code. The arithmetic and its order are the same on every target, so every target gives the
// same bits.
#ifndef HWY_WANT_AVX3_DL
#define HWY_WANT_AVX3_DL  // (the targets of the matchers, so that a test restricting dispatch to one finds it here)
#endif
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "filter/guided_filter_hwy.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>

#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <vector>

#include <opencv2/core.hpp>

#include "filter/filters.hpp"

HWY_BEFORE_NAMESPACE();
namespace parallax::filter {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

constexpr int kTerms = 5;   ///< per-pixel terms of pass 1: w, w I, p, w I^2, I p (p = 0 where invalid)
constexpr int kModels = 3;  ///< per-window values of pass 2: has (a valid pixel in the window), A, B

/// Rows of `planes` planes of `width` values, kept for as long as a vertical window still has to subtract them.
template <class T>
class RowRing {
public:
    RowRing(int rows, int planes, int width)
        : m_rows(rows), m_planes(planes), m_width(static_cast<std::size_t>(width)), m_data(static_cast<std::size_t>(rows * planes) * m_width) {}
    T* plane(int row, int p) { return m_data.data() + (static_cast<std::size_t>((row % m_rows) * m_planes + p)) * m_width; }

private:
    int m_rows, m_planes;
    std::size_t m_width;
    std::vector<T> m_data;
};

/// The guide's intensity in [0, 1] of pixels x .. x + Lanes(d) - 1 of a row.
template <class D, class Pixel>
HWY_INLINE hn::Vec<D> intensities(D d, const Pixel* g, std::size_t x, float scale) {
    const hn::Rebind<Pixel, D> dp;
    const hn::Rebind<std::int32_t, D> di;
    return hn::Mul(hn::ConvertTo(d, hn::PromoteTo(di, hn::LoadU(dp, g + x))), hn::Set(d, scale));
}

/// The pixels x .. x + Lanes(d) - 1 the filter reads and writes: valid and finite (a NaN or inf marked valid would
/// spread through the running sums to the rest of the image).
template <class D>
HWY_INLINE hn::Mask<D> usable(D d, const std::uint8_t* v, hn::Vec<D> value, std::size_t x) {
    const hn::Rebind<std::uint8_t, D> d8;
    const hn::Rebind<std::int32_t, D> di;
    return hn::And(hn::RebindMask(d, hn::Ne(hn::PromoteTo(di, hn::LoadU(d8, v + x)), hn::Zero(di))), hn::IsFinite(value));
}

/// Pass 1's terms of pixels x .. x + Lanes(d) - 1 of row y, into the planes `out` (kTerms of them).
template <class D, class Pixel>
HWY_INLINE void termsAt(D d, const Pixel* g, const std::uint8_t* v, const float* disparity, std::size_t x, float scale, float* const* out) {
    const auto i = intensities(d, g, x, scale);
    const auto value = hn::LoadU(d, disparity + x);
    const auto ok = usable(d, v, value, x);
    const auto w = hn::IfThenElseZero(ok, hn::Set(d, 1.0f));
    const auto p = hn::IfThenElseZero(ok, value);  // invalid values (inf) must not enter the sums
    const auto wi = hn::Mul(w, i);
    hn::StoreU(w, d, out[0] + x);
    hn::StoreU(wi, d, out[1] + x);
    hn::StoreU(p, d, out[2] + x);
    hn::StoreU(hn::Mul(wi, i), d, out[3] + x);
    hn::StoreU(hn::Mul(i, p), d, out[4] + x);
}

/// Calls at(d, x) for every x of a row of `width` with lanes of T: full vectors, then one lane at a time for the rest.
template <class T, class At>
HWY_INLINE void forEachX(int width, const At& at) {
    const hn::ScalableTag<T> d;
    const hn::CappedTag<T, 1> d1;
    const std::size_t n = hn::Lanes(d), w = static_cast<std::size_t>(width);
    std::size_t x = 0;
    for (; x + n <= w; x += n) at(d, x);
    for (; x < w; ++x) at(d1, x);
}

/// col (planes of doubles) += the float planes of ring row `add` (if >= 0) - those of row `sub` (if >= 0).
template <class T>
HWY_INLINE void slideColumns(RowRing<T>& ring, int planes, double* col, int width, int add, int sub) {
    for (int c = 0; c < planes; ++c) {
        double* s = col + static_cast<std::size_t>(c) * static_cast<std::size_t>(width);
        const T* a = add >= 0 ? ring.plane(add, c) : nullptr;
        const T* b = sub >= 0 ? ring.plane(sub, c) : nullptr;
        forEachX<double>(width, [&](auto d, std::size_t x) {
            auto sum = hn::LoadU(d, s + x);
            if constexpr (std::is_same_v<T, float>) {
                const hn::Rebind<float, decltype(d)> df;
                if (a) sum = hn::Add(sum, hn::PromoteTo(d, hn::LoadU(df, a + x)));
                if (b) sum = hn::Sub(sum, hn::PromoteTo(d, hn::LoadU(df, b + x)));
            } else {
                if (a) sum = hn::Add(sum, hn::LoadU(d, a + x));
                if (b) sum = hn::Sub(sum, hn::LoadU(d, b + x));
            }
            hn::StoreU(sum, d, s + x);
        });
    }
}

/// Prefix sums of kPlanes planes of `width` column sums (plane c at col + c W) into prefix (plane c at
/// prefix + c (W + 1), starting with 0), the planes side by side so that each add waits on its own plane only.
template <int kPlanes>
void prefixSums(const double* col, double* prefix, int width) {
    const std::size_t W = static_cast<std::size_t>(width), P = W + 1;
    double running[kPlanes];  // in registers: reloading each sum from memory puts a store-to-load delay in the chain
    for (int c = 0; c < kPlanes; ++c) running[c] = prefix[c * P] = 0.0;
    for (std::size_t x = 0; x < W; ++x)
        for (int c = 0; c < kPlanes; ++c) prefix[c * P + x + 1] = running[c] = running[c] + col[c * W + x];
}

/// Calls at(d, x, lo, hi) for every x of a row: the window x - r .. x + r clipped to the row is prefix[hi] -
/// prefix[lo] (lo and hi: offsets of lane 0; inside the row they step with x, at its ends one lane at a time).
template <class At>
HWY_INLINE void forEachWindow(int width, int r, const At& at) {
    const hn::ScalableTag<double> d;
    const hn::CappedTag<double, 1> d1;
    const std::size_t n = hn::Lanes(d);
    int x = 0;
    while (x < width) {
        if (x >= r && x + static_cast<int>(n) - 1 + r + 1 <= width) {
            at(d, static_cast<std::size_t>(x), static_cast<std::size_t>(x - r), static_cast<std::size_t>(x + r + 1));
            x += static_cast<int>(n);
        } else {
            at(d1, static_cast<std::size_t>(x), static_cast<std::size_t>(std::max(x - r, 0)), static_cast<std::size_t>(std::min(x + r + 1, width)));
            ++x;
        }
    }
}

template <class Pixel>
void guidedRows(const cv::Mat& guide, cv::Mat& disparity, const cv::Mat& valid, int r, double epsilon) {
    const int W = guide.cols, H = guide.rows, span = 2 * r + 2;
    const std::size_t w = static_cast<std::size_t>(W), P = w + 1;
    const float scale = sizeof(Pixel) == 2 ? 1.f / 65535.f : 1.f / 255.f;
    RowRing<float> terms(span, kTerms, W);
    RowRing<double> models(span, kModels, W);
    std::vector<double> col1(kTerms * w, 0.0), col2(kModels * w, 0.0), prefix(kTerms * P);
    std::vector<float> intensity(w);
    auto readTerms = [&](int y) {
        float* out[kTerms];
        for (int c = 0; c < kTerms; ++c) out[c] = terms.plane(y, c);
        const Pixel* g = guide.ptr<Pixel>(y);
        const std::uint8_t* v = valid.ptr<std::uint8_t>(y);
        const float* d = disparity.ptr<float>(y);
        forEachX<float>(W, [&](auto dt, std::size_t x) { termsAt(dt, g, v, d, x, scale, out); });
    };
    for (int y = 0; y < r && y < H; ++y) {
        readTerms(y);
        slideColumns(terms, kTerms, col1.data(), W, y, -1);
    }
    for (int y = 0; y < H + r; ++y) {
        if (y < H) {
            // Pass 1 for row y: the windows over rows y - r .. y + r.
            if (y + r < H) readTerms(y + r);
            slideColumns(terms, kTerms, col1.data(), W, y + r < H ? y + r : -1, y - r - 1);
            prefixSums<kTerms>(col1.data(), prefix.data(), W);
            const double *pn = prefix.data(), *pI = pn + P, *pP = pI + P, *pII = pP + P, *pIP = pII + P;
            double *has = models.plane(y, 0), *A = models.plane(y, 1), *B = models.plane(y, 2);
            forEachWindow(W, r, [&](auto d, std::size_t x, std::size_t lo, std::size_t hi) {
                auto sum = [&](const double* p) { return hn::Sub(hn::LoadU(d, p + hi), hn::LoadU(d, p + lo)); };
                // A = cov / (var + eps) with numerator and denominator times n^2, B = mean_p - A mean_I. A window
                // without a valid pixel (n, a count, is exact) gets has = A = B = 0: n is taken as 1 for the
                // divisions, whose results are then dropped (the other sums may hold rounding residues there).
                const auto n = sum(pn), sI = sum(pI), sP = sum(pP), sII = sum(pII), sIP = sum(pIP);
                const auto one = hn::Set(d, 1.0);
                const auto m = hn::Max(n, one);
                const auto any = hn::Gt(n, hn::Set(d, 0.5));
                const auto num = hn::Sub(hn::Mul(m, sIP), hn::Mul(sI, sP));
                const auto den = hn::Add(hn::Sub(hn::Mul(m, sII), hn::Mul(sI, sI)), hn::Mul(hn::Set(d, epsilon), hn::Mul(m, m)));
                const auto a = hn::Div(num, den);
                hn::StoreU(hn::IfThenElseZero(any, one), d, has + x);
                hn::StoreU(hn::IfThenElseZero(any, a), d, A + x);
                hn::StoreU(hn::IfThenElseZero(any, hn::Div(hn::Sub(sP, hn::Mul(a, sI)), m)), d, B + x);
            });
        }
        // Pass 2 for row y - r: A and B averaged over the windows (with a model) that cover each pixel, then
        // q = A I + B at its valid pixels. Those windows are centred on rows y - 2r .. y.
        slideColumns(models, kModels, col2.data(), W, y < H ? y : -1, y - 2 * r - 1);
        const int out = y - r;
        if (out < 0) continue;
        prefixSums<kModels>(col2.data(), prefix.data(), W);
        const double *pHas = prefix.data(), *pA = pHas + P, *pB = pA + P;
        const Pixel* g = guide.ptr<Pixel>(out);
        forEachX<float>(W, [&](auto dt, std::size_t x) { hn::StoreU(intensities(dt, g, x, scale), dt, intensity.data() + x); });
        const std::uint8_t* v = valid.ptr<std::uint8_t>(out);
        float* q = disparity.ptr<float>(out);
        forEachWindow(W, r, [&](auto d, std::size_t x, std::size_t lo, std::size_t hi) {
            auto sum = [&](const double* p) { return hn::Sub(hn::LoadU(d, p + hi), hn::LoadU(d, p + lo)); };
            const hn::Rebind<float, decltype(d)> df;
            const auto i = hn::PromoteTo(d, hn::LoadU(df, intensity.data() + x));
            const auto value = hn::Div(hn::Add(hn::Mul(sum(pA), i), sum(pB)), hn::Max(sum(pHas), hn::Set(d, 1.0)));
            // Only the usable pixels are stored to: the others keep what they hold, untouched.
            hn::BlendedStore(hn::DemoteTo(df, value), usable(df, v, hn::LoadU(df, q + x), x), df, q + x);
        });
    }
}

void GuidedFilterImpl(const cv::Mat& guide, cv::Mat& disparity, const cv::Mat& valid, int radius, double epsilon) {
    if (guide.depth() == CV_16U) guidedRows<std::uint16_t>(guide, disparity, valid, radius, epsilon);
    else guidedRows<std::uint8_t>(guide, disparity, valid, radius, epsilon);
}

}  // namespace HWY_NAMESPACE
}  // namespace parallax::filter
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace parallax::filter {

HWY_EXPORT(GuidedFilterImpl);

void guidedFilter(const cv::Mat& guide, cv::Mat& disparity, const cv::Mat& valid, int radius, double epsilon) {
    CV_Assert(guide.channels() == 1 && (guide.depth() == CV_8U || guide.depth() == CV_16U) && disparity.type() == CV_32FC1 &&
              valid.type() == CV_8UC1 && disparity.size() == guide.size() && valid.size() == guide.size() && radius >= 0);
    HWY_DYNAMIC_DISPATCH(GuidedFilterImpl)(guide, disparity, valid, radius, epsilon);
}

}  // namespace parallax::filter
#endif
