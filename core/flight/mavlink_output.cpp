#include "flight/mavlink_output.hpp"

#include <chrono>

#include "flight/flight_messages.hpp"

namespace parallax::flight {

MavlinkOutput::MavlinkOutput(const config::PipelineConfig& cfg, TimeBase timeBase)
    : m_cfg(cfg),
      m_timeBase(timeBase),
      m_startNs(steadyNowNs()),
      m_encoder(static_cast<std::uint8_t>(cfg.mavlink.systemId), static_cast<std::uint8_t>(cfg.mavlink.componentId)),
      m_filter(cfg.mavlink.sectorConfirmFrames, cfg.mavlink.sectorHoldFrames) {}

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

Status MavlinkOutput::heartbeat() {
    std::lock_guard lock(m_mutex);
    return emit(m_encoder.encode(mavlink::Heartbeat{}));
}

void MavlinkOutput::restart() {
    std::lock_guard lock(m_mutex);
    m_filter.reset();
}

Result<SentFrame> MavlinkOutput::publish(const pipeline::FrameResult& r) {
    SentFrame sent;
    bool heartbeatDue = false;
    {
        std::lock_guard lock(m_mutex);
        const double timeS = m_timeBase == TimeBase::FrameTimes ? r.timestampS : secondsSinceStart(r.captureNs != 0 ? r.captureNs : steadyNowNs());
        sent.maxDistanceCm = r.regions ? r.regions->maxDistanceCm : ground::sectorMaxDistanceCm(m_cfg.ground.farthestM);
        ground::SectorsCm raw;
        raw.fill(ground::kSectorUnknown);  // without the ground path no sector is known
        if (r.regions) raw = r.regions->sectorsCm;
        sent.sectorsCm = m_filter.apply(raw, sent.maxDistanceCm, r.index, r.timestampS);
        if (m_cfg.mavlink.sendSectors) {
            const auto usec = static_cast<std::uint64_t>(timeS * 1e6);
            if (Status s = emit(m_encoder.encode(obstacleDistanceMessage(sent.sectorsCm, sent.maxDistanceCm, m_cfg, usec))); !s) return s;
            sent.sectorsSent = true;
        }
        if (m_cfg.mavlink.sendObstacles3d) {
            sent.obstacles3d = obstacle3dMessages(r, m_cfg, static_cast<std::uint32_t>(timeS * 1e3));
            for (const auto& m : sent.obstacles3d)
                if (Status s = emit(m_encoder.encode(m)); !s) return s;
        }
        sent.latencyMs = r.captureNs != 0 ? static_cast<double>(steadyNowNs() - r.captureNs) / 1e6 : NAN;
        m_latency.add(sent.latencyMs);
        heartbeatDue = m_timeBase == TimeBase::FrameTimes && timeS - m_lastHeartbeatS >= 1.0;
        if (heartbeatDue) m_lastHeartbeatS = timeS;
    }
    if (heartbeatDue)
        if (Status s = heartbeat(); !s) return s;
    return sent;
}

}  // namespace parallax::flight
