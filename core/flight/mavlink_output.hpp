#pragma once
/// MavlinkOutput: what Parallax sends a flight controller, per frame and at 1 Hz, to a link and/or a .tlog
/// recording (each message preceded by its 64-bit big-endian UNIX time in microseconds, the layout QGroundControl
/// and MAVProxy write and replay):
///   - OBSTACLE_DISTANCE with the 72 sectors after the temporal SectorFilter (mavlink.obstacle_distance),
///   - OBSTACLE_DISTANCE_3D for each sphere obstacle (mavlink.obstacle_distance_3d),
///   - HEARTBEAT at 1 Hz.
/// It measures each frame's latency from capture (FrameResult::captureNs) to its last byte handed to the link.
#include <fstream>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "base/frame.hpp"
#include "config/pipeline_config.hpp"
#include "flight/latency_stats.hpp"
#include "flight/sector_filter.hpp"
#include "mavlink/link.hpp"
#include "mavlink/mavlink.hpp"
#include "pipeline/frame_result.hpp"

namespace parallax::flight {

/// What the flight controller was sent for one frame.
struct SentFrame {
    bool sectorsSent = false;
    ground::SectorsCm sectorsCm{};  ///< after the sector filter, before saturation to [min, max]
    std::uint16_t maxDistanceCm = 0;
    std::vector<mavlink::ObstacleDistance3d> obstacles3d;
    double latencyMs = 0;  ///< capture to the last byte sent; NaN when the frame's capture time is not known
};

class MavlinkOutput {
public:
    enum class TimeBase {
        FrameTimes,    ///< time fields are the frames' own times, the heartbeat goes with the frames (run's recordings)
        CaptureClock,  ///< time fields are capture times since this output started, the caller sends the heartbeat (fly)
    };
    MavlinkOutput(const config::PipelineConfig& cfg, TimeBase timeBase);
    Status openLink(const std::string& uri);
    Status openRecording(const std::string& path);
    /// Sends the frame's messages (and the heartbeat when it goes with the frames and is due).
    Result<SentFrame> publish(const pipeline::FrameResult& r);
    /// The 1 Hz heartbeat, for a caller with its own timer (TimeBase::CaptureClock).
    Status heartbeat();
    /// A new source was opened (fly's reopen, a loop): the sector filter starts again.
    void restart();
    mavlink::Link* link() { return m_link.get(); }
    /// Latency of every frame published so far. Read it after the last publish.
    const LatencyStats& latency() const { return m_latency; }

private:
    Status emit(const std::vector<std::uint8_t>& bytes);
    double secondsSinceStart(std::int64_t steadyNs) const { return std::max(0.0, static_cast<double>(steadyNs - m_startNs) / 1e9); }
    config::PipelineConfig m_cfg;
    TimeBase m_timeBase;
    std::int64_t m_startNs;
    std::mutex m_mutex;  ///< publish and heartbeat may come from two threads
    mavlink::Encoder m_encoder;
    std::unique_ptr<mavlink::Link> m_link;
    std::ofstream m_tlog;
    double m_lastHeartbeatS = -1e9;
    SectorFilter m_filter;
    LatencyStats m_latency;
};

}  // namespace parallax::flight
