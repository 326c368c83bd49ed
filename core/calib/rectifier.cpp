#include "calib/rectifier.hpp"

#include <algorithm>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace parallax::calib {

Status Rectifier::configure(const StereoCalibration& c, const RectifyParams& params) {
    if (Status s = c.check(); !s) return s;
    Rectifier next;
    next.m_size = c.imageSize;
    next.m_K1 = c.K1.clone();
    next.m_D1 = c.D1.clone();
    next.m_K2 = c.K2.clone();
    next.m_D2 = c.D2.clone();
    try {
        if (!params.enabled || c.isRectified()) {
            // Already rectified: Q follows directly from the shared camera matrix and the baseline.
            next.m_passThrough = true;
            const double f = c.K1.at<double>(0, 0), cx = c.K1.at<double>(0, 2), cy = c.K1.at<double>(1, 2);
            const double tx = c.T.at<double>(0);
            next.m_Q = (cv::Mat_<double>(4, 4) << 1, 0, 0, -cx, 0, 1, 0, -cy, 0, 0, 0, f, 0, 0, -1.0 / tx, 0);
            next.m_R1 = cv::Mat::eye(3, 3, CV_64F);
            next.m_R2 = cv::Mat::eye(3, 3, CV_64F);
            next.m_P1 = (cv::Mat_<double>(3, 4) << f, 0, cx, 0, 0, f, cy, 0, 0, 0, 1, 0);
            next.m_P2 = (cv::Mat_<double>(3, 4) << f, 0, cx, f * tx, 0, f, cy, 0, 0, 0, 1, 0);
        } else {
            cv::stereoRectify(c.K1, c.D1, c.K2, c.D2, c.imageSize, c.R, c.T, next.m_R1, next.m_R2, next.m_P1, next.m_P2,
                              next.m_Q, cv::CALIB_ZERO_DISPARITY, params.alpha, c.imageSize);
            cv::initUndistortRectifyMap(c.K1, c.D1, next.m_R1, next.m_P1, c.imageSize, CV_32FC1, next.m_map1x, next.m_map1y);
            cv::initUndistortRectifyMap(c.K2, c.D2, next.m_R2, next.m_P2, c.imageSize, CV_32FC1, next.m_map2x, next.m_map2y);
        }
    } catch (const cv::Exception& e) {
        return Status::error(c.origin + ": rectification failed: " + e.what());
    }
    if (!cv::checkRange(next.m_Q)) return Status::error(c.origin + ": rectification produced a non-finite Q matrix");
    // The self mask is drawn in the raw images and moves with them; nearest, so it stays a mask.
    const auto rectifiedMask = [&](const std::vector<Polygon>& polygons, const cv::Mat& mapX, const cv::Mat& mapY) {
        if (polygons.empty()) return cv::Mat();
        cv::Mat raw = rasterise(polygons, c.imageSize);
        if (next.m_passThrough) return raw;
        cv::Mat out;
        cv::remap(raw, out, mapX, mapY, cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(0));
        return out;
    };
    next.m_selfMaskLeft = rectifiedMask(c.selfMask.left, next.m_map1x, next.m_map1y);
    next.m_selfMaskRight = rectifiedMask(c.selfMask.right, next.m_map2x, next.m_map2y);
    // Depth is f B / d: a rectified focal length or baseline that is not positive would turn every depth around.
    if (!(next.focalPx() > 0) || !(next.baselineM() > 0))
        return Status::error(c.origin + ": rectification gives focal length " + std::to_string(next.focalPx()) + " px and baseline " +
                             std::to_string(next.baselineM()) + " m; both must be positive");
    *this = std::move(next);
    return Status::ok();
}

cv::Point2f Rectifier::rawPixelOf(CameraView view, cv::Point2f rectified) const {
    if (m_passThrough || !configured() || m_size.width < 2 || m_size.height < 2) return rectified;
    const int v = view == CameraView::Left ? 0 : 1;
    const cv::Mat& mx = mapX(v);
    const cv::Mat& my = mapY(v);
    const float x = std::clamp(rectified.x, 0.0f, static_cast<float>(m_size.width - 1));
    const float y = std::clamp(rectified.y, 0.0f, static_cast<float>(m_size.height - 1));
    const int x0 = std::min(static_cast<int>(x), m_size.width - 2), y0 = std::min(static_cast<int>(y), m_size.height - 2);
    const float fx = x - static_cast<float>(x0), fy = y - static_cast<float>(y0);
    auto at = [&](const cv::Mat& m) {
        const float top = m.at<float>(y0, x0) * (1 - fx) + m.at<float>(y0, x0 + 1) * fx;
        const float bottom = m.at<float>(y0 + 1, x0) * (1 - fx) + m.at<float>(y0 + 1, x0 + 1) * fx;
        return top * (1 - fy) + bottom * fy;
    };
    return {at(mx), at(my)};
}

cv::Point2f Rectifier::rectifiedPixelOf(CameraView view, cv::Point2f raw) const {
    if (m_passThrough || !configured()) return raw;
    const bool left = view == CameraView::Left;
    std::vector<cv::Point2f> in{raw}, out;
    // Iterated to convergence: OpenCV's default of 5 iterations is off by tenths of a pixel near a wide lens's corners.
    cv::undistortPoints(in, out, left ? m_K1 : m_K2, left ? m_D1 : m_D2, left ? m_R1 : m_R2, left ? m_P1 : m_P2,
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-9));
    return out[0];
}

Status Rectifier::rectify(const cv::Mat& left, const cv::Mat& right, cv::Mat& outLeft, cv::Mat& outRight) const {
    if (!configured()) return Status::error("rectifier has no calibration");
    for (const cv::Mat* m : {&left, &right})
        if (m->size() != m_size)
            return Status::error("frame size " + std::to_string(m->cols) + "x" + std::to_string(m->rows) +
                                 " does not match the calibration's " + std::to_string(m_size.width) + "x" +
                                 std::to_string(m_size.height));
    if (m_passThrough) {
        outLeft = left;
        outRight = right;
        return Status::ok();
    }
    cv::remap(left, outLeft, m_map1x, m_map1y, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    cv::remap(right, outRight, m_map2x, m_map2y, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    return Status::ok();
}

}  // namespace parallax::calib
