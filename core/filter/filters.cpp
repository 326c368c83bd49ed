#include "filter/filters.hpp"

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace parallax::filter {

void openDisparity(cv::Mat& disparity, const cv::Mat& valid, int size, KernelShape shape, double minValidShare, cv::Mat& scratch,
                   cv::Mat& count) {
    const cv::Mat element = cv::getStructuringElement(shape == KernelShape::Cross ? cv::MORPH_CROSS : cv::MORPH_RECT, {size, size});
    const cv::Mat invalid = valid == 0;
    constexpr float kInf = std::numeric_limits<float>::infinity();
    // Share 1: any hole makes the element far, so holes are disparity 0 in the erosion itself and no count is needed.
    // Below 1 holes are +inf (no part of the minimum) and the count of valid pixels decides. Either way outside the
    // image counts as far (0).
    const bool anyHoleIsFar = minValidShare >= 1.0;
    disparity.setTo(anyHoleIsFar ? 0.f : kInf, invalid);
    cv::erode(disparity, scratch, element, {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    if (!anyHoleIsFar) {
        // Far where the element holds too few valid pixels: specks among holes go, a dense surface with holes stays.
        const cv::Mat ones = (valid != 0) / 255;  // any non-zero mask value is valid, as `invalid` says
        if (shape == KernelShape::Square) {
            cv::boxFilter(ones, count, CV_32F, {size, size}, {-1, -1}, false, cv::BORDER_CONSTANT);
        } else {
            cv::Mat kernel;
            element.convertTo(kernel, CV_32F);
            cv::filter2D(ones, count, CV_32F, kernel, {-1, -1}, 0, cv::BORDER_CONSTANT);
        }
        const double needed = std::max(1.0, std::ceil(minValidShare * cv::countNonZero(element) - 1e-9));
        scratch.setTo(0, count < needed - 0.5);
        scratch.setTo(0, invalid);  // an invalid pixel spreads nothing in the dilation (with share 1 it eroded to 0)
    }
    cv::dilate(scratch, disparity, element, {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    disparity.setTo(kInf, invalid);
}

const char* name(RangeSensor sensor) { return sensor == RangeSensor::Ultrasonic ? "ultrasonic" : "tof"; }

std::optional<RangeSensor> rangeSensorOf(std::string_view id) {
    for (const RangeSensor s : {RangeSensor::Ultrasonic, RangeSensor::Tof})
        if (id == name(s)) return s;
    return std::nullopt;
}

const char* name(CullStatus status) {
    switch (status) {
        case CullStatus::Applied: return "applied";
        case CullStatus::Stale: return "stale";
        case CullStatus::NothingInRange: return "nothing in range";
        case CullStatus::RejectedNotPositive: return "rejected: distance is not a positive number";
        case CullStatus::RejectedFromTheFuture: return "rejected: reading is from the future";
        case CullStatus::RejectedUnknownSensor: return "rejected: unknown sensor";
    }
    return "?";
}

bool isRejected(CullStatus status) {
    return status == CullStatus::RejectedNotPositive || status == CullStatus::RejectedFromTheFuture || status == CullStatus::RejectedUnknownSensor;
}

std::optional<CullStatus> readingProblem(const RangeReading& r, double maxAgeS) {
    if (!std::isfinite(r.distanceM) || r.distanceM <= 0) return CullStatus::RejectedNotPositive;
    if (!(r.ageS >= 0)) return CullStatus::RejectedFromTheFuture;
    if (r.ageS > maxAgeS) return CullStatus::Stale;
    return std::nullopt;
}

cv::Rect coneFootprint(const cv::Vec3d& axis, double halfAngleRad, double focalPx, cv::Point2d principal, cv::Size size) {
    const cv::Rect image({0, 0}, size);
    // A cone of 180 deg or more is no ellipse on the image plane: the pixels in it lie outside its edge's image.
    if (!(halfAngleRad < CV_PI / 2)) return image;
    // Directions on the cone's edge: cos(h) axis + sin(h) (cos(phi) e1 + sin(phi) e2), with e1, e2 across the axis.
    const cv::Vec3d helper = std::abs(axis[1]) < 0.9 ? cv::Vec3d(0, 1, 0) : cv::Vec3d(1, 0, 0);
    const cv::Vec3d e1 = cv::normalize(axis.cross(helper)), e2 = axis.cross(e1);
    const double c = std::cos(halfAngleRad), sn = std::sin(halfAngleRad);
    double xLo = HUGE_VAL, xHi = -HUGE_VAL, yLo = HUGE_VAL, yHi = -HUGE_VAL;
    constexpr int kSteps = 720;  // the sampled extremes fall short of the true ones by under 0.01 px (simulated: 0.0054)
    for (int i = 0; i < kSteps; ++i) {
        const double phi = 2 * CV_PI * i / kSteps;
        const cv::Vec3d edge = c * axis + sn * (std::cos(phi) * e1 + std::sin(phi) * e2);
        // An edge at or behind the image plane (a cone reaching 90 deg off the optical axis): its footprint is unbounded.
        if (edge[2] < 1e-3) return image;
        const double x = principal.x + focalPx * edge[0] / edge[2], y = principal.y + focalPx * edge[1] / edge[2];
        xLo = std::min(xLo, x), xHi = std::max(xHi, x), yLo = std::min(yLo, y), yHi = std::max(yHi, y);
    }
    if (!(focalPx > 0) || !std::isfinite(xLo + xHi + yLo + yHi)) return image;
    // The footprint is convex (an ellipse), so its edge's samples bound it; a pixel of margin covers what falls between.
    const auto within = [](double v, int side) { return static_cast<int>(std::clamp(v, -2.0, side + 2.0)); };
    const cv::Rect bounds(cv::Point(within(std::floor(xLo), size.width) - 1, within(std::floor(yLo), size.height) - 1),
                          cv::Point(within(std::ceil(xHi), size.width) + 2, within(std::ceil(yHi), size.height) + 2));
    return bounds & image;
}

std::vector<CullReport> cullWithRangeSensors(cv::Mat& disparity, cv::Mat& valid, const std::vector<RangeReading>& readings,
                                             const CullParams& params, double focalPx, double baselineM, cv::Point2d principal) {
    std::vector<CullReport> reports;
    for (const auto& r : readings) {
        CullReport rep{r.sensor, r.distanceM, CullStatus::Applied, 0};
        const std::optional<RangeSensor> sensor = rangeSensorOf(r.sensor);
        if (!sensor) {
            rep.status = CullStatus::RejectedUnknownSensor;
            reports.push_back(rep);
            continue;
        }
        const RangeSensorGeometry g = *sensor == RangeSensor::Ultrasonic ? params.ultrasonic() : params.tof();
        std::optional<CullStatus> problem = readingProblem(r, params.maxAgeS);
        if (!problem && r.distanceM >= g.maxRangeM) problem = CullStatus::NothingInRange;
        if (problem) {
            rep.status = *problem;
            reports.push_back(rep);
            continue;
        }
        const double yaw = g.yawDeg * CV_PI / 180, pitch = g.pitchDeg * CV_PI / 180;
        const cv::Vec3d axis(std::sin(yaw) * std::cos(pitch), -std::sin(pitch), std::cos(yaw) * std::cos(pitch));
        const double halfAngle = g.coneDeg * CV_PI / 360, cosHalf = std::cos(halfAngle);
        const double limit = r.distanceM - params.toleranceM;
        const cv::Rect area = coneFootprint(axis, halfAngle, focalPx, principal, disparity.size());
        for (int y = area.y; y < area.y + area.height; ++y) {
            float* d = disparity.ptr<float>(y);
            std::uint8_t* v = valid.ptr<std::uint8_t>(y);
            for (int x = area.x; x < area.x + area.width; ++x) {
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
