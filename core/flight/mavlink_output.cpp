#include "flight/mavlink_output.hpp"

#include <chrono>

#include "flight/flight_messages.hpp"

namespace parallax::flight {

MavlinkOutput::MavlinkOutput(std::vector<config::PipelineConfig> heads, TimeBase timeBase)
    : m_cfg(heads.at(0)),
      m_timeBase(timeBase),
      m_startNs(steadyNowNs()),
      m_encoder(static_cast<std::uint8_t>(m_cfg.mavlink.systemId), static_cast<std::uint8_t>(m_cfg.mavlink.componentId)) {
    for (auto& cfg : heads) {
        const int confirm = cfg.mavlink.sectorConfirmFrames, hold = cfg.mavlink.sectorHoldFrames;
        m_heads.push_back(Head{std::move(cfg), SectorFilter(confirm, hold)});
    }
}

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
    if (m_tap) m_tap(bytes);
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

void MavlinkOutput::restart(std::size_t head) {
    std::lock_guard lock(m_mutex);
    m_heads.at(head).filter.reset();
}

Result<SentFrame> MavlinkOutput::publish(const pipeline::FrameResult& r, std::size_t headIndex) {
    SentFrame sent;
    bool heartbeatDue = false;
    {
        std::lock_guard lock(m_mutex);
        const std::int64_t nowNs = steadyNowNs();
        const double timeS = m_timeBase == TimeBase::FrameTimes ? r.timestampS : secondsSinceStart(r.captureNs != 0 ? r.captureNs : nowNs);
        const auto timeBootMs = static_cast<std::uint32_t>(timeS * 1e3);
        Head& head = m_heads.at(headIndex);
        head.maxDistanceCm = r.regions ? r.regions->maxDistanceCm : ground::sectorMaxDistanceCm(head.cfg.ground.farthestM);
        ground::SectorsCm raw;
        raw.fill(ground::kSectorUnknown);  // without the ground path no sector is known
        if (r.regions) raw = r.regions->sectorsCm;
        head.sectorsCm = head.filter.apply(raw, head.maxDistanceCm, r.index, r.timestampS);
        head.points.clear();
        if (head.cfg.mavlink.sendObstacles3d)
            for (auto m : obstacle3dMessages(r, head.cfg, timeBootMs)) {
                if (mavlink::isEmptyScanMarker(m)) continue;  // re-made below for the fused scan
                if (m_heads.size() > 1) m.obstacleId = static_cast<std::uint16_t>(headIndex * kIdsPerHead + m.obstacleId % kIdsPerHead);
                head.points.push_back(m);
            }
        head.updatedNs = nowNs;

        // Fusion over the heads that are fresh: the nearest distance per sector; free only below the smallest of
        // their ranges (a head's free says nothing beyond its own max_distance); unknown where none sees.
        sent.maxDistanceCm = 0xFFFF;
        for (const Head& h : m_heads)
            if (fresh(h, nowNs)) sent.maxDistanceCm = std::min(sent.maxDistanceCm, h.maxDistanceCm);
        sent.sectorsCm.fill(ground::kSectorUnknown);
        for (const Head& h : m_heads) {
            if (!fresh(h, nowNs)) continue;
            for (std::size_t s = 0; s < sent.sectorsCm.size(); ++s) {
                std::uint16_t cm = h.sectorsCm[s];
                if (cm == ground::kSectorUnknown) continue;
                if (cm > sent.maxDistanceCm) cm = static_cast<std::uint16_t>(sent.maxDistanceCm + 1);  // beyond the fused range: free
                std::uint16_t& out = sent.sectorsCm[s];
                if (out == ground::kSectorUnknown || cm < out) out = cm;
            }
        }
        // One scan of every fresh head's obstacles under this frame's time (ArduPilot takes one time_boot_ms as one
        // scan: interleaved scans of two heads would each replace the other's).
        bool any3d = false;
        for (const Head& h : m_heads) {
            any3d = any3d || h.cfg.mavlink.sendObstacles3d;
            if (!fresh(h, nowNs)) continue;
            for (auto m : h.points) {
                m.timeBootMs = timeBootMs;
                sent.obstacles3d.push_back(m);
            }
        }
        // With both messages on, ArduPilot lets a 3D scan replace the faces the sectors filled: the scan carries every
        // blocked sector as a point too, so no face reads farther than its sectors; and it goes first, so the sectors
        // of this frame are the last word until the next frame's scan (which ArduPilot applies one message late).
        if (any3d && m_cfg.mavlink.sendSectors)
            for (auto& m : sectorPoints(sent.sectorsCm, sent.maxDistanceCm, m_cfg, timeBootMs)) sent.obstacles3d.push_back(m);
        if (any3d && sent.obstacles3d.empty()) sent.obstacles3d.push_back(emptyScanMarker(m_cfg, timeBootMs));
        for (const auto& m : sent.obstacles3d)
            if (Status s = emit(m_encoder.encode(m)); !s) return s;
        if (m_cfg.mavlink.sendSectors) {
            const auto usec = static_cast<std::uint64_t>(timeS * 1e6);
            if (Status s = emit(m_encoder.encode(obstacleDistanceMessage(sent.sectorsCm, sent.maxDistanceCm, m_cfg, usec))); !s) return s;
            sent.sectorsSent = true;
        }
        sent.latencyMs = r.captureNs != 0 ? msSince(r.captureNs) : NAN;
        m_latency.add(sent.latencyMs);
        if (timeS < m_lastHeartbeatS) m_lastHeartbeatS = -1e9;  // the frames' clock went back (a loop): beat again at once
        heartbeatDue = m_timeBase == TimeBase::FrameTimes && timeS - m_lastHeartbeatS >= 1.0;
        if (heartbeatDue) m_lastHeartbeatS = timeS;
    }
    if (heartbeatDue)
        if (Status s = heartbeat(); !s) return s;
    return sent;
}

}  // namespace parallax::flight
