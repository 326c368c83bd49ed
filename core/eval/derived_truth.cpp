#include "eval/derived_truth.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <opencv2/core.hpp>

#include "ground/ground.hpp"

namespace parallax::eval {
namespace {

std::optional<GroundPlane> planeThrough(const cv::Vec3d& a, const cv::Vec3d& b, const cv::Vec3d& c) {
    cv::Vec3d n = (b - a).cross(c - a);
    const double length = cv::norm(n);
    if (length < 1e-9) return std::nullopt;
    n /= length;
    if (n[1] > 0) n = -n;  // up: against the camera's y
    return GroundPlane{n, -n.dot(a)};
}

/// Least squares through the inliers: the normal is the smallest eigenvector of their covariance.
GroundPlane refine(const std::vector<cv::Vec3d>& points) {
    cv::Vec3d mean(0, 0, 0);
    for (const auto& p : points) mean += p;
    mean /= static_cast<double>(points.size());
    cv::Matx33d cov = cv::Matx33d::zeros();
    for (const auto& p : points) {
        const cv::Vec3d d = p - mean;
        cov += d * d.t();
    }
    cv::Mat values, vectors;
    cv::eigen(cv::Mat(cov), values, vectors);  // descending: the last row is the normal
    cv::Vec3d n(vectors.at<double>(2, 0), vectors.at<double>(2, 1), vectors.at<double>(2, 2));
    if (n[1] > 0) n = -n;
    return {n, -n.dot(mean)};
}

}  // namespace

Result<DerivedTruth> deriveTruth(const cv::Mat& disparity, const ground::ViewGeometry& view, double cy, const TruthParams& params,
                                 const ground::RegionParams& regionParams, const cv::Mat& knownClasses) {
    if (disparity.empty() || disparity.type() != CV_32F) return Status::error("derived truth: the disparity must be CV_32F");
    if (!knownClasses.empty() && (knownClasses.type() != CV_8U || knownClasses.size() != disparity.size()))
        return Status::error("derived truth: the known classes must be 8-bit and the size of the disparity");
    if (!(view.focalPx > 0) || !(view.baselineM > 0)) return Status::error("derived truth: the camera's f and B must be positive");
    const double fb = view.focalPx * view.baselineM;
    DerivedTruth truth;
    cv::Mat valid(disparity.size(), CV_8U, cv::Scalar(0));  // where the truth has a disparity
    cv::Mat points(disparity.size(), CV_64FC3, cv::Scalar::all(0));
    std::vector<cv::Vec3d> candidates;  // below the horizon and nearer than z_f: where the ground can be
    for (int v = 0; v < disparity.rows; ++v)
        for (int u = 0; u < disparity.cols; ++u) {
            const float d = disparity.at<float>(v, u);
            if (!std::isfinite(d) || d <= 0) continue;
            valid.at<std::uint8_t>(v, u) = 255;
            const double z = fb / d;
            const cv::Vec3d p((u - view.cx) * z / view.focalPx, (v - cy) * z / view.focalPx, z);
            points.at<cv::Vec3d>(v, u) = p;
            const bool knownGround = knownClasses.empty() || knownClasses.at<std::uint8_t>(v, u) == ground::kRoad;
            if (v > cy && z <= params.farthestM && knownGround) candidates.push_back(p);
        }
    if (candidates.size() < 50) return Status::error("derived truth: " + std::to_string(candidates.size()) + " truth points below the horizon (50 needed)");

    // RANSAC over near-level planes; the one most points support wins, then a least-squares refit on its inliers.
    const double minUp = std::cos(params.maxTiltDeg * M_PI / 180);
    std::mt19937 random(params.seed);
    std::uniform_int_distribution<std::size_t> pick(0, candidates.size() - 1);
    std::optional<GroundPlane> best;
    int bestSupport = 0;
    for (int i = 0; i < params.iterations; ++i) {
        const auto plane = planeThrough(candidates[pick(random)], candidates[pick(random)], candidates[pick(random)]);
        if (!plane || -plane->normal[1] < minUp || plane->offset <= 0) continue;  // level-ish, and below the camera
        int support = 0;
        for (const auto& p : candidates) support += std::abs(plane->heightOf(p)) <= params.inlierM;
        if (support > bestSupport) bestSupport = support, best = plane;
    }
    if (!best) return Status::error("derived truth: no ground plane within " + std::to_string(params.maxTiltDeg) + " deg of level");
    std::vector<cv::Vec3d> inliers;
    for (const auto& p : candidates)
        if (std::abs(best->heightOf(p)) <= params.inlierM) inliers.push_back(p);
    truth.plane = inliers.size() >= 3 ? refine(inliers) : *best;
    truth.planeInliers = static_cast<int>(inliers.size());

    truth.classes = cv::Mat(disparity.size(), CV_8U, cv::Scalar(kNoTruth));
    for (int v = 0; v < disparity.rows; ++v)
        for (int u = 0; u < disparity.cols; ++u) {
            if (!valid.at<std::uint8_t>(v, u)) continue;
            const cv::Vec3d& p = points.at<cv::Vec3d>(v, u);
            // Below the band is the ground too (a dip, a LiDAR return through a gap): never an obstacle.
            const bool above = knownClasses.empty() ? truth.plane.heightOf(p) > params.roadBandM
                                                    : knownClasses.at<std::uint8_t>(v, u) == ground::kObstacle;
            truth.classes.at<std::uint8_t>(v, u) = p[2] > params.farthestM ? ground::kFree : above ? ground::kObstacle : ground::kRoad;
        }
    // The regions read free where the truth has nothing, and only the truth's disparities.
    cv::Mat regionClasses = truth.classes.clone(), regionDisparity(disparity.size(), CV_32F, cv::Scalar(0));
    regionClasses.setTo(ground::kFree, ~valid);
    disparity.copyTo(regionDisparity, valid);
    // The same flight level as the pipeline's, from the plane's horizon: the row where the camera's central column
    // looks along the plane (n . ((v - cy) / f, 1) = 0 in y and z); exact disparities, so no noise.
    const cv::Vec3d& n = truth.plane.normal;
    const auto level = std::abs(n[1]) > 1e-9 ? ground::flightLevelAt(cy - view.focalPx * n[2] / n[1], cy, view.focalPx, 0.0) : std::nullopt;
    truth.regions = ground::buildRegions(regionClasses, regionDisparity, view, regionParams, 0, valid, level);
    return truth;
}

ClassScores scoreClasses(const cv::Mat& predicted, const cv::Mat& truth) {
    ClassScores s;
    if (predicted.size() != truth.size() || predicted.type() != CV_8U || truth.type() != CV_8U) return s;
    long long roadHit = 0, roadSaid = 0, obstacleHit = 0, obstacleSaid = 0;
    for (int v = 0; v < truth.rows; ++v)
        for (int u = 0; u < truth.cols; ++u) {
            const std::uint8_t t = truth.at<std::uint8_t>(v, u), p = predicted.at<std::uint8_t>(v, u);
            if (t != ground::kRoad && t != ground::kObstacle) continue;
            s.truthRoad += t == ground::kRoad;
            s.truthObstacle += t == ground::kObstacle;
            roadSaid += p == ground::kRoad;
            obstacleSaid += p == ground::kObstacle;
            roadHit += p == ground::kRoad && t == ground::kRoad;
            obstacleHit += p == ground::kObstacle && t == ground::kObstacle;
        }
    auto share = [](long long a, long long b) { return b > 0 ? static_cast<double>(a) / static_cast<double>(b) : 0.0; };
    s.groundRecall = share(roadHit, s.truthRoad);
    s.groundPrecision = share(roadHit, roadSaid);
    s.obstacleRecall = share(obstacleHit, s.truthObstacle);
    s.obstaclePrecision = share(obstacleHit, obstacleSaid);
    return s;
}

SectorError sectorError(const ground::SectorsCm& sent, const ground::SectorsCm& truth, std::uint16_t maxDistanceCm) {
    SectorError e;
    std::vector<double> errors;
    int freeWhereBlocked = 0;
    auto metres = [&](std::uint16_t cm) { return std::min<double>(cm, maxDistanceCm); };
    for (std::size_t i = 0; i < truth.size(); ++i) {
        if (truth[i] == ground::kSectorUnknown) continue;  // outside the view, or the truth saw nothing there
        ++e.compared;
        const bool truthBlocked = truth[i] <= maxDistanceCm;
        e.truthBlocked += truthBlocked;
        if (sent[i] == ground::kSectorUnknown) {
            ++e.sentUnknown;
            continue;
        }
        if (truthBlocked && sent[i] > maxDistanceCm) ++freeWhereBlocked;
        errors.push_back(100.0 * std::abs(metres(sent[i]) - metres(truth[i])) / std::max<double>(1, maxDistanceCm));
    }
    if (!errors.empty()) {
        std::sort(errors.begin(), errors.end());
        e.medianPct = errors[errors.size() / 2];
        e.p95Pct = errors[std::min(errors.size() - 1, static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(errors.size()))) - 1)];
    }
    e.freeWhereBlocked = e.truthBlocked > 0 ? static_cast<double>(freeWhereBlocked) / e.truthBlocked : 0.0;
    return e;
}

}  // namespace parallax::eval
