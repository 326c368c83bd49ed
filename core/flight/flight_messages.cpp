#include "flight/flight_messages.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace parallax::flight {

mavlink::ObstacleDistance obstacleDistanceMessage(const ground::SectorsCm& sectorsCm, std::uint16_t maxDistanceCm,
                                                  const config::PipelineConfig& cfg, std::uint64_t timeUsec) {
    mavlink::ObstacleDistance m;
    m.timeUsec = timeUsec;
    m.minDistanceCm = static_cast<std::uint16_t>(cfg.mavlink.minDistanceCm);
    m.maxDistanceCm = maxDistanceCm;
    m.increment = static_cast<std::uint8_t>(ground::kSectorDeg);
    m.incrementF = static_cast<float>(ground::kSectorDeg);
    m.angleOffsetDeg = 0.0f;
    m.frame = mavlink::kMavFrameBodyFrd;
    m.distancesCm = sectorsCm;
    mavlink::saturateDistances(m);
    return m;
}

cv::Vec3d cameraToBodyFrd(const cv::Vec3d& cameraM, double mountYawDeg, double mountPitchDeg, const cv::Vec3d& mountOffsetFrdM) {
    double forward = cameraM[2], right = cameraM[0], down = cameraM[1];
    // Pitch up about the right axis: the camera's forward axis points (cos p, 0, -sin p) in FRD.
    const double pitch = mountPitchDeg * CV_PI / 180.0;
    const double f1 = std::cos(pitch) * forward + std::sin(pitch) * down, d1 = -std::sin(pitch) * forward + std::cos(pitch) * down;
    forward = f1;
    down = d1;
    const double yaw = mountYawDeg * CV_PI / 180.0;  // clockwise seen from above = about +z (down)
    return cv::Vec3d(std::cos(yaw) * forward - std::sin(yaw) * right, std::sin(yaw) * forward + std::cos(yaw) * right, down) + mountOffsetFrdM;
}

cv::Vec3d cameraToBodyFrd(const cv::Vec3d& cameraM, const ground::RegionParams& m) {
    return cameraToBodyFrd(cameraM, m.mountYawDeg, m.mountPitchDeg, {m.mountForwardM, m.mountRightM, m.mountDownM});
}

namespace {

/// The range OBSTACLE_DISTANCE_3D states (m): mavlink.min_distance_cm to z_f.
struct AcceptedRange {
    double minM, maxM;
    explicit AcceptedRange(const config::PipelineConfig& cfg)
        : minM(cfg.mavlink.minDistanceCm / 100.0), maxM(std::max(cfg.ground.farthestM, cfg.mavlink.minDistanceCm / 100.0 + 0.01)) {}
    /// A relative 1e-5 inside the bounds, so that the length a flight controller computes from the rounded floats does
    /// not fall a hair outside them.
    double keepInside(double rangeM) const { return std::clamp(rangeM, minM * (1 + 1e-5), maxM * (1 - 1e-5)); }
};

mavlink::ObstacleDistance3d pointMessage(std::uint16_t id, const cv::Vec3d& bodyM, const AcceptedRange& range, std::uint32_t timeBootMs) {
    mavlink::ObstacleDistance3d m;
    m.timeBootMs = timeBootMs;
    m.frame = mavlink::kMavFrameBodyFrd;
    m.obstacleId = id;
    m.x = static_cast<float>(bodyM[0]);
    m.y = static_cast<float>(bodyM[1]);
    m.z = static_cast<float>(bodyM[2]);
    m.minDistanceM = static_cast<float>(range.minM);
    m.maxDistanceM = static_cast<float>(range.maxM);
    return m;
}

}  // namespace

mavlink::ObstacleDistance3d emptyScanMarker(const config::PipelineConfig& cfg, std::uint32_t timeBootMs) {
    return pointMessage(std::numeric_limits<std::uint16_t>::max(), {0, 0, 0}, AcceptedRange(cfg), timeBootMs);
}

std::vector<mavlink::ObstacleDistance3d> obstacle3dMessages(const pipeline::FrameResult& r, const config::PipelineConfig& cfg,
                                                            std::uint32_t timeBootMs) {
    const AcceptedRange range(cfg);
    std::vector<mavlink::ObstacleDistance3d> out;
    for (const auto& o : r.obstacles) {
        const double centreM = cv::norm(o.centerM);
        if (!(centreM > 0) || !std::isfinite(centreM)) continue;
        // The nearest point, from the vehicle's centre, kept inside what the flight controller accepts.
        const double nearestM = std::isfinite(o.nearestM) && o.nearestM > 0 ? o.nearestM : centreM;
        cv::Vec3d body = cameraToBodyFrd(o.centerM * (nearestM / centreM), cfg.regions);
        const double length = cv::norm(body);
        if (!(length > 0)) body = cameraToBodyFrd(o.centerM, cfg.regions.mountYawDeg, cfg.regions.mountPitchDeg) * (std::max(range.minM, 0.01) / centreM);
        body *= range.keepInside(cv::norm(body)) / cv::norm(body);
        const auto id = static_cast<std::uint16_t>(std::clamp(o.id, 0, 0xFFFE));
        out.push_back(pointMessage(id, body, range, timeBootMs));
    }
    if (out.empty()) out.push_back(emptyScanMarker(cfg, timeBootMs));
    return out;
}

std::vector<mavlink::ObstacleDistance3d> sectorPoints(const ground::SectorsCm& sectorsCm, std::uint16_t maxDistanceCm,
                                                      const config::PipelineConfig& cfg, std::uint32_t timeBootMs) {
    const AcceptedRange range(cfg);
    std::vector<mavlink::ObstacleDistance3d> out;
    for (std::size_t i = 0; i < sectorsCm.size(); ++i) {
        const std::uint16_t cm = sectorsCm[i];
        if (cm == ground::kSectorUnknown || cm > maxDistanceCm) continue;
        const double rangeM = range.keepInside(cm / 100.0);  // as the sectors saturate
        const double bearing = static_cast<double>(i) * ground::kSectorDeg * CV_PI / 180.0;
        out.push_back(pointMessage(0xFFFF, {rangeM * std::cos(bearing), rangeM * std::sin(bearing), 0.0}, range, timeBootMs));
    }
    return out;
}

bool rangeSensorFacesCamera(std::uint8_t orientation, double mountYawDeg) {
    if (orientation > 7) return false;
    const double difference = std::remainder(orientation * 45.0 - mountYawDeg, 360.0);
    return std::abs(difference) <= 22.5;
}

}  // namespace parallax::flight
