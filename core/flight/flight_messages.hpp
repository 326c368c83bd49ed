#pragma once
/// What one frame tells the flight controller, as MAVLink messages: the 72 sectors (OBSTACLE_DISTANCE) and the
/// sphere obstacles as points (OBSTACLE_DISTANCE_3D), both in the vehicle's body frame.
#include <cstdint>
#include <vector>

#include <opencv2/core/matx.hpp>

#include "config/pipeline_config.hpp"
#include "mavlink/mavlink.hpp"
#include "pipeline/frame_result.hpp"

namespace parallax::flight {

/// OBSTACLE_DISTANCE from sectors as the ground path built them (already rotated by the mounting yaw): element i
/// centred on bearing i * 5 deg clockwise from the vehicle's forward axis (angle_offset 0), min distance from the
/// config, readings outside [min, max] saturated (mavlink::saturateDistances).
mavlink::ObstacleDistance obstacleDistanceMessage(const ground::SectorsCm& sectorsCm, std::uint16_t maxDistanceCm,
                                                  const config::PipelineConfig& cfg, std::uint64_t timeUsec);

/// A point in the left rectified camera frame (x right, y down, z forward) in the vehicle's body FRD frame (x forward,
/// y right, z down, from the vehicle's centre) for a camera whose axis is pitched mountPitchDeg up and then yawed
/// mountYawDeg to the right of forward, sitting at (forward, right, down) metres from the centre.
cv::Vec3d cameraToBodyFrd(const cv::Vec3d& cameraM, double mountYawDeg, double mountPitchDeg = 0, const cv::Vec3d& mountOffsetFrdM = {});
/// The same with the mounting of a config (sectors.mount_*).
cv::Vec3d cameraToBodyFrd(const cv::Vec3d& cameraM, const ground::RegionParams& mount);

/// One OBSTACLE_DISTANCE_3D per sphere obstacle: its nearest point (on the ray through the centre, at the nearest
/// member's distance: ArduPilot keeps the nearest distance per face, and its margins are measured from there), in
/// body FRD, id = the tracked id, min/max distance = mavlink.min_distance_cm / ground.farthest_m. A point nearer
/// than min or beyond max is moved onto that bound along its ray: ArduPilot drops readings outside [min, max], and
/// a near obstacle must never vanish. A frame without obstacles gives one zero-vector message (id UINT16_MAX),
/// which ArduPilot ignores as a reading but takes as the new timestamp that retires the previous frame's points.
std::vector<mavlink::ObstacleDistance3d> obstacle3dMessages(const pipeline::FrameResult& r, const config::PipelineConfig& cfg,
                                                            std::uint32_t timeBootMs);

/// The zero vector with id UINT16_MAX that stands for a scan without obstacles (mavlink::isEmptyScanMarker).
mavlink::ObstacleDistance3d emptyScanMarker(const config::PipelineConfig& cfg, std::uint32_t timeBootMs);

/// Each blocked sector as an OBSTACLE_DISTANCE_3D point (id UINT16_MAX: not a tracked obstacle) at its bearing and
/// range, level with the vehicle's centre: what keeps a 3D scan from reading farther than the sectors sent with it.
std::vector<mavlink::ObstacleDistance3d> sectorPoints(const ground::SectorsCm& sectorsCm, std::uint16_t maxDistanceCm,
                                                      const config::PipelineConfig& cfg, std::uint32_t timeBootMs);

/// Whether a DISTANCE_SENSOR of this MAV_SENSOR_ORIENTATION looks where a camera yawed mountYawDeg looks, so that its
/// reading may cull that camera's disparity: the eight horizontal orientations (0 = forward, 1 = yaw 45, ...
/// 7 = yaw 315) within half their 45 deg step of the camera's yaw. A downward or upward rangefinder (the usual
/// altitude lidar) measures something else and culls nothing.
bool rangeSensorFacesCamera(std::uint8_t orientation, double mountYawDeg);

}  // namespace parallax::flight
