/// OpenCV's StereoBM and StereoSGBM behind the Matcher interface: the reference matchers.
#include <algorithm>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "base/grey_scale.hpp"
#include "stereo/matcher.hpp"

namespace parallax::stereo {
namespace {

/// OpenCV searches multiples of 16; the engine's range is exact, so results beyond it are invalidated.
int openCvRange(int numDisparities) { return (numDisparities + 15) / 16 * 16; }

void normalise(const cv::Mat& raw, int minDisparity, int numDisparities, DisparityMap& out) {
    out.minDisparity = minDisparity;
    out.numDisparities = numDisparities;
    out.disparity16.create(raw.size(), CV_16S);
    out.valid.create(raw.size(), CV_8U);
    const int lo = minDisparity * kDisparityScale;
    const int hi = (minDisparity + numDisparities - 1) * kDisparityScale;
    for (int y = 0; y < raw.rows; ++y) {
        const auto* r = raw.ptr<std::int16_t>(y);
        auto* d = out.disparity16.ptr<std::int16_t>(y);
        auto* v = out.valid.ptr<std::uint8_t>(y);
        for (int x = 0; x < raw.cols; ++x) {
            const bool ok = r[x] >= lo && r[x] <= hi;
            d[x] = ok ? r[x] : kInvalidDisparity;
            v[x] = ok ? 255 : 0;
        }
    }
}

class BmMatcher : public Matcher {
public:
    BmMatcher(const StereoParams& s, const BmParams& p) : m_stereo(s) {
        m_bm = cv::StereoBM::create(openCvRange(s.numDisparities), p.blockSize);
        m_bm->setMinDisparity(s.minDisparity);
        m_bm->setPreFilterType(p.prefilterType == BmPrefilter::XSobel ? cv::StereoBM::PREFILTER_XSOBEL
                                                                      : cv::StereoBM::PREFILTER_NORMALIZED_RESPONSE);
        m_bm->setPreFilterSize(p.prefilterSize);
        m_bm->setPreFilterCap(p.prefilterCap);
        m_bm->setTextureThreshold(p.textureThreshold);
        m_bm->setUniquenessRatio(p.uniquenessRatio);
        m_bm->setSpeckleWindowSize(p.speckleWindow);
        m_bm->setSpeckleRange(p.speckleRange);
        m_bm->setDisp12MaxDiff(p.disp12MaxDiff);
    }
    std::string name() const override { return "bm"; }
    Status compute(const cv::Mat& left, const cv::Mat& right, DisparityMap& out) override {
        cv::Mat raw;
        try {
            m_bm->compute(toGray8(left), toGray8(right), raw);
        } catch (const cv::Exception& e) {
            return Status::error(std::string("StereoBM failed: ") + e.what());
        }
        normalise(raw, m_stereo.minDisparity, m_stereo.numDisparities, out);
        return Status::ok();
    }

private:
    StereoParams m_stereo;
    cv::Ptr<cv::StereoBM> m_bm;
};

class SgbmMatcher : public Matcher {
public:
    SgbmMatcher(const StereoParams& s, const SgbmParams& p) : m_stereo(s) {
        const int area = p.blockSize * p.blockSize;
        int mode = cv::StereoSGBM::MODE_SGBM;
        if (p.mode == SgbmMode::Hh) mode = cv::StereoSGBM::MODE_HH;
        if (p.mode == SgbmMode::Sgbm3Way) mode = cv::StereoSGBM::MODE_SGBM_3WAY;
        if (p.mode == SgbmMode::Hh4) mode = cv::StereoSGBM::MODE_HH4;
        const int p1 = p.p1 > 0 ? p.p1 : 8 * area;
        const int p2 = p.p2 > 0 ? p.p2 : std::max(32 * area, p1 + 1);
        m_sgbm = cv::StereoSGBM::create(s.minDisparity, openCvRange(s.numDisparities), p.blockSize, p1, p2, p.disp12MaxDiff,
                                        p.prefilterCap, p.uniquenessRatio, p.speckleWindow, p.speckleRange, mode);
    }
    std::string name() const override { return "sgbm"; }
    Status compute(const cv::Mat& left, const cv::Mat& right, DisparityMap& out) override {
        cv::Mat raw;
        try {
            m_sgbm->compute(toGray8(left), toGray8(right), raw);
        } catch (const cv::Exception& e) {
            return Status::error(std::string("StereoSGBM failed: ") + e.what());
        }
        normalise(raw, m_stereo.minDisparity, m_stereo.numDisparities, out);
        return Status::ok();
    }

private:
    StereoParams m_stereo;
    cv::Ptr<cv::StereoSGBM> m_sgbm;
};

}  // namespace

std::unique_ptr<Matcher> createBmMatcher(const StereoParams& stereo, const BmParams& bm) {
    cv::setNumThreads(stereo.threads > 0 ? stereo.threads : cv::getNumberOfCPUs());
    return std::make_unique<BmMatcher>(stereo, bm);
}

std::unique_ptr<Matcher> createSgbmMatcher(const StereoParams& stereo, const SgbmParams& sgbm) {
    cv::setNumThreads(stereo.threads > 0 ? stereo.threads : cv::getNumberOfCPUs());
    return std::make_unique<SgbmMatcher>(stereo, sgbm);
}

Result<std::unique_ptr<Matcher>> createMatcher(const MatcherSettings& s, SharedPool pool) {
    if (s.stereo.numDisparities < 1) return Status::error("stereo.num_disparities must be at least 1");
    try {
        switch (s.stereo.algorithm) {
            case Algorithm::Sad: return createSadMatcher(s.stereo, s.sad, s.refine, std::move(pool));
            case Algorithm::Census: return createCensusMatcher(s.stereo, s.census, s.shd, s.refine, std::move(pool));
            case Algorithm::Bm: return createBmMatcher(s.stereo, s.bm);
            case Algorithm::Sgbm: return createSgbmMatcher(s.stereo, s.sgbm);
            case Algorithm::Sgm: return createSgmMatcher(s.stereo, s.census, s.sgm, s.refine, std::move(pool));
        }
    } catch (const cv::Exception& e) {
        return Status::error(std::string("cannot create matcher: ") + e.what());
    }
    return Status::error("unknown stereo.algorithm");
}

Status checkImageFitsMatcher(cv::Size size, const MatcherSettings& m, const std::string& origin) {
    int window = 0;
    switch (m.stereo.algorithm) {
        case Algorithm::Sad: window = m.sad.window; break;
        case Algorithm::Census: window = m.shd.window + m.census.window - 1; break;  // SHD sums census windows
        case Algorithm::Bm: window = m.bm.blockSize; break;
        case Algorithm::Sgbm: window = m.sgbm.blockSize; break;
        case Algorithm::Sgm: window = m.census.window; break;
    }
    const int minWidth = m.stereo.minDisparity + m.stereo.numDisparities + window, minHeight = window;
    if (size.width < minWidth || size.height < minHeight)
        return Status::error(origin + ": image " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                             " is too small for the matcher: stereo.min_disparity + stereo.num_disparities + its window need at least " +
                             std::to_string(minWidth) + "x" + std::to_string(minHeight));
    return Status::ok();
}

int searchedDisparities(const MatcherSettings& settings, cv::Size size, double focalBaselinePxM) {
    MatcherSettings s = settings;
    s.stereo.numDisparities = settings.stereo.disparitiesFor(focalBaselinePxM);
    while (s.stereo.numDisparities > settings.stereo.numDisparities && !checkImageFitsMatcher(size, s, {}))
        s.stereo.numDisparities = std::max(settings.stereo.numDisparities, s.stereo.numDisparities - 16);
    return s.stereo.numDisparities;
}

/// Grey at the input's own depth (8 or 16 bit), as the matchers take it.
cv::Mat toGray(const cv::Mat& image) {
    cv::Mat grey = image;
    if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    else if (image.channels() == 4) cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
    return grey;
}

cv::Mat toGray8(const cv::Mat& image) {
    const cv::Mat grey = toGray(image);
    if (grey.depth() == CV_8U) return grey;
    cv::Mat out;
    grey.convertTo(out, CV_8U, eightBitScaleOf(grey));
    return out;
}

}  // namespace parallax::stereo
