#include "filter/filters.hpp"

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace parallax::filter {
namespace {

cv::Mat boxSum(const cv::Mat& m, int radius) {
    cv::Mat out;
    cv::boxFilter(m, out, CV_32F, {2 * radius + 1, 2 * radius + 1}, {-1, -1}, false, cv::BORDER_CONSTANT);
    return out;
}

}  // namespace

void guidedFilter(const cv::Mat& guide, cv::Mat& disparity, const cv::Mat& valid, int radius, double epsilon) {
    cv::Mat I, w, p;
    guide.convertTo(I, CV_32F, guide.depth() == CV_16U ? 1.0 / 65535.0 : 1.0 / 255.0);
    valid.convertTo(w, CV_32F, 1.0 / 255.0);
    disparity.copyTo(p);
    p.setTo(0, valid == 0);  // invalid values (inf) must not enter the sums
    // Pass 1: statistics of each window over its valid pixels only, then the coefficients A and B.
    const cv::Mat wI = w.mul(I);
    const cv::Mat n = boxSum(w, radius);
    const cv::Mat sI = boxSum(wI, radius), sP = boxSum(p, radius);  // p is already 0 where invalid
    const cv::Mat sII = boxSum(wI.mul(I), radius), sIP = boxSum(I.mul(p), radius);
    // Per window: weighted means, variance and covariance, then A = cov / (var + eps), B = mean_p - A mean_I;
    // windows without a valid pixel get no model (has = 0). One pass, no temporaries.
    cv::Mat A(I.size(), CV_32F), B(I.size(), CV_32F), has(I.size(), CV_32F);
    const float eps = static_cast<float>(epsilon);
    for (int y = 0; y < I.rows; ++y) {
        const float *pn = n.ptr<float>(y), *pi = sI.ptr<float>(y), *pp = sP.ptr<float>(y), *pii = sII.ptr<float>(y), *pip = sIP.ptr<float>(y);
        float *pa = A.ptr<float>(y), *pb = B.ptr<float>(y), *ph = has.ptr<float>(y);
        for (int x = 0; x < I.cols; ++x) {
            if (pn[x] < 0.5f) {
                pa[x] = pb[x] = ph[x] = 0.f;
                continue;
            }
            const float inv = 1.f / pn[x];
            const float mI = pi[x] * inv, mP = pp[x] * inv;
            const float a = (pip[x] * inv - mI * mP) / (pii[x] * inv - mI * mI + eps);
            pa[x] = a;
            pb[x] = mP - a * mI;
            ph[x] = 1.f;
        }
    }
    // Pass 2: average A and B over the windows (with a model) that cover each pixel; q = A I + B at valid pixels.
    const cv::Mat nA = boxSum(has, radius), sA = boxSum(A, radius), sB = boxSum(B, radius);
    for (int y = 0; y < I.rows; ++y) {
        const float *pn = nA.ptr<float>(y), *pa = sA.ptr<float>(y), *pb = sB.ptr<float>(y), *pi = I.ptr<float>(y);
        const std::uint8_t* v = valid.ptr<std::uint8_t>(y);
        float* out = disparity.ptr<float>(y);
        for (int x = 0; x < I.cols; ++x)
            if (v[x]) out[x] = (pa[x] * pi[x] + pb[x]) / std::max(pn[x], 1.f);
    }
}

void openDisparity(cv::Mat& disparity, const cv::Mat& valid, int size, KernelShape shape, cv::Mat& scratch) {
    const cv::Mat element = cv::getStructuringElement(shape == KernelShape::Cross ? cv::MORPH_CROSS : cv::MORPH_RECT, {size, size});
    disparity.setTo(0, valid == 0);
    // Outside the image counts as far (0), like invalid pixels.
    cv::erode(disparity, scratch, element, {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::dilate(scratch, disparity, element, {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    disparity.setTo(std::numeric_limits<float>::infinity(), valid == 0);
}

std::string readingProblem(const RangeReading& r, double maxAgeS) {
    if (!std::isfinite(r.distanceM) || r.distanceM <= 0) return "rejected: distance is not a positive number";
    if (!(r.ageS >= 0)) return "rejected: reading is from the future";
    if (r.ageS > maxAgeS) return "stale";
    return {};
}

std::vector<CullReport> cullWithRangeSensors(cv::Mat& disparity, cv::Mat& valid, const std::vector<RangeReading>& readings,
                                             const CullParams& params, double focalPx, double baselineM, cv::Point2d principal) {
    std::vector<CullReport> reports;
    for (const auto& r : readings) {
        CullReport rep{r.sensor, r.distanceM, "", 0};
        const bool isUltrasonic = r.sensor == "ultrasonic", isTof = r.sensor == "tof";
        if (!isUltrasonic && !isTof) {
            rep.status = "rejected: unknown sensor";
            reports.push_back(rep);
            continue;
        }
        const RangeSensorGeometry g = isUltrasonic ? params.ultrasonic() : params.tof();
        rep.status = readingProblem(r, params.maxAgeS);
        if (rep.status.empty() && r.distanceM >= g.maxRangeM) rep.status = "nothing in range";
        if (!rep.status.empty()) {
            reports.push_back(rep);
            continue;
        }
        rep.status = "applied";
        const double yaw = g.yawDeg * CV_PI / 180, pitch = g.pitchDeg * CV_PI / 180;
        const cv::Vec3d axis(std::sin(yaw) * std::cos(pitch), -std::sin(pitch), std::cos(yaw) * std::cos(pitch));
        const double cosHalf = std::cos(g.coneDeg * CV_PI / 360);
        const double limit = r.distanceM - params.toleranceM;
        for (int y = 0; y < disparity.rows; ++y) {
            float* d = disparity.ptr<float>(y);
            std::uint8_t* v = valid.ptr<std::uint8_t>(y);
            for (int x = 0; x < disparity.cols; ++x) {
                if (!v[x] || !(d[x] > 0)) continue;
                const cv::Vec3d ray((x - principal.x) / focalPx, (y - principal.y) / focalPx, 1.0);
                const double len = cv::norm(ray);
                if (ray.dot(axis) < cosHalf * len) continue;  // outside the cone
                const double distance = len * focalPx * baselineM / d[x];
                if (distance < limit) {
                    v[x] = 0;
                    d[x] = std::numeric_limits<float>::infinity();
                    ++rep.culled;
                }
            }
        }
        reports.push_back(rep);
    }
    return reports;
}

ModeSelector::Mode ModeSelector::update(const ModeParams& p, double speed, double nearest) {
    if (std::isfinite(nearest) && nearest > 0 && p.nearRangeM > 0 && nearest < p.nearRangeM) return m_mode = Mode::Slow;
    if (!std::isfinite(speed)) return m_mode;
    if (m_mode == Mode::Slow && speed > p.switchSpeedMps + p.hysteresisMps) m_mode = Mode::Fast;
    else if (m_mode == Mode::Fast && speed < p.switchSpeedMps - p.hysteresisMps) m_mode = Mode::Slow;
    return m_mode;
}

}  // namespace parallax::filter
