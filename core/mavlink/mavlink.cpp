#include "mavlink/mavlink.hpp"

#include <algorithm>
#include <bit>
#include <cstring>

namespace parallax::mavlink {
namespace {

constexpr std::uint8_t kStxV2 = 0xFD, kStxV1 = 0xFE;
constexpr std::size_t kHeaderV2 = 10, kChecksum = 2;

struct Known {
    std::uint32_t id;
    std::uint8_t crcExtra;
    std::size_t length;  ///< full payload with extensions
};
constexpr Known kKnown[] = {{kHeartbeatId, kHeartbeatCrcExtra, 9},
                            {kLocalPositionNedId, kLocalPositionNedCrcExtra, 28},
                            {kVfrHudId, kVfrHudCrcExtra, 20},
                            {kDistanceSensorId, kDistanceSensorCrcExtra, 39},
                            {kObstacleDistanceId, kObstacleDistanceCrcExtra, 167},
                            {kObstacleDistance3dId, kObstacleDistance3dCrcExtra, 28}};

const Known* known(std::uint32_t id) {
    for (const auto& k : kKnown)
        if (k.id == id) return &k;
    return nullptr;
}

/// Little-endian field writer/reader over a payload (MAVLink is little-endian on the wire).
class Writer {
public:
    explicit Writer(std::size_t size) : m_bytes(size, 0) {}
    template <class T>
    Writer& put(std::size_t offset, T value) {
        std::uint8_t raw[sizeof(T)];
        std::memcpy(raw, &value, sizeof(T));  // this code runs on little-endian hosts only (x86-64, arm64)
        std::copy(raw, raw + sizeof(T), m_bytes.begin() + static_cast<std::ptrdiff_t>(offset));
        return *this;
    }
    std::vector<std::uint8_t> take() { return std::move(m_bytes); }

private:
    std::vector<std::uint8_t> m_bytes;
};

template <class T>
T get(const std::vector<std::uint8_t>& p, std::size_t offset) {
    T v;
    std::memcpy(&v, p.data() + offset, sizeof(T));
    return v;
}

static_assert(std::endian::native == std::endian::little, "the MAVLink codec assumes a little-endian host");

}  // namespace

std::uint16_t crcAccumulate(std::uint8_t byte, std::uint16_t crc) {
    std::uint8_t tmp = byte ^ static_cast<std::uint8_t>(crc & 0xFF);
    tmp ^= static_cast<std::uint8_t>(tmp << 4);
    return static_cast<std::uint16_t>((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4));
}

std::uint16_t crc16(const std::uint8_t* data, std::size_t size, std::uint16_t crc) {
    for (std::size_t i = 0; i < size; ++i) crc = crcAccumulate(data[i], crc);
    return crc;
}

std::vector<std::uint8_t> Encoder::frame(std::uint32_t messageId, std::uint8_t crcExtra, std::vector<std::uint8_t> payload) {
    // MAVLink 2 drops trailing zero bytes of the payload (at least one byte stays).
    while (payload.size() > 1 && payload.back() == 0) payload.pop_back();
    std::vector<std::uint8_t> out;
    out.reserve(kHeaderV2 + payload.size() + kChecksum);
    out.push_back(kStxV2);
    out.push_back(static_cast<std::uint8_t>(payload.size()));
    out.push_back(0);  // incompat_flags: not signed
    out.push_back(0);  // compat_flags
    out.push_back(m_sequence++);
    out.push_back(m_systemId);
    out.push_back(m_componentId);
    out.push_back(static_cast<std::uint8_t>(messageId & 0xFF));
    out.push_back(static_cast<std::uint8_t>((messageId >> 8) & 0xFF));
    out.push_back(static_cast<std::uint8_t>((messageId >> 16) & 0xFF));
    out.insert(out.end(), payload.begin(), payload.end());
    std::uint16_t crc = crc16(out.data() + 1, out.size() - 1);
    crc = crcAccumulate(crcExtra, crc);
    out.push_back(static_cast<std::uint8_t>(crc & 0xFF));
    out.push_back(static_cast<std::uint8_t>(crc >> 8));
    return out;
}

std::vector<std::uint8_t> Encoder::encode(const ObstacleDistance& m) {
    Writer w(167);
    w.put<std::uint64_t>(0, m.timeUsec);
    for (std::size_t i = 0; i < m.distancesCm.size(); ++i) w.put<std::uint16_t>(8 + 2 * i, m.distancesCm[i]);
    w.put<std::uint16_t>(152, m.minDistanceCm).put<std::uint16_t>(154, m.maxDistanceCm);
    w.put<std::uint8_t>(156, m.sensorType).put<std::uint8_t>(157, m.increment);
    w.put<float>(158, m.incrementF).put<float>(162, m.angleOffsetDeg).put<std::uint8_t>(166, m.frame);
    return frame(kObstacleDistanceId, kObstacleDistanceCrcExtra, w.take());
}

std::vector<std::uint8_t> Encoder::encode(const ObstacleDistance3d& m) {
    Writer w(28);  // wire order: by field size, then as declared
    w.put<std::uint32_t>(0, m.timeBootMs).put<float>(4, m.x).put<float>(8, m.y).put<float>(12, m.z);
    w.put<float>(16, m.minDistanceM).put<float>(20, m.maxDistanceM).put<std::uint16_t>(24, m.obstacleId);
    w.put<std::uint8_t>(26, m.sensorType).put<std::uint8_t>(27, m.frame);
    return frame(kObstacleDistance3dId, kObstacleDistance3dCrcExtra, w.take());
}

std::vector<std::uint8_t> Encoder::encode(const Heartbeat& m) {
    Writer w(9);
    w.put<std::uint32_t>(0, m.customMode).put<std::uint8_t>(4, m.type).put<std::uint8_t>(5, m.autopilot);
    w.put<std::uint8_t>(6, m.baseMode).put<std::uint8_t>(7, m.systemStatus).put<std::uint8_t>(8, 3);  // mavlink_version
    return frame(kHeartbeatId, kHeartbeatCrcExtra, w.take());
}

std::vector<std::uint8_t> Encoder::encode(const DistanceSensor& m) {
    Writer w(39);
    w.put<std::uint32_t>(0, m.timeBootMs).put<std::uint16_t>(4, m.minDistanceCm).put<std::uint16_t>(6, m.maxDistanceCm);
    w.put<std::uint16_t>(8, m.currentDistanceCm).put<std::uint8_t>(10, m.type).put<std::uint8_t>(11, m.id);
    w.put<std::uint8_t>(12, m.orientation).put<std::uint8_t>(13, m.covariance);
    return frame(kDistanceSensorId, kDistanceSensorCrcExtra, w.take());
}

std::vector<std::uint8_t> Encoder::encode(const VfrHud& m) {
    Writer w(20);
    w.put<float>(0, m.airspeed).put<float>(4, m.groundspeed).put<float>(8, m.alt).put<float>(12, m.climb);
    w.put<std::int16_t>(16, m.heading).put<std::uint16_t>(18, m.throttle);
    return frame(kVfrHudId, kVfrHudCrcExtra, w.take());
}

void Parser::feed(const std::uint8_t* data, std::size_t size) {
    m_buffer.insert(m_buffer.end(), data, data + size);
    std::size_t i = 0;
    while (i < m_buffer.size()) {
        if (m_buffer[i] != kStxV2) {
            if (m_buffer[i] == kStxV1 && i + 1 < m_buffer.size()) {  // MAVLink 1: skip the whole frame
                const std::size_t v1 = 6 + m_buffer[i + 1] + kChecksum;
                if (i + v1 > m_buffer.size()) break;
                i += v1;
                continue;
            }
            ++i;
            continue;
        }
        if (i + kHeaderV2 > m_buffer.size()) break;
        const std::size_t len = m_buffer[i + 1];
        const bool signedFrame = (m_buffer[i + 2] & 0x01) != 0;
        const std::size_t total = kHeaderV2 + len + kChecksum + (signedFrame ? 13 : 0);
        if (i + total > m_buffer.size()) break;
        const std::uint8_t* f = m_buffer.data() + i;
        const std::uint32_t id = f[7] | (f[8] << 8) | (static_cast<std::uint32_t>(f[9]) << 16);
        const Known* k = known(id);
        if (!k) {
            ++m_unknown;
            i += total;
            continue;
        }
        std::uint16_t crc = crc16(f + 1, kHeaderV2 - 1 + len);
        crc = crcAccumulate(k->crcExtra, crc);
        const std::uint16_t wire = static_cast<std::uint16_t>(f[kHeaderV2 + len] | (f[kHeaderV2 + len + 1] << 8));
        if (crc != wire || len > k->length) {
            ++m_badCrc;
            ++i;  // resynchronise on the next start byte
            continue;
        }
        Frame frame;
        frame.sequence = f[4];
        frame.systemId = f[5];
        frame.componentId = f[6];
        frame.messageId = id;
        frame.payload.assign(f + kHeaderV2, f + kHeaderV2 + len);
        frame.payload.resize(k->length, 0);  // truncated trailing zeros come back
        m_ready.push_back(std::move(frame));
        i += total;
    }
    m_buffer.erase(m_buffer.begin(), m_buffer.begin() + static_cast<std::ptrdiff_t>(i));
}

std::optional<Frame> Parser::next() {
    if (m_readIndex >= m_ready.size()) {
        m_ready.clear();
        m_readIndex = 0;
        return std::nullopt;
    }
    return std::move(m_ready[m_readIndex++]);
}

std::optional<ObstacleDistance> decodeObstacleDistance(const Frame& f) {
    if (f.messageId != kObstacleDistanceId || f.payload.size() < 167) return std::nullopt;
    ObstacleDistance m;
    m.timeUsec = get<std::uint64_t>(f.payload, 0);
    for (std::size_t i = 0; i < m.distancesCm.size(); ++i) m.distancesCm[i] = get<std::uint16_t>(f.payload, 8 + 2 * i);
    m.minDistanceCm = get<std::uint16_t>(f.payload, 152);
    m.maxDistanceCm = get<std::uint16_t>(f.payload, 154);
    m.sensorType = f.payload[156];
    m.increment = f.payload[157];
    m.incrementF = get<float>(f.payload, 158);
    m.angleOffsetDeg = get<float>(f.payload, 162);
    m.frame = f.payload[166];
    return m;
}

std::optional<ObstacleDistance3d> decodeObstacleDistance3d(const Frame& f) {
    if (f.messageId != kObstacleDistance3dId || f.payload.size() < 28) return std::nullopt;
    ObstacleDistance3d m;
    m.timeBootMs = get<std::uint32_t>(f.payload, 0);
    m.x = get<float>(f.payload, 4);
    m.y = get<float>(f.payload, 8);
    m.z = get<float>(f.payload, 12);
    m.minDistanceM = get<float>(f.payload, 16);
    m.maxDistanceM = get<float>(f.payload, 20);
    m.obstacleId = get<std::uint16_t>(f.payload, 24);
    m.sensorType = f.payload[26];
    m.frame = f.payload[27];
    return m;
}

std::optional<DistanceSensor> decodeDistanceSensor(const Frame& f) {
    if (f.messageId != kDistanceSensorId || f.payload.size() < 14) return std::nullopt;
    DistanceSensor m;
    m.timeBootMs = get<std::uint32_t>(f.payload, 0);
    m.minDistanceCm = get<std::uint16_t>(f.payload, 4);
    m.maxDistanceCm = get<std::uint16_t>(f.payload, 6);
    m.currentDistanceCm = get<std::uint16_t>(f.payload, 8);
    m.type = f.payload[10];
    m.id = f.payload[11];
    m.orientation = f.payload[12];
    m.covariance = f.payload[13];
    return m;
}

std::optional<VfrHud> decodeVfrHud(const Frame& f) {
    if (f.messageId != kVfrHudId || f.payload.size() < 20) return std::nullopt;
    VfrHud m;
    m.airspeed = get<float>(f.payload, 0);
    m.groundspeed = get<float>(f.payload, 4);
    m.alt = get<float>(f.payload, 8);
    m.climb = get<float>(f.payload, 12);
    m.heading = get<std::int16_t>(f.payload, 16);
    m.throttle = get<std::uint16_t>(f.payload, 18);
    return m;
}

std::optional<LocalPositionNed> decodeLocalPositionNed(const Frame& f) {
    if (f.messageId != kLocalPositionNedId || f.payload.size() < 28) return std::nullopt;
    LocalPositionNed m;
    m.timeBootMs = get<std::uint32_t>(f.payload, 0);
    m.x = get<float>(f.payload, 4);
    m.y = get<float>(f.payload, 8);
    m.z = get<float>(f.payload, 12);
    m.vx = get<float>(f.payload, 16);
    m.vy = get<float>(f.payload, 20);
    m.vz = get<float>(f.payload, 24);
    return m;
}

std::optional<Heartbeat> decodeHeartbeat(const Frame& f) {
    if (f.messageId != kHeartbeatId || f.payload.size() < 9) return std::nullopt;
    Heartbeat m;
    m.customMode = get<std::uint32_t>(f.payload, 0);
    m.type = f.payload[4];
    m.autopilot = f.payload[5];
    m.baseMode = f.payload[6];
    m.systemStatus = f.payload[7];
    return m;
}

void saturateDistances(ObstacleDistance& m) {
    if (m.maxDistanceCm < m.minDistanceCm) m.maxDistanceCm = m.minDistanceCm;
    const auto free = static_cast<std::uint32_t>(m.maxDistanceCm) + 1;
    for (auto& d : m.distancesCm) {
        if (d == 0xFFFF || d == free) continue;
        d = std::clamp(d, m.minDistanceCm, m.maxDistanceCm);
    }
}

}  // namespace parallax::mavlink
