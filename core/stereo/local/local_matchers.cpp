// Parallax's own local matchers: SAD, and census transform + sum of Hamming distances (SHD).
// This file prepares the inputs (depth, census planes, texture), splits the rows into bands for
// the thread pool and hands each band to the SIMD kernels in local_kernels_hwy.cpp.
#include <algorithm>
#include <opencv2/core.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "base/thread_pool.hpp"
#include "stereo/local/local_kernels.hpp"
#include "stereo/sgm/sgm_kernels.hpp"
#include "stereo/matcher.hpp"

namespace parallax::stereo {
namespace {

int bitDepth(const cv::Mat& a, const cv::Mat& b) {
    if (a.depth() == CV_8U) return 8;
    double ma = 0, mb = 0;
    cv::minMaxLoc(a, nullptr, &ma);
    cv::minMaxLoc(b, nullptr, &mb);
    const double m = std::max(ma, mb);
    int bits = 1;
    while (bits < 16 && m >= static_cast<double>(1 << bits)) ++bits;
    return bits;
}

/// Window sums of |I(x+1) - I(x)| (0 in the last column), for the texture threshold.
cv::Mat textureSums(const cv::Mat& grey, int radius) {
    cv::Mat g32;
    grey.convertTo(g32, CV_32S);
    // Integral image of the gradient magnitude, 64-bit so 16-bit input cannot overflow.
    std::vector<long long> integral(static_cast<std::size_t>(grey.rows + 1) * (grey.cols + 1), 0);
    const auto at = [&](int y, int x) -> long long& { return integral[static_cast<std::size_t>(y) * (grey.cols + 1) + x]; };
    for (int y = 0; y < grey.rows; ++y) {
        const int* in = g32.ptr<int>(y);
        long long rowSum = 0;
        for (int x = 0; x < grey.cols; ++x) {
            rowSum += x + 1 < grey.cols ? std::abs(in[x + 1] - in[x]) : 0;
            at(y + 1, x + 1) = at(y, x + 1) + rowSum;
        }
    }
    cv::Mat sums(grey.size(), CV_32S, cv::Scalar(0));
    for (int y = radius; y < grey.rows - radius; ++y)
        for (int x = radius; x < grey.cols - radius; ++x) {
            const long long s = at(y + radius + 1, x + radius + 1) - at(y - radius, x + radius + 1) - at(y + radius + 1, x - radius) +
                                at(y - radius, x - radius);
            sums.at<int>(y, x) = static_cast<int>(std::min<long long>(s, 0x7FFFFFFF));
        }
    return sums;
}

/// Marks invalid the pixels of `disparity` whose (2 radius + 1)^2 window of `grey` is all `white` or all 0
/// (refine.reject_clipped). Only pixels with a disparity are judged; their windows lie inside the image. The window is
/// the matching window (census: the SHD window, not the reach of its census strings).
void rejectClippedWindows(const cv::Mat& grey, int radius, int white, cv::Mat& disparity) {
    double darkest = 0, brightest = 0;
    // One pass finds a frame with no pixel at either level (then nothing can be clipped); a rectified view's black
    // corners or one specular highlight already need the morphology.
    cv::minMaxLoc(grey, &darkest, &brightest);
    const cv::Mat element = cv::getStructuringElement(cv::MORPH_RECT, {2 * radius + 1, 2 * radius + 1});
    cv::Mat extreme;
    if (brightest >= white) {
        cv::erode(grey, extreme, element, {-1, -1}, 1, cv::BORDER_REPLICATE);
        disparity.setTo(kInvalidDisparity, extreme == white);
    }
    if (darkest <= 0) {
        cv::dilate(grey, extreme, element, {-1, -1}, 1, cv::BORDER_REPLICATE);
        disparity.setTo(kInvalidDisparity, extreme == 0);
    }
}

class LocalMatcher : public Matcher {
public:
    LocalMatcher(const StereoParams& stereo, const RefineParams& refine, SharedPool pool)
        : m_stereo(stereo), m_refine(refine), m_poolHolder(pool ? std::move(pool) : std::make_shared<ThreadPool>(stereo.threads)),
          m_pool(*m_poolHolder) {}

    Status compute(const cv::Mat& left, const cv::Mat& right, DisparityMap& out) override {
        if (left.size() != right.size() || left.type() != right.type())
            return Status::error(name() + ": left and right images differ in size or type");
        if (left.type() != CV_8UC1 && left.type() != CV_16UC1) return Status::error(name() + ": needs 8-bit or 16-bit grey images");
        local::MatchJob job;
        job.width = left.cols;
        job.height = left.rows;
        job.minDisparity = m_stereo.minDisparity;
        job.numDisparities = m_stereo.numDisparities;
        job.uniqueness = m_refine.uniqueness;
        job.flatCostShare = m_refine.flatCostShare;
        job.lrMaxDiff = m_refine.lrCheck;
        job.lrSubpixelNeighbour = m_refine.lrSubpixelNeighbour;
        job.subpixel = m_refine.subpixel;
        job.partialLeftBorder = m_refine.partialLeftBorder;
        if (Status s = prepare(left, right, job); !s) return s;
        cv::Mat texture;
        if (m_refine.textureThreshold > 0) {
            texture = textureSums(left, job.radius);
            job.texture = reinterpret_cast<const std::uint32_t*>(texture.ptr<int>(0));
            job.textureThreshold = static_cast<std::uint32_t>(m_refine.textureThreshold);
        }
        out.minDisparity = m_stereo.minDisparity;
        out.numDisparities = m_stereo.numDisparities;
        out.disparity16.create(left.size(), CV_16S);
        job.disparity = out.disparity16.ptr<std::int16_t>(0);
        matchAll(job, left);
        if (m_refine.rejectClipped) rejectClippedWindows(left, job.radius, (1 << bitDepth(left, right)) - 1, out.disparity16);
        // Small islands unlike their surroundings are mismatches (noise in the sky or on a plain wall matches by
        // chance, and the left-right check lets some through); real surfaces are larger than the window.
        if (m_refine.speckleWindow > 0)
            cv::filterSpeckles(out.disparity16, kInvalidDisparity, m_refine.speckleWindow, m_refine.speckleRange * kDisparityScale, m_speckleBuffer);
        out.valid = out.disparity16 != kInvalidDisparity;
        return Status::ok();
    }

protected:
    /// Computes job.disparity for every row: the local kernels in one band per thread.
    virtual void matchAll(const local::MatchJob& job, const cv::Mat& left) {
        const int bands = std::min(m_pool.size(), std::max(1, left.rows / 16));
        m_pool.parallelFor(bands, [&](int b) {
            local::MatchJob band = job;
            band.rowBegin = left.rows * b / bands;
            band.rowEnd = left.rows * (b + 1) / bands;
            local::matchRows(band);
        });
    }

    /// Reversed copies of `rows` rows (see local::reverseRows), in bands over the pool.
    template <typename T>
    void reverseInBands(const T* src, int width, int rows, std::vector<T>& dst) {
        const std::size_t stride = static_cast<std::size_t>(width) + 2 * local::kReversedPad;
        dst.resize(stride * rows);
        const int bands = std::max(1, std::min(m_pool.size() * 2, rows / 8));
        m_pool.parallelFor(bands, [&](int b) {
            const int r0 = rows * b / bands, r1 = rows * (b + 1) / bands;
            local::reverseRows(src + static_cast<std::size_t>(r0) * width, static_cast<std::size_t>(width), width, r1 - r0,
                               dst.data() + static_cast<std::size_t>(r0) * stride);
        });
    }

    /// Fills the cost inputs of the job (images or census planes, radius).
    virtual Status prepare(const cv::Mat& left, const cv::Mat& right, local::MatchJob& job) = 0;

    StereoParams m_stereo;
    RefineParams m_refine;
    cv::Mat m_speckleBuffer;  ///< cv::filterSpeckles' work area, kept between frames
    SharedPool m_poolHolder;  ///< the pipeline's shared pool, or one of its own
    ThreadPool& m_pool;
};

class SadMatcher : public LocalMatcher {
public:
    SadMatcher(const StereoParams& s, const SadParams& p, const RefineParams& r, SharedPool pool) : LocalMatcher(s, r, std::move(pool)), m_params(p) {}
    std::string name() const override { return "sad"; }

private:
    Status prepare(const cv::Mat& left, const cv::Mat& right, local::MatchJob& job) override {
        job.radius = m_params.window / 2;
        m_left = left.isContinuous() ? left : left.clone();
        m_right = right.isContinuous() ? right : right.clone();
        job.imageStride = static_cast<std::size_t>(m_left.cols);
        job.reversedStride = static_cast<std::size_t>(left.cols) + 2 * local::kReversedPad;
        if (left.depth() == CV_8U) {
            job.kind = local::CostKind::Sad8;
            job.left8 = m_left.ptr<std::uint8_t>(0);
            job.right8 = m_right.ptr<std::uint8_t>(0);
            reverseInBands(job.right8, left.cols, left.rows, m_reversed8);
            job.reversedRight = m_reversed8.data();
        } else {
            job.kind = local::CostKind::Sad16;
            job.pixelBits = bitDepth(left, right);
            job.left16 = m_left.ptr<std::uint16_t>(0);
            job.right16 = m_right.ptr<std::uint16_t>(0);
            reverseInBands(job.right16, left.cols, left.rows, m_reversed16);
            job.reversedRight = m_reversed16.data();
        }
        return Status::ok();
    }

    SadParams m_params;
    cv::Mat m_left, m_right;
    std::vector<std::uint8_t> m_reversed8;
    std::vector<std::uint16_t> m_reversed16;
};

class CensusMatcher : public LocalMatcher {
public:
    CensusMatcher(const StereoParams& s, const CensusParams& c, const ShdParams& shd, const RefineParams& r, SharedPool pool)
        : LocalMatcher(s, r, std::move(pool)), m_census(c), m_shd(shd) {}
    std::string name() const override { return "census"; }

protected:
    Status prepare(const cv::Mat& left, const cv::Mat& right, local::MatchJob& job) override {
        const int rc = m_census.window / 2;
        const int planes = local::censusWordCount(rc);
        job.kind = local::CostKind::Census;
        job.radius = m_shd.window / 2;
        job.censusRadius = rc;
        job.censusWords = planes;
        job.planeSize = left.total();
        const cv::Mat* views[2] = {&left, &right};
        // The transform writes every pixel but a border of rc; the border stays zero from the last
        // allocation of the same shape, so the 3-6 MB are cleared only when it changes.
        const bool reshape = m_planes[0].size() != job.planeSize * planes || m_planesRadius != rc;
        m_planesRadius = rc;
        for (int v = 0; v < 2; ++v) {
            if (reshape) m_planes[v].assign(job.planeSize * planes, 0);
            cv::Mat img;  // the opening goes into a new image: the views are the caller's pixels
            if (m_census.preOpening > 1)
                cv::morphologyEx(*views[v], img, cv::MORPH_OPEN,
                                 cv::getStructuringElement(cv::MORPH_RECT, {m_census.preOpening, m_census.preOpening}));
            else
                img = *views[v];
            img.convertTo(m_wide[v], CV_16U);
        }
        // Both views' transforms, in row bands over the pool.
        const int bands = std::max(1, std::min(m_pool.size() * 2, left.rows / 8));
        m_pool.parallelFor(2 * bands, [&](int task) {
            const int v = task % 2, b = task / 2;
            local::censusTransform(m_wide[v].ptr<std::uint16_t>(0), m_wide[v].step1(), left.cols, left.rows, rc, m_planes[v].data(),
                                   job.planeSize, left.rows * b / bands, left.rows * (b + 1) / bands);
        });
        job.censusLeft = m_planes[0].data();
        // Reversed right planes: plane p's rows follow each other, so row (p * height + y).
        job.reversedStride = static_cast<std::size_t>(left.cols) + 2 * local::kReversedPad;
        reverseInBands(m_planes[1].data(), left.cols, left.rows * planes, m_reversed);
        job.reversedRight = m_reversed.data();
        return Status::ok();
    }

    CensusParams m_census;
    ShdParams m_shd;
    cv::Mat m_wide[2];
    std::vector<std::uint16_t> m_planes[2];
    int m_planesRadius = -1;
    std::vector<std::uint16_t> m_reversed;
};

/// Semi-global matching over the census matcher's costs: the same census planes and refinements, the
/// aggregation of stereo/sgm instead of the SHD window, in bands fixed by the image height (sgm::bandCount).
class SgmMatcher : public CensusMatcher {
public:
    SgmMatcher(const StereoParams& s, const CensusParams& c, const SgmParams& sgm, const RefineParams& r, SharedPool pool)
        : CensusMatcher(s, c, ShdParams{}, r, std::move(pool)), m_sgm(sgm), m_censusWindow(c.window) {}
    std::string name() const override { return "sgm"; }

private:
    Status prepare(const cv::Mat& left, const cv::Mat& right, local::MatchJob& job) override {
        // The kernel is built for the census windows the registry allows (their 1, 2, 3, 5 or 8 words).
        if (m_censusWindow < 3 || m_censusWindow > 11 || m_censusWindow % 2 == 0)
            return Status::error("census.window " + std::to_string(m_censusWindow) + ": the semi-global matcher needs an odd window of 3 to 11");
        if (Status s = CensusMatcher::prepare(left, right, job); !s) return s;
        job.radius = job.censusRadius;  // no aggregation window: the texture threshold sums over the census window
        m_guide = left.depth() == CV_8U ? left : toGray8(left);
        return Status::ok();
    }

    void matchAll(const local::MatchJob& job, const cv::Mat&) override {
        sgm::SgmJob s;
        s.width = job.width;
        s.height = job.height;
        s.censusLeft = job.censusLeft;
        s.censusWords = job.censusWords;
        s.censusRadius = job.censusRadius;
        s.censusBits = m_censusWindow * m_censusWindow - 1;
        s.planeSize = job.planeSize;
        s.reversedRight = static_cast<const std::uint16_t*>(job.reversedRight);
        s.reversedStride = job.reversedStride;
        s.guide = m_guide.ptr<std::uint8_t>(0);
        s.guideStride = m_guide.step1();
        s.minDisparity = job.minDisparity;
        s.numDisparities = job.numDisparities;
        s.paths = m_sgm.paths == SgmPaths::Four ? 4 : m_sgm.paths == SgmPaths::Eight ? 8 : 5;
        s.p1 = m_sgm.p1;
        s.p2 = std::max(m_sgm.p2, m_sgm.p1 + 1);
        s.p2Adaptive = m_sgm.p2Adaptive;
        s.partialLeftBorder = job.partialLeftBorder;
        s.uniqueness = job.uniqueness;
        s.lrMaxDiff = m_sgm.lrCheck;  // its own: refine.lr_check is the local matchers'
        s.lrSubpixelNeighbour = job.lrSubpixelNeighbour;
        s.lrFromWinners = m_sgm.lrFromWinners;
        s.subpixel = job.subpixel;
        s.subpixelPenalty = sgm::subpixelPenaltyOf(s.paths, s.p1, m_sgm.subpixelP1Share);
        s.texture = job.texture;
        s.textureThreshold = job.textureThreshold;
        s.disparity = job.disparity;
        m_pool.parallelFor(sgm::bandCount(job.height), [&](int band) {
            sgm::SgmJob b = s;
            b.band = band;
            sgm::matchBand(b);
        });
    }

    SgmParams m_sgm;
    int m_censusWindow;
    cv::Mat m_guide;
};

}  // namespace

std::unique_ptr<Matcher> createSadMatcher(const StereoParams& stereo, const SadParams& sad, const RefineParams& refine, SharedPool pool) {
    return std::make_unique<SadMatcher>(stereo, sad, refine, std::move(pool));
}

std::unique_ptr<Matcher> createSgmMatcher(const StereoParams& stereo, const CensusParams& census, const SgmParams& sgm, const RefineParams& refine,
                                          SharedPool pool) {
    return std::make_unique<SgmMatcher>(stereo, census, sgm, refine, std::move(pool));
}

std::unique_ptr<Matcher> createCensusMatcher(const StereoParams& stereo, const CensusParams& census, const ShdParams& shd,
                                             const RefineParams& refine, SharedPool pool) {
    return std::make_unique<CensusMatcher>(stereo, census, shd, refine, std::move(pool));
}

}  // namespace parallax::stereo
