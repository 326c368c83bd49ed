// Fuzz target: calibration plausibility. The input is read as doubles for the image size, both camera matrices,
// the distortion, the rotation (as a Rodrigues vector, or raw) and the translation. Properties of every
// calibration that passes check(): the rectifier accepts it, its depths of positive disparities are positive
// and finite, and the sectors built from an obstacle at any disparity never read farther than it or free.
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <opencv2/calib3d.hpp>

#include "calib/calibration.hpp"
#include "calib/rectifier.hpp"
#include "ground/regions.hpp"

namespace {

struct Reader {
    const std::uint8_t* data;
    std::size_t size, at = 0;
    double next() {
        double v = 0;
        if (at + sizeof v <= size) std::memcpy(&v, data + at, sizeof v);
        at += sizeof v;
        return v;
    }
    /// A value near a typical one, so that most inputs reach the deeper checks: base * (1 + small), or raw.
    double near(double typical) {
        const double v = next();
        return std::isfinite(v) && std::abs(v) < 4 ? typical * (1 + v) : v;
    }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace parallax;
    Reader in{data, size};
    auto side = [&](double typical) {
        const double v = std::round(in.near(typical));
        return std::isfinite(v) ? std::clamp(v, 1.0, 4096.0) : typical;
    };
    const double w = side(320), h = side(240);
    calib::StereoCalibration c;
    c.origin = "fuzz";
    c.imageSize = {static_cast<int>(w), static_cast<int>(h)};
    c.K1 = (cv::Mat_<double>(3, 3) << in.near(300), in.next() * 1e-3, in.near(w / 2), 0, in.near(300), in.near(h / 2), 0, 0, 1);
    c.K2 = (in.next() > 0) ? c.K1.clone()
                           : (cv::Mat_<double>(3, 3) << in.near(300), 0, in.near(w / 2), 0, in.near(300), in.near(h / 2), 0, 0, 1);
    c.D1 = (cv::Mat_<double>(1, 5) << in.next() * 1e-3, in.next() * 1e-3, 0, 0, 0);
    c.D2 = c.D1.clone();
    cv::Mat rvec = (cv::Mat_<double>(3, 1) << in.next() * 1e-2, in.next() * 1e-2, in.next() * 1e-2);
    if (!cv::checkRange(rvec)) rvec = cv::Mat::zeros(3, 1, CV_64F);
    try {
        cv::Rodrigues(rvec, c.R);
    } catch (const cv::Exception&) {
        c.R = cv::Mat::eye(3, 3, CV_64F);
    }
    if (in.next() > 1) c.R.at<double>(0, 1) += in.next();  // sometimes not a rotation
    c.T = (cv::Mat_<double>(3, 1) << in.near(-0.1), in.next() * 1e-3, in.next() * 1e-3);
    if (!c.check()) return 0;
    calib::Rectifier rectifier;
    if (!rectifier.configure(c, {})) return 0;  // OpenCV may still refuse a valid but extreme rig; nothing to judge
    const double f = rectifier.focalPx(), b = rectifier.baselineM();
    if (!(f > 0) || !(b > 0) || !std::isfinite(f * b)) std::abort();
    ground::ViewGeometry view{c.imageSize.width, f, b, rectifier.principalPoint().x, 20.0};
    double yaw = in.next();
    yaw = std::isfinite(yaw) ? std::fmod(yaw, 180.0) : 0.0;  // the registry keeps sectors.mount_yaw_deg in range
    const std::uint16_t maxCm = ground::sectorMaxDistanceCm(view.farthestM);
    for (float d : {0.5f, 1.0f, 7.0f, 64.0f, 255.0f}) {
        const double z = f * b / d;
        if (!(z > 0)) std::abort();  // a positive disparity is always in front of the camera
        ground::GridRegion g;
        g.u1 = 0;
        g.u2 = c.imageSize.width;
        g.blocked = z < view.farthestM;
        g.zM = std::min(z, view.farthestM);
        const auto sectors = ground::toSectors({g}, view, yaw);
        // A blocked grid across the whole view: every sector in view reports at most z_f, none reads free.
        bool seen = false;
        for (auto s : sectors) {
            if (s == ground::kSectorUnknown) continue;
            seen = true;
            if (g.blocked && s > maxCm) std::abort();
            if (g.blocked && s + 1 < std::round(g.zM * 100)) std::abort();  // nearer than the plane's nearest point
        }
        if (!seen) std::abort();
    }
    return 0;
}
