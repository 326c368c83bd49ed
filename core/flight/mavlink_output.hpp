#pragma once
/// MavlinkOutput: what Parallax sends a flight controller, per frame and at 1 Hz, to a link and/or a .tlog
/// recording (each message preceded by its 64-bit big-endian UNIX time in microseconds, the layout QGroundControl
/// and MAVProxy write and replay):
///   - OBSTACLE_DISTANCE with the 72 sectors after the temporal SectorFilter (mavlink.obstacle_distance),
///   - OBSTACLE_DISTANCE_3D for each sphere obstacle (mavlink.obstacle_distance_3d),
///   - HEARTBEAT at 1 Hz.
/// Several stereo heads (cameras mounted at different yaws) feed one output: every frame of any head sends one
/// fused OBSTACLE_DISTANCE (per sector the nearest of the heads' filtered sectors, free where a head sees it free
/// and none nearer, unknown only where no head sees) and one scan of every head's 3D obstacles, so the flight
/// controller sees one proximity sensor whatever the number of cameras. A head silent for kHeadTimeoutS counts as
/// seeing nothing. Identity (system/component id) and min_distance come from the first head's config.
/// It measures each frame's latency from capture (FrameResult::captureNs) to its last byte handed to the link.
#include <fstream>
#include <functional>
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
    MavlinkOutput(const config::PipelineConfig& cfg, TimeBase timeBase) : MavlinkOutput(std::vector<config::PipelineConfig>{cfg}, timeBase) {}
    /// One config per head (its bundle's: mounting yaw, sector filter, 3D messages on or off).
    MavlinkOutput(std::vector<config::PipelineConfig> heads, TimeBase timeBase);
    static constexpr double kHeadTimeoutS = 0.5;
    /// With several heads, 3D obstacle ids are head * kIdsPerHead + (tracked id mod kIdsPerHead).
    static constexpr int kIdsPerHead = 10000;
    Status openLink(const std::string& uri);
    Status openRecording(const std::string& path);
    /// Sends the frame's messages (and the heartbeat when it goes with the frames and is due). Thread-safe: the heads'
    /// engines call it from their own threads.
    Result<SentFrame> publish(const pipeline::FrameResult& r, std::size_t head = 0);
    /// The 1 Hz heartbeat, for a caller with its own timer (TimeBase::CaptureClock).
    Status heartbeat();
    /// A head's source was opened again (fly's reopen, a loop): its sector filter starts again.
    void restart(std::size_t head = 0);
    mavlink::Link* link() { return m_link.get(); }
    /// Also hands every frame's bytes, as sent, to `tap` (the desk app's Flight link view decodes them).
    void setTap(std::function<void(const std::vector<std::uint8_t>&)> tap) {
        std::lock_guard lock(m_mutex);
        m_tap = std::move(tap);
    }
    /// Latency of every frame published so far. Read it after the last publish.
    const LatencyStats& latency() const { return m_latency; }
    std::size_t heads() const { return m_heads.size(); }

private:
    Status emit(const std::vector<std::uint8_t>& bytes);
    double secondsSinceStart(std::int64_t steadyNs) const { return std::max(0.0, static_cast<double>(steadyNs - m_startNs) / 1e9); }
    struct Head {
        config::PipelineConfig cfg;
        SectorFilter filter;
        ground::SectorsCm sectorsCm{};  ///< its latest filtered sectors
        std::uint16_t maxDistanceCm = 0;
        std::vector<mavlink::ObstacleDistance3d> points;  ///< its latest obstacles (no marker), ids made unique
        std::int64_t updatedNs = 0;                        ///< 0: nothing yet
    };
    bool fresh(const Head& h, std::int64_t nowNs) const {
        return h.updatedNs != 0 && static_cast<double>(nowNs - h.updatedNs) <= kHeadTimeoutS * 1e9;
    }
    config::PipelineConfig m_cfg;  ///< the first head's: identity, min_distance
    std::vector<Head> m_heads;
    TimeBase m_timeBase;
    std::int64_t m_startNs;
    std::mutex m_mutex;  ///< publish and heartbeat may come from two threads
    mavlink::Encoder m_encoder;
    std::unique_ptr<mavlink::Link> m_link;
    std::ofstream m_tlog;
    std::function<void(const std::vector<std::uint8_t>&)> m_tap;
    double m_lastHeartbeatS = -1e9;
    LatencyStats m_latency;
};

}  // namespace parallax::flight
