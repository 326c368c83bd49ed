#include <gtest/gtest.h>

#include "mavlink/link.hpp"
#include "mavlink/mavlink.hpp"

using namespace parallax::mavlink;
namespace mavlink = parallax::mavlink;

TEST(Mavlink, CrcIsMcrf4xx) {
    // The CRC-16/MCRF4XX check value of "123456789" is 0x6F91 (catalogue of parametrised CRC algorithms).
    const char* text = "123456789";
    EXPECT_EQ(crc16(reinterpret_cast<const std::uint8_t*>(text), 9), 0x6F91);
}

TEST(Mavlink, HeartbeatFrameLayout) {
    Encoder e(1, 196);
    const auto bytes = e.encode(Heartbeat{});
    ASSERT_GE(bytes.size(), 12u);
    EXPECT_EQ(bytes[0], 0xFD);
    EXPECT_EQ(bytes[1], bytes.size() - 12);  // payload length
    EXPECT_EQ(bytes[4], 0);                  // first sequence number
    EXPECT_EQ(bytes[5], 1);
    EXPECT_EQ(bytes[6], 196);
    EXPECT_EQ(bytes[7] | bytes[8] << 8 | bytes[9] << 16, 0);
    EXPECT_EQ(e.encode(Heartbeat{})[4], 1);  // the sequence runs on
}

TEST(Mavlink, ObstacleDistanceRoundTripsThroughTheParser) {
    Encoder e(3, 7);
    ObstacleDistance m;
    m.timeUsec = 123456789012ull;
    for (std::size_t i = 0; i < 72; ++i) m.distancesCm[i] = static_cast<std::uint16_t>(i < 12 ? 100 + i : 65535);
    m.minDistanceCm = 20;
    m.maxDistanceCm = 2000;
    m.angleOffsetDeg = -2.5f;
    Parser p;
    // Garbage before, a frame with a flipped byte, then the good frame: only the good one comes out.
    const std::vector<std::uint8_t> junk = {0x00, 0x12, 0x55, 0x01};
    auto bad = e.encode(m);
    bad[20] ^= 0x40;
    const auto good = e.encode(m);
    p.feed(junk.data(), junk.size());
    p.feed(bad.data(), bad.size());
    p.feed(good.data(), 10);  // split across two reads
    p.feed(good.data() + 10, good.size() - 10);
    auto f = p.next();
    ASSERT_TRUE(f.has_value());
    EXPECT_FALSE(p.next().has_value());
    EXPECT_GE(p.badCrc(), 1u);
    EXPECT_EQ(f->systemId, 3);
    EXPECT_EQ(f->componentId, 7);
    const auto d = decodeObstacleDistance(*f);
    ASSERT_TRUE(d.has_value());
    EXPECT_EQ(d->timeUsec, m.timeUsec);
    EXPECT_EQ(d->distancesCm, m.distancesCm);
    EXPECT_EQ(d->maxDistanceCm, 2000);
    EXPECT_FLOAT_EQ(d->angleOffsetDeg, -2.5f);
    EXPECT_EQ(d->frame, kMavFrameBodyFrd);
}

TEST(Mavlink, TrailingZerosAreTruncatedAndRestored) {
    Encoder e(1, 1);
    DistanceSensor s;
    s.currentDistanceCm = 150;  // extensions (fov, quaternion, quality) are all zero: cut from the wire
    const auto bytes = e.encode(s);
    EXPECT_EQ(bytes[1], 9);  // up to current_distance's high byte... type, id, orientation, covariance are 0 too
    Parser p;
    p.feed(bytes.data(), bytes.size());
    const auto f = p.next();
    ASSERT_TRUE(f.has_value());
    EXPECT_EQ(f->payload.size(), 39u);
    EXPECT_EQ(decodeDistanceSensor(*f)->currentDistanceCm, 150);
}

TEST(Mavlink, VfrHudRoundTrip) {
    Encoder e(1, 1);
    VfrHud h;
    h.groundspeed = 3.5f;
    h.heading = -12;
    const auto bytes = e.encode(h);
    Parser p;
    p.feed(bytes.data(), bytes.size());
    const auto v = decodeVfrHud(*p.next());
    ASSERT_TRUE(v.has_value());
    EXPECT_FLOAT_EQ(v->groundspeed, 3.5f);
    EXPECT_EQ(v->heading, -12);
}

// Issue 15, item 7: udp:127.0.0.1:70000 sent to port 4464 (getaddrinfo wraps it), port 0 was accepted.
TEST(MavlinkLink, PortsAndBaudRatesAreChecked) {
    for (const char* uri : {"udp:127.0.0.1:70000", "udp:127.0.0.1:0", "udp:127.0.0.1:-1", "udp:127.0.0.1:14550x", "udp:127.0.0.1:"}) {
        const auto link = mavlink::openLink(uri);
        ASSERT_FALSE(link.isOk()) << uri;
        EXPECT_NE(link.error().find("is not a UDP port (1..65535)"), std::string::npos) << uri << ": " << link.error();
    }
    EXPECT_TRUE(mavlink::openLink("udp:127.0.0.1:65535").isOk());
    EXPECT_NE(mavlink::openLink("serial:/dev/null:57600x").error().find("unsupported baud rate"), std::string::npos);
}

// A reading nearer than min_distance is ignored by the flight controller: it is raised to min_distance, never
// dropped; free (max + 1) and unknown (UINT16_MAX) stay as they are.
TEST(Mavlink, DistancesSaturateIntoTheReportedRange) {
    mavlink::ObstacleDistance m;
    m.minDistanceCm = 30;
    m.maxDistanceCm = 2000;
    m.distancesCm.fill(0xFFFF);
    m.distancesCm[0] = 0;
    m.distancesCm[1] = 12;
    m.distancesCm[2] = 420;
    m.distancesCm[3] = 2001;
    m.distancesCm[4] = 2500;
    mavlink::saturateDistances(m);
    EXPECT_EQ(m.distancesCm[0], 30);
    EXPECT_EQ(m.distancesCm[1], 30);
    EXPECT_EQ(m.distancesCm[2], 420);
    EXPECT_EQ(m.distancesCm[3], 2001);  // free
    EXPECT_EQ(m.distancesCm[4], 2000);
    EXPECT_EQ(m.distancesCm[5], 0xFFFF);
}
