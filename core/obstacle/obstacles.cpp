#include "obstacle/obstacles.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace parallax::obstacle {

double ThresholdParams::lookahead(double v) const {
    if (!(v > 0)) v = 0;  // NaN, negative: hovering
    const double d = v * reactionS + v * v / (2 * brakeMps2) + marginM;
    return std::clamp(d, minM, std::max(minM, maxM));
}

void reproject(const cv::Mat& disparity, const cv::Mat& valid, const cv::Mat& Q, cv::Mat& points, cv::Mat& depth) {
    // [X Y Z W]^T = Q [x y d 1]^T, point = (X, Y, Z) / W: the arithmetic of cv::reprojectImageTo3D (a test
    // holds them equal), fused with the depth so each pixel is touched once.
    double q[4][4];
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) q[i][j] = Q.at<double>(i, j);
    points.create(disparity.size(), CV_32FC3);
    depth.create(disparity.size(), CV_32FC1);
    constexpr float kInf = std::numeric_limits<float>::infinity();
    for (int y = 0; y < disparity.rows; ++y) {
        const float* d = disparity.ptr<float>(y);
        const std::uint8_t* v = valid.ptr<std::uint8_t>(y);
        cv::Vec3f* p = points.ptr<cv::Vec3f>(y);
        float* z = depth.ptr<float>(y);
        for (int x = 0; x < disparity.cols; ++x) {
            if (!v[x] || !(d[x] > 0)) {
                p[x] = {kInf, kInf, kInf};
                z[x] = kInf;
                continue;
            }
            const double X = q[0][0] * x + q[0][1] * y + q[0][2] * d[x] + q[0][3];
            const double Y = q[1][0] * x + q[1][1] * y + q[1][2] * d[x] + q[1][3];
            const double Z = q[2][0] * x + q[2][1] * y + q[2][2] * d[x] + q[2][3];
            const double W = q[3][0] * x + q[3][1] * y + q[3][2] * d[x] + q[3][3];
            const double iw = W != 0 ? 1.0 / W : 0.0;
            p[x] = {static_cast<float>(X * iw), static_cast<float>(Y * iw), static_cast<float>(Z * iw)};
            z[x] = W != 0 ? static_cast<float>(std::sqrt(X * X + Y * Y + Z * Z) * std::abs(iw)) : kInf;
        }
    }
}

cv::Mat thresholdDepth(const cv::Mat& depth, double lookaheadM) {
    cv::Mat mask = depth < lookaheadM;  // inf (invalid) is never below
    return mask;
}

double outlineSpreadPx(const std::vector<cv::Point>& members, const cv::Rect& bbox, const cv::Mat& guide, int searchPx) {
    if (guide.empty() || guide.channels() != 1 || (guide.depth() != CV_8U && guide.depth() != CV_16U) || members.empty() ||
        searchPx <= 0)
        return 0;
    const cv::Rect image({0, 0}, guide.size());
    if (!image.contains(bbox.tl()) || !image.contains(bbox.br() - cv::Point(1, 1))) return 0;
    // Only where the strongest step lies counts, never its size, so a 16-bit image's levels need no scaling.
    auto value = [&](cv::Point p) {
        return guide.depth() == CV_16U ? static_cast<double>(guide.at<std::uint16_t>(p)) : static_cast<double>(guide.at<std::uint8_t>(p));
    };
    std::vector<int> left(static_cast<std::size_t>(bbox.height), INT_MAX), right(static_cast<std::size_t>(bbox.height), INT_MIN);
    std::vector<int> top(static_cast<std::size_t>(bbox.width), INT_MAX), bottom(static_cast<std::size_t>(bbox.width), INT_MIN);
    for (const auto& p : members) {
        const auto r = static_cast<std::size_t>(p.y - bbox.y), c = static_cast<std::size_t>(p.x - bbox.x);
        left[r] = std::min(left[r], p.x);
        right[r] = std::max(right[r], p.x);
        top[c] = std::min(top[c], p.y);
        bottom[c] = std::max(bottom[c], p.y);
    }
    std::vector<double> offsets;
    auto strongestStep = [&](cv::Point from, cv::Point inward) {
        double best = -1;
        int at = 0;
        for (int k = 0; k <= searchPx; ++k) {
            const cv::Point a = from + inward * k, b = a - inward;  // b: one step outside a
            if (!image.contains(a) || !image.contains(b)) break;
            const double step = std::abs(value(a) - value(b));
            if (step > best) {
                best = step;
                at = k;
            }
        }
        if (best > 0) offsets.push_back(at);
    };
    for (int r = 0; r < bbox.height; ++r) {
        if (left[static_cast<std::size_t>(r)] == INT_MAX) continue;
        strongestStep({left[static_cast<std::size_t>(r)], bbox.y + r}, {1, 0});
        strongestStep({right[static_cast<std::size_t>(r)], bbox.y + r}, {-1, 0});
    }
    for (int c = 0; c < bbox.width; ++c) {
        if (top[static_cast<std::size_t>(c)] == INT_MAX) continue;
        strongestStep({bbox.x + c, top[static_cast<std::size_t>(c)]}, {0, 1});
        strongestStep({bbox.x + c, bottom[static_cast<std::size_t>(c)]}, {0, -1});
    }
    if (offsets.empty()) return 0;
    std::nth_element(offsets.begin(), offsets.begin() + static_cast<std::ptrdiff_t>(offsets.size() / 2), offsets.end());
    return offsets[offsets.size() / 2];
}

namespace {

template <typename T>
T quantileOf(std::vector<T>& values, double q) {  // reorders values; q in [0, 1]
    const auto k = static_cast<std::ptrdiff_t>(std::lround(std::clamp(q, 0.0, 1.0) * static_cast<double>(values.size() - 1)));
    std::nth_element(values.begin(), values.begin() + k, values.end());
    return values[static_cast<std::size_t>(k)];
}

/// The share of a component's members (by distance from its axis) that its outline's reach is taken from: 1 % of
/// stray outline pixels trimmed.
constexpr double kOutlineQuantile = 0.99;

struct Sphere {
    cv::Vec3d center;
    double radius = 0;
};

// The sphere model of one component from its visible surface.
//  Members it trusts: within the depth band around the median depth and, when the eroded core keeps any of
//  them, in the core (the outline minus the matcher's spread).
//  Centre: on the ray that bisects the angles the trusted members span (exact for a sphere, whose silhouette
//  is a cone about the centre's ray; for boxes within a few percent), one narrower half-extent behind the
//  near surface (exact for a sphere, whose nearest point is D - R; boxes and poles are about as deep as their
//  narrower side), and no more than the radius behind it (the sphere holds the near surface). The angles are each point's x/z and y/z, its pixel's ray whatever its depth: the rim's
//  depth noise, multiplied by the rim's distance from the optical axis, moved a 3D bounding box's middle
//  sideways (0.13 m at 2.6 m). The near surface is the 5th percentile of the trusted depths, so neither
//  stray pixels nor the window-mixed outline (ground in front of a box's foot) pull the centre forward.
//  Radius: the trusted member at the radius quantile of their distances from the centre (1 = the farthest).
//  Along the viewing ray a member cannot lie farther from the centre than the assumed depth (matching noise
//  scatters depth far more than position), and no farther than the silhouette's shape allows (below), so that
//  component is clamped.
//  Both the half-extent and the radius get back the part of the eroded margin that was object.
Sphere fitSphere(const std::vector<cv::Point>& px, const cv::Rect& bbox, const cv::Mat& points, const cv::Mat& depth,
                 const cv::Mat& core, const DetectParams& params, int silhouetteMarginPx, double focalPx, const cv::Mat& guide) {
    std::vector<float> depths;
    depths.reserve(px.size());
    for (const auto& p : px) depths.push_back(depth.at<float>(p));
    const double median = quantileOf(depths, 0.5);
    const bool hasCore = std::any_of(px.begin(), px.end(), [&](const cv::Point& p) { return core.at<std::uint8_t>(p) != 0; });
    std::vector<cv::Vec3d> trusted;
    std::vector<float> trustedDepths;
    for (const auto& p : px) {
        const float z = depth.at<float>(p);
        if (std::abs(z - median) > params.depthBandM || (hasCore && !core.at<std::uint8_t>(p))) continue;
        const cv::Vec3f q = points.at<cv::Vec3f>(p);
        trusted.emplace_back(q[0], q[1], q[2]);
        trustedDepths.push_back(z);
    }
    if (trusted.empty()) return {};

    // Sideways extents (x, y) and the angles spanned (as slopes x/z, y/z).
    cv::Vec2d lo(HUGE_VAL, HUGE_VAL), hi(-HUGE_VAL, -HUGE_VAL), slopeLo = lo, slopeHi = hi;
    for (const auto& v : trusted)
        for (int a = 0; a < 2; ++a) {
            lo[a] = std::min(lo[a], v[a]);
            hi[a] = std::max(hi[a], v[a]);
            slopeLo[a] = std::min(slopeLo[a], v[a] / v[2]);
            slopeHi[a] = std::max(slopeHi[a], v[a] / v[2]);
        }
    // The core lost silhouetteMarginPx of the outline; of that, what lies outside the object's image edges was
    // the matcher's spread, not the object (low-texture rims spread most: 4-5 px on the sample's sphere, 1-2 px
    // on a textured box). The rest comes back, in metres at the object's depth.
    double marginBackM = 0;
    if (silhouetteMarginPx > 0 && hasCore && focalPx > 0)
        marginBackM = (silhouetteMarginPx - outlineSpreadPx(px, bbox, guide, 2 * silhouetteMarginPx)) * median / focalPx;
    const double halfNarrow = std::max(0.0, 0.5 * std::min(hi[0] - lo[0], hi[1] - lo[1]) + marginBackM);
    const double nearSurface = quantileOf(trustedDepths, 0.05);
    auto bisector = [&](int a) { return std::tan(0.5 * (std::atan(slopeLo[a]) + std::atan(slopeHi[a]))); };
    const cv::Vec3d ray = cv::normalize(cv::Vec3d(bisector(0), bisector(1), 1.0));

    Sphere s;
    s.center = ray * (nearSurface + halfNarrow);
    std::vector<double> lateral, along;
    lateral.reserve(trusted.size());
    along.reserve(trusted.size());
    for (const auto& point : trusted) {
        const cv::Vec3d v = point - s.center;
        along.push_back(v.dot(ray));
        lateral.push_back(std::sqrt(std::max(0.0, v.dot(v) - along.back() * along.back())));
    }
    // How far a member may lie in front of (or behind) the centre, from the silhouette's shape: a box's corners reach
    // beyond its inscribed circle and lie on its front face, half its depth in front of the centre; a sphere's rim is
    // its inscribed circle and lies on its equator, level with the centre. Reach r beyond the inscribed half-extent h
    // allows sqrt(r^2 - h^2) (h for a square, more is held at h; 0 for a disc). The depth a matcher reads at the rim
    // cannot tell them apart: SGM reads a curved low-texture surface flat, its rim as near as its middle.
    // Only window matchers leave stray outline pixels (silhouetteMarginPx > 0); exact disparity keeps every corner.
    const bool stray = silhouetteMarginPx > 0;
    std::vector<double> byReach = lateral;
    const double outline = quantileOf(byReach, stray ? kOutlineQuantile : 1.0) + marginBackM;
    const double depthLimit = std::min(halfNarrow, std::sqrt(std::max(0.0, outline * outline - halfNarrow * halfNarrow)));
    std::vector<double> reach(trusted.size());
    for (std::size_t i = 0; i < trusted.size(); ++i) reach[i] = std::hypot(lateral[i], std::clamp(along[i], -depthLimit, depthLimit));
    s.radius = quantileOf(reach, stray ? params.radiusQuantile : 1.0);
    s.radius = std::max(0.0, s.radius + marginBackM);
    // The sphere holds the near surface: its centre is no more than one radius behind it.
    s.center = ray * (nearSurface + std::min(halfNarrow, s.radius));
    return s;
}

}  // namespace

std::vector<Obstacle> detectObstacles(const cv::Mat& mask, const cv::Mat& points, const cv::Mat& depth, const DetectParams& params,
                                      double speedMps, cv::Mat& labels, int silhouetteMarginPx, double focalPx, const cv::Mat& guide) {
    cv::Mat stats, centroids;
    const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    cv::Mat core = mask;
    if (silhouetteMarginPx > 0 && focalPx > 0)
        cv::erode(mask, core, cv::getStructuringElement(cv::MORPH_RECT, {2 * silhouetteMarginPx + 1, 2 * silhouetteMarginPx + 1}));
    std::vector<std::vector<cv::Point>> members(static_cast<std::size_t>(n));
    for (int y = 0; y < labels.rows; ++y) {
        const int* l = labels.ptr<int>(y);
        for (int x = 0; x < labels.cols; ++x)
            if (l[x] > 0 && stats.at<int>(l[x], cv::CC_STAT_AREA) >= params.minAreaPx) members[static_cast<std::size_t>(l[x])].emplace_back(x, y);
    }
    std::vector<Obstacle> out;
    for (int i = 1; i < n; ++i) {
        const auto& px = members[static_cast<std::size_t>(i)];
        if (px.empty()) continue;
        Obstacle o;
        o.id = i;
        o.pixels = static_cast<int>(px.size());
        o.bbox = {stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP), stats.at<int>(i, cv::CC_STAT_WIDTH),
                  stats.at<int>(i, cv::CC_STAT_HEIGHT)};
        o.center2d = {centroids.at<double>(i, 0), centroids.at<double>(i, 1)};
        for (const auto& p : px) o.radius2d = std::max(o.radius2d, std::hypot(p.x - o.center2d.x, p.y - o.center2d.y));
        o.nearestM = std::numeric_limits<double>::infinity();
        for (const auto& p : px) o.nearestM = std::min(o.nearestM, static_cast<double>(depth.at<float>(p)));
        const Sphere sphere = fitSphere(px, o.bbox, points, depth, core, params, silhouetteMarginPx, focalPx, guide);
        // Physical size: a speck a few pixels across near the camera is no obstacle (a NaN radius is kept).
        if (2 * sphere.radius < params.minSizeM) continue;
        o.centerM = sphere.center;
        o.radiusM = sphere.radius;
        o.ttcS = speedMps > 0 ? o.nearestM / speedMps : std::numeric_limits<double>::infinity();
        out.push_back(o);
    }
    return out;
}

void ObstacleTracker::assign(std::vector<Obstacle>& obstacles, double gateM, double forwardMotionM) {
    struct Pair {
        double distance;
        std::size_t current, previous;
    };
    std::vector<Pair> pairs;
    for (std::size_t i = 0; i < obstacles.size(); ++i)
        for (std::size_t j = 0; j < m_previous.size(); ++j) {
            cv::Vec3d predicted = m_previous[j].centerM;
            predicted[2] -= forwardMotionM;  // the camera moved forward: static things come nearer
            const double d = cv::norm(obstacles[i].centerM - predicted);
            if (d <= gateM) pairs.push_back({d, i, j});
        }
    std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.distance < b.distance; });
    std::vector<bool> taken(m_previous.size(), false), done(obstacles.size(), false);
    std::vector<int> ids(obstacles.size(), 0);
    for (const auto& p : pairs) {
        if (taken[p.previous] || done[p.current]) continue;
        taken[p.previous] = done[p.current] = true;
        ids[p.current] = m_previous[p.previous].id;
    }
    for (std::size_t i = 0; i < obstacles.size(); ++i) obstacles[i].id = done[i] ? ids[i] : m_nextId++;
    m_previous = obstacles;
}

}  // namespace parallax::obstacle
