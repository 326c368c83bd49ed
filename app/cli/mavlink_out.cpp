#include "mavlink_out.hpp"

#include <chrono>

namespace parallax::cli {

mavlink::ObstacleDistance obstacleDistanceMessage(const pipeline::FrameResult& r, const config::PipelineConfig& cfg, std::uint64_t timeUsec) {
    mavlink::ObstacleDistance m;
    m.timeUsec = timeUsec;
    m.minDistanceCm = static_cast<std::uint16_t>(cfg.mavlink.minDistanceCm);
    m.maxDistanceCm = ground::sectorMaxDistanceCm(cfg.ground.farthestM);
    m.increment = static_cast<std::uint8_t>(ground::kSectorDeg);
    m.incrementF = static_cast<float>(ground::kSectorDeg);
    m.angleOffsetDeg = 0.0f;
    m.frame = mavlink::kMavFrameBodyFrd;
    m.distancesCm.fill(ground::kSectorUnknown);
    if (r.regions) {
        m.distancesCm = r.regions->sectorsCm;
        m.maxDistanceCm = r.regions->maxDistanceCm;
    }
    mavlink::saturateDistances(m);
    return m;
}

MavlinkOutput::MavlinkOutput(const config::PipelineConfig& cfg, bool heartbeatWithFrames)
    : m_cfg(cfg), m_heartbeatWithFrames(heartbeatWithFrames), m_encoder(static_cast<std::uint8_t>(cfg.mavlink.systemId), static_cast<std::uint8_t>(cfg.mavlink.componentId)) {}

Status MavlinkOutput::openLink(const std::string& uri) {
    auto link = mavlink::openLink(uri);
    if (!link) return link.status();
    m_link = std::move(*link);
    return Status::ok();
}

Status MavlinkOutput::openRecording(const std::string& path) {
    m_tlog.open(path, std::ios::binary | std::ios::trunc);
    return m_tlog ? Status::ok() : Status::error(path + ": cannot write the MAVLink recording");
}

Status MavlinkOutput::emit(const std::vector<std::uint8_t>& bytes) {
    if (m_tlog.is_open()) {
        const auto us = static_cast<std::uint64_t>(
            std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
        for (int shift = 56; shift >= 0; shift -= 8) m_tlog.put(static_cast<char>((us >> shift) & 0xFF));
        m_tlog.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
        if (!m_tlog) return Status::error("cannot write the MAVLink recording");
    }
    return m_link ? m_link->send(bytes) : Status::ok();
}

Status MavlinkOutput::heartbeat(double timeS) {
    std::lock_guard lock(m_mutex);
    m_lastHeartbeatS = timeS;
    return emit(m_encoder.encode(mavlink::Heartbeat{}));
}

Status MavlinkOutput::publish(const pipeline::FrameResult& r, double timeS) {
    {
        std::lock_guard lock(m_mutex);
        const auto usec = static_cast<std::uint64_t>(std::max(0.0, timeS) * 1e6);
        if (Status s = emit(m_encoder.encode(obstacleDistanceMessage(r, m_cfg, usec))); !s) return s;
        if (!m_heartbeatWithFrames || timeS - m_lastHeartbeatS < 1.0) return Status::ok();
    }
    return heartbeat(timeS);
}

}  // namespace parallax::cli
