#pragma once
/// The few MAVLink 2 messages Parallax speaks, encoded and decoded by hand (Debian has no MAVLink library).
/// Framing, sequence and CRC-16/MCRF4XX with each message's CRC_EXTRA follow the MAVLink 2 serialisation
/// spec (mavlink.io/en/guide/serialization.html); field order, lengths and CRC_EXTRA come from the official
/// definitions, message_definitions/v1.0/common.xml and minimal.xml of github.com/mavlink/mavlink, as
/// generated into c_library_v2 (e.g. common/mavlink_msg_obstacle_distance.h: LEN 167, MIN_LEN 158, CRC 23).
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

namespace parallax::mavlink {

/// Message ids and CRC_EXTRA (c_library_v2: MAVLINK_MSG_ID_<NAME>, MAVLINK_MSG_ID_<NAME>_CRC).
inline constexpr std::uint32_t kHeartbeatId = 0, kHeartbeatCrcExtra = 50;
inline constexpr std::uint32_t kLocalPositionNedId = 32, kLocalPositionNedCrcExtra = 185;
inline constexpr std::uint32_t kVfrHudId = 74, kVfrHudCrcExtra = 20;
inline constexpr std::uint32_t kDistanceSensorId = 132, kDistanceSensorCrcExtra = 85;
inline constexpr std::uint32_t kObstacleDistanceId = 330, kObstacleDistanceCrcExtra = 23;
/// ardupilotmega.xml (c_library_v2 ardupilotmega/mavlink_msg_obstacle_distance_3d.h: LEN 28, CRC 130).
inline constexpr std::uint32_t kObstacleDistance3dId = 11037, kObstacleDistance3dCrcExtra = 130;

inline constexpr std::uint8_t kMavFrameBodyFrd = 12;              // MAV_FRAME_BODY_FRD
inline constexpr std::uint8_t kMavTypeOnboardController = 18;     // MAV_TYPE_ONBOARD_CONTROLLER
inline constexpr std::uint8_t kMavAutopilotInvalid = 8;           // MAV_AUTOPILOT_INVALID
inline constexpr std::uint8_t kMavStateActive = 4;                // MAV_STATE_ACTIVE
inline constexpr std::uint8_t kMavDistanceSensorUnknown = 4;      // MAV_DISTANCE_SENSOR_UNKNOWN
inline constexpr std::uint8_t kMavCompIdObstacleAvoidance = 196;  // MAV_COMP_ID_OBSTACLE_AVOIDANCE

/// CRC-16/MCRF4XX (X.25 polynomial, init 0xFFFF, reflected, no final xor), as MAVLink's crc_accumulate.
std::uint16_t crc16(const std::uint8_t* data, std::size_t size, std::uint16_t crc = 0xFFFF);
std::uint16_t crcAccumulate(std::uint8_t byte, std::uint16_t crc);

struct ObstacleDistance {
    std::uint64_t timeUsec = 0;
    std::array<std::uint16_t, 72> distancesCm{};
    std::uint16_t minDistanceCm = 0, maxDistanceCm = 0;
    std::uint8_t sensorType = kMavDistanceSensorUnknown;
    std::uint8_t increment = 5;  ///< deg; increment_f carries the same value
    float incrementF = 5.0f;
    float angleOffsetDeg = 0.0f;  ///< bearing of element 0 (its centre), clockwise from forward
    std::uint8_t frame = kMavFrameBodyFrd;
};

/// Readings below min_distance are raised to it and readings above max_distance (but not the "free" max + 1
/// nor "unknown" UINT16_MAX) lowered to it: a flight controller ignores a reading outside [min, max], so an
/// obstacle nearer than min_distance would otherwise read as no obstacle at all.
void saturateDistances(ObstacleDistance& m);

/// One obstacle as a point (ArduPilot's 3D proximity database; PX4 does not take it).
struct ObstacleDistance3d {
    std::uint32_t timeBootMs = 0;
    std::uint8_t sensorType = kMavDistanceSensorUnknown;
    std::uint8_t frame = kMavFrameBodyFrd;
    std::uint16_t obstacleId = 0;  ///< stable over frames: the same obstacle keeps its id
    float x = 0, y = 0, z = 0;     ///< m, in `frame` (body FRD: forward, right, down)
    float minDistanceM = 0, maxDistanceM = 0;
};

/// Parallax's stand-in for a scan without obstacles: the zero vector with id UINT16_MAX (a flight controller skips it as
/// a reading, distance 0, but takes its time as a new scan).
inline bool isEmptyScanMarker(const ObstacleDistance3d& m) { return m.obstacleId == 0xFFFF && m.x == 0 && m.y == 0 && m.z == 0; }

struct Heartbeat {
    std::uint8_t type = kMavTypeOnboardController, autopilot = kMavAutopilotInvalid, baseMode = 0, systemStatus = kMavStateActive;
    std::uint32_t customMode = 0;
};

struct DistanceSensor {
    std::uint32_t timeBootMs = 0;
    std::uint16_t minDistanceCm = 0, maxDistanceCm = 0, currentDistanceCm = 0;
    std::uint8_t type = 0, id = 0, orientation = 0, covariance = 0;
};

struct VfrHud {
    float airspeed = 0, groundspeed = 0, alt = 0, climb = 0;
    std::int16_t heading = 0;
    std::uint16_t throttle = 0;
};

struct LocalPositionNed {
    std::uint32_t timeBootMs = 0;
    float x = 0, y = 0, z = 0, vx = 0, vy = 0, vz = 0;
};

/// One frame off the wire, CRC checked.
struct Frame {
    std::uint8_t sequence = 0, systemId = 0, componentId = 0;
    std::uint32_t messageId = 0;
    std::vector<std::uint8_t> payload;  ///< zero-extended to the message's full length when known
};

/// Builds MAVLink 2 frames from one system/component with a running sequence number.
class Encoder {
public:
    Encoder(std::uint8_t systemId, std::uint8_t componentId) : m_systemId(systemId), m_componentId(componentId) {}
    std::vector<std::uint8_t> encode(const ObstacleDistance& m);
    std::vector<std::uint8_t> encode(const ObstacleDistance3d& m);
    std::vector<std::uint8_t> encode(const Heartbeat& m);
    std::vector<std::uint8_t> encode(const DistanceSensor& m);
    std::vector<std::uint8_t> encode(const VfrHud& m);
    /// Any payload (trailing zeros are truncated as MAVLink 2 requires).
    std::vector<std::uint8_t> frame(std::uint32_t messageId, std::uint8_t crcExtra, std::vector<std::uint8_t> payload);

private:
    std::uint8_t m_systemId, m_componentId, m_sequence = 0;
};

/// Byte-stream parser: feed datagrams or serial chunks, take complete frames. Frames with a bad CRC or an
/// unknown message id (no CRC_EXTRA to check against) are counted and skipped; MAVLink 1 frames are skipped.
class Parser {
public:
    void feed(const std::uint8_t* data, std::size_t size);
    std::optional<Frame> next();
    std::uint64_t badCrc() const { return m_badCrc; }
    std::uint64_t unknown() const { return m_unknown; }

private:
    std::vector<std::uint8_t> m_buffer;
    std::vector<Frame> m_ready;
    std::size_t m_readIndex = 0;
    std::uint64_t m_badCrc = 0, m_unknown = 0;
};

std::optional<ObstacleDistance> decodeObstacleDistance(const Frame& f);
std::optional<ObstacleDistance3d> decodeObstacleDistance3d(const Frame& f);
std::optional<DistanceSensor> decodeDistanceSensor(const Frame& f);
std::optional<VfrHud> decodeVfrHud(const Frame& f);
std::optional<LocalPositionNed> decodeLocalPositionNed(const Frame& f);
std::optional<Heartbeat> decodeHeartbeat(const Frame& f);

}  // namespace parallax::mavlink
