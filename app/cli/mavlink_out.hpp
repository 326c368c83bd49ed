#pragma once
/// What parallax-cli sends a flight controller: OBSTACLE_DISTANCE per frame (the ground path's 72 sectors)
/// and HEARTBEAT at 1 Hz, to a link and/or a .tlog recording (each message preceded by its 64-bit
/// big-endian UNIX time in microseconds, the layout QGroundControl and MAVProxy write and replay).
#include <fstream>
#include <memory>
#include <mutex>
#include <string>

#include "config/pipeline_config.hpp"
#include "mavlink/link.hpp"
#include "mavlink/mavlink.hpp"
#include "pipeline/frame_result.hpp"

namespace parallax::cli {

/// OBSTACLE_DISTANCE for a frame: sectors as the ground path built them (already rotated by the mounting
/// yaw), element i centred on bearing i * 5 deg clockwise from the vehicle's forward axis (angle_offset 0),
/// min/max distance from the config. Without regions (ground path off) every sector is unknown.
mavlink::ObstacleDistance obstacleDistanceMessage(const pipeline::FrameResult& r, const config::PipelineConfig& cfg, std::uint64_t timeUsec);

class MavlinkOutput {
public:
    /// heartbeatWithFrames: publish() also sends the 1 Hz heartbeat, on the frames' clock (recordings of `run`);
    /// otherwise the caller sends it from its own timer (fly, so capture stalls do not stop the heartbeat).
    MavlinkOutput(const config::PipelineConfig& cfg, bool heartbeatWithFrames);
    Status openLink(const std::string& uri);
    Status openRecording(const std::string& path);
    /// Sends OBSTACLE_DISTANCE for the frame (and the heartbeat when it goes with the frames and is due).
    Status publish(const pipeline::FrameResult& r, double timeS);
    Status heartbeat(double timeS);
    mavlink::Link* link() { return m_link.get(); }

private:
    Status emit(const std::vector<std::uint8_t>& bytes);
    config::PipelineConfig m_cfg;
    bool m_heartbeatWithFrames;
    std::mutex m_mutex;  ///< publish and heartbeat may come from two threads
    mavlink::Encoder m_encoder;
    std::unique_ptr<mavlink::Link> m_link;
    std::ofstream m_tlog;
    double m_lastHeartbeatS = -1e9;
};

}  // namespace parallax::cli
