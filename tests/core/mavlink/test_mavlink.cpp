#include <gtest/gtest.h>

#include "mavlink/mavlink.hpp"

using namespace parallax::mavlink;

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
