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

std::vector<mavlink::ObstacleDistance3d> obstacle3dMessages(const pipeline::FrameResult& r, const config::PipelineConfig& cfg,
                                                            std::uint32_t timeBootMs) {
    const double minM = cfg.mavlink.minDistanceCm / 100.0;
    const double maxM = std::max(cfg.ground.farthestM, minM + 0.01);
    auto message = [&](std::uint16_t id, const cv::Vec3d& bodyM) {
        mavlink::ObstacleDistance3d m;
        m.timeBootMs = timeBootMs;
        m.frame = mavlink::kMavFrameBodyFrd;
        m.obstacleId = id;
        m.x = static_cast<float>(bodyM[0]);
        m.y = static_cast<float>(bodyM[1]);
        m.z = static_cast<float>(bodyM[2]);
        m.minDistanceM = static_cast<float>(minM);
        m.maxDistanceM = static_cast<float>(maxM);
        return m;
    };
    std::vector<mavlink::ObstacleDistance3d> out;
    for (const auto& o : r.obstacles) {
        const double centreM = cv::norm(o.centerM);
        if (!(centreM > 0) || !std::isfinite(centreM)) continue;
        // The nearest point, from the vehicle's centre, kept inside what the flight controller accepts; a relative 1e-5
        // inside the bounds, so that the length it computes from the rounded floats does not fall a hair outside them.
        const double nearestM = std::isfinite(o.nearestM) && o.nearestM > 0 ? o.nearestM : centreM;
        cv::Vec3d body = cameraToBodyFrd(o.centerM * (nearestM / centreM), cfg.regions);
        const double length = cv::norm(body);
        if (!(length > 0)) body = cameraToBodyFrd(o.centerM, cfg.regions.mountYawDeg, cfg.regions.mountPitchDeg) * (std::max(minM, 0.01) / centreM);
        const double bounded = std::clamp(cv::norm(body), minM * (1 + 1e-5), maxM * (1 - 1e-5));
        body *= bounded / cv::norm(body);
        const auto id = static_cast<std::uint16_t>(std::clamp(o.id, 0, 0xFFFE));
        out.push_back(message(id, body));
    }
    if (out.empty()) out.push_back(message(std::numeric_limits<std::uint16_t>::max(), {0, 0, 0}));
    return out;
}

std::vector<mavlink::ObstacleDistance3d> sectorPoints(const ground::SectorsCm& sectorsCm, std::uint16_t maxDistanceCm,
                                                      const config::PipelineConfig& cfg, std::uint32_t timeBootMs) {
    const double minM = cfg.mavlink.minDistanceCm / 100.0;
    const double maxM = std::max(cfg.ground.farthestM, minM + 0.01);
    std::vector<mavlink::ObstacleDistance3d> out;
    for (std::size_t i = 0; i < sectorsCm.size(); ++i) {
        const std::uint16_t cm = sectorsCm[i];
        if (cm == ground::kSectorUnknown || cm > maxDistanceCm) continue;
        const double range = std::clamp(cm / 100.0, minM * (1 + 1e-5), maxM * (1 - 1e-5));  // as the sectors saturate
        const double bearing = static_cast<double>(i) * ground::kSectorDeg * CV_PI / 180.0;
        mavlink::ObstacleDistance3d m;
        m.timeBootMs = timeBootMs;
        m.frame = mavlink::kMavFrameBodyFrd;
        m.obstacleId = 0xFFFF;
        m.x = static_cast<float>(range * std::cos(bearing));
        m.y = static_cast<float>(range * std::sin(bearing));
        m.minDistanceM = static_cast<float>(minM);
        m.maxDistanceM = static_cast<float>(maxM);
        out.push_back(m);
    }
    return out;
}

bool rangeSensorFacesCamera(std::uint8_t orientation, double mountYawDeg) {
    if (orientation > 7) return false;
    const double difference = std::remainder(orientation * 45.0 - mountYawDeg, 360.0);
    return std::abs(difference) <= 22.5;
}

}  // namespace parallax::flight
