// The flight link's parts: the sector filter's promises (a ghost never reaches the flight controller, a real
// obstacle does within k frames, a vanished one clears after the hold, unknown never becomes free), the 3D
// obstacle messages (body frame, bounds, ids, the empty-frame marker), the latency percentiles, and the paced
// replay of a recording.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>

#include "capture/memory_source.hpp"
#include "capture/paced_source.hpp"
#include "flight/flight_messages.hpp"
#include "flight/latency_stats.hpp"
#include "flight/link_monitor.hpp"
#include "flight/mavlink_output.hpp"
#include "flight/sector_filter.hpp"
#include "ground/regions.hpp"

using namespace parallax;
using flight::SectorFilter;

namespace {

constexpr std::uint16_t kMax = 2000, kFree = kMax + 1, kUnknown = ground::kSectorUnknown;

ground::SectorsCm all(std::uint16_t cm) {
    ground::SectorsCm s;
    s.fill(cm);
    return s;
}

/// Feeds sector 0's readings frame by frame (10 frames/s) and returns what the filter reported for it.
std::vector<std::uint16_t> run(SectorFilter& f, const std::vector<std::uint16_t>& readings, std::int64_t firstIndex = 0) {
    std::vector<std::uint16_t> out;
    for (std::size_t i = 0; i < readings.size(); ++i) {
        const auto index = firstIndex + static_cast<std::int64_t>(i);
        out.push_back(f.apply(all(readings[i]), kMax, index, 0.1 * static_cast<double>(index))[0]);
    }
    return out;
}

}  // namespace

TEST(SectorFilter, OffPassesEveryFrameAsItComes) {
    SectorFilter f(1, 0);
    const std::vector<std::uint16_t> in = {500, kFree, kUnknown, 300, kFree};
    EXPECT_EQ(run(f, in), in);
}

TEST(SectorFilter, AOneFrameGhostNeverReachesTheFlightController) {
    SectorFilter f(2, 2);
    const auto out = run(f, {kFree, kFree, kFree, 150, kFree, kFree, kFree});
    for (std::size_t i = 2; i < out.size(); ++i) EXPECT_EQ(out[i], kFree) << "frame " << i;  // before k frames: unknown
    EXPECT_EQ(out[0], kUnknown);  // fewer than k frames seen: nothing is known yet
}

TEST(SectorFilter, ARealObstacleArrivesWithinConfirmFramesAndClearsAfterTheHold) {
    for (int k = 1; k <= 3; ++k)
        for (int h = 0; h <= 3; ++h) {
            SectorFilter f(k, h);
            std::vector<std::uint16_t> in(8, kFree);
            in.insert(in.end(), 10, 400);  // an obstacle at 4 m for 10 frames, from frame 8
            in.insert(in.end(), 8, kFree);
            const auto out = run(f, in);
            // reported at frame 8 + k - 1, not before
            for (int i = 0; i < 8 + k - 1; ++i) EXPECT_NE(out[i], 400) << "k " << k << " h " << h << " frame " << i;
            EXPECT_EQ(out[8 + k - 1], 400) << "k " << k << " h " << h;
            // held for h frames after it is gone (frame 18 on), free at the next
            for (int i = 18; i < 18 + h; ++i) EXPECT_EQ(out[i], 400) << "k " << k << " h " << h << " frame " << i;
            EXPECT_EQ(out[18 + h], kFree) << "k " << k << " h " << h;
        }
}

TEST(SectorFilter, UnknownIsNeverTurnedIntoFree) {
    SectorFilter f(1, 3);
    const auto out = run(f, {kFree, kFree, kUnknown, kUnknown, kUnknown, kUnknown});
    EXPECT_EQ(out[1], kFree);
    for (std::size_t i = 2; i < out.size(); ++i) EXPECT_EQ(out[i], kUnknown) << "frame " << i;
    // and an obstacle is held through blind frames, then unknown, never free
    SectorFilter g(1, 2);
    EXPECT_EQ(run(g, {300, kUnknown, kUnknown, kUnknown}), (std::vector<std::uint16_t>{300, 300, 300, kUnknown}));
}

TEST(SectorFilter, TheNearestConfirmedDistanceWins) {
    SectorFilter f(2, 1);  // an approaching obstacle: the k-th nearest of the window, never farther than k readings
    EXPECT_EQ(run(f, {800, 700, 600, 500}), (std::vector<std::uint16_t>{kUnknown, 800, 700, 600}));
}

TEST(SectorFilter, ASeekOrLoopStartsTheWindowAgain) {
    SectorFilter f(1, 3);
    run(f, {300, 300, 300}, 0);
    // frame 0 again (a loop): the old obstacle must not be held into the new pass
    EXPECT_EQ(f.apply(all(kFree), kMax, 0, 0.0)[0], kFree);
    SectorFilter g(1, 3);
    run(g, {300, 300}, 0);
    EXPECT_EQ(g.apply(all(kFree), kMax, 50, 5.0)[0], kFree);  // a 4.9 s jump
    // the same frame again (a paused view recomputed) replaces its entry instead of counting twice
    SectorFilter s(2, 0);
    EXPECT_EQ(s.apply(all(300), kMax, 7, 0.7)[0], kUnknown);
    EXPECT_EQ(s.apply(all(300), kMax, 7, 0.7)[0], kUnknown);
    EXPECT_EQ(s.apply(all(300), kMax, 8, 0.8)[0], 300);
}

TEST(FlightMessages, CameraToBodyFrdFollowsTheMountingYaw) {
    const cv::Vec3d ahead(0, 0, 5), right(2, 0, 0), below(0, 1, 0);
    EXPECT_LT(cv::norm(flight::cameraToBodyFrd(ahead, 0) - cv::Vec3d(5, 0, 0)), 1e-12);
    EXPECT_LT(cv::norm(flight::cameraToBodyFrd(right, 0) - cv::Vec3d(0, 2, 0)), 1e-12);
    EXPECT_LT(cv::norm(flight::cameraToBodyFrd(below, 0) - cv::Vec3d(0, 0, 1)), 1e-12);
    // a camera looking right: what it sees ahead is to the vehicle's right; looking back: behind
    EXPECT_LT(cv::norm(flight::cameraToBodyFrd(ahead, 90) - cv::Vec3d(0, 5, 0)), 1e-12);
    EXPECT_LT(cv::norm(flight::cameraToBodyFrd(ahead, 180) - cv::Vec3d(-5, 0, 0)), 1e-12);
    EXPECT_LT(cv::norm(flight::cameraToBodyFrd(right, -90) - cv::Vec3d(2, 0, 0)), 1e-12);
}

TEST(FlightMessages, ObstaclesAreSentAsTheirNearestPointInsideTheAcceptedRange) {
    config::PipelineConfig cfg;
    cfg.mavlink.minDistanceCm = 50;
    cfg.ground.farthestM = 20;
    pipeline::FrameResult r;
    obstacle::Obstacle a;
    a.id = 7;
    a.centerM = {0, 0, 4};
    a.nearestM = 3.5;
    obstacle::Obstacle nearOne;  // nearer than min_distance: moved onto it, not dropped
    nearOne.id = 8;
    nearOne.centerM = {0.3, 0, 0.4};
    nearOne.nearestM = 0.2;
    r.obstacles = {a, nearOne};
    cfg.regions.mountYawDeg = 180;  // a rear camera
    const auto m = flight::obstacle3dMessages(r, cfg, 1234);
    ASSERT_EQ(m.size(), 2u);
    EXPECT_EQ(m[0].obstacleId, 7);
    EXPECT_EQ(m[0].frame, mavlink::kMavFrameBodyFrd);
    EXPECT_EQ(m[0].timeBootMs, 1234u);
    EXPECT_NEAR(m[0].x, -3.5, 1e-3);  // behind the vehicle, at the nearest member's distance
    EXPECT_NEAR(m[0].y, 0, 1e-6);
    EXPECT_FLOAT_EQ(m[0].minDistanceM, 0.5f);
    EXPECT_FLOAT_EQ(m[0].maxDistanceM, 20.0f);
    const float len = std::sqrt(m[1].x * m[1].x + m[1].y * m[1].y + m[1].z * m[1].z);
    EXPECT_GE(len, m[1].minDistanceM);  // ArduPilot drops a point outside [min, max]
    EXPECT_NEAR(len, 0.5, 1e-3);
    EXPECT_LT(m[1].x, 0);  // still in the obstacle's direction: behind, and the camera's right is the vehicle's left
    EXPECT_LT(m[1].y, 0);
}

TEST(FlightMessages, AFrameWithoutObstaclesSendsTheMarkerThatRetiresThePreviousPoints) {
    config::PipelineConfig cfg;
    const auto m = flight::obstacle3dMessages(pipeline::FrameResult{}, cfg, 99);
    ASSERT_EQ(m.size(), 1u);
    EXPECT_EQ(m[0].obstacleId, 0xFFFF);
    EXPECT_EQ(m[0].x, 0);
    EXPECT_EQ(m[0].timeBootMs, 99u);
}

TEST(FlightMessages, Obstacle3dRoundTripsThroughTheParser) {
    mavlink::Encoder e(1, 196);
    mavlink::ObstacleDistance3d m;
    m.timeBootMs = 123456;
    m.obstacleId = 42;
    m.x = 1.5f;
    m.y = -0.25f;
    m.z = 0.75f;
    m.minDistanceM = 0.2f;
    m.maxDistanceM = 20.0f;
    const auto bytes = e.encode(m);
    EXPECT_EQ(bytes[7] | bytes[8] << 8 | bytes[9] << 16, 11037);
    mavlink::Parser p;
    p.feed(bytes.data(), bytes.size());
    auto frame = p.next();
    ASSERT_TRUE(frame);
    EXPECT_EQ(p.badCrc(), 0u);
    auto d = mavlink::decodeObstacleDistance3d(*frame);
    ASSERT_TRUE(d);
    EXPECT_EQ(d->timeBootMs, 123456u);
    EXPECT_EQ(d->obstacleId, 42);
    EXPECT_EQ(d->x, 1.5f);
    EXPECT_EQ(d->y, -0.25f);
    EXPECT_EQ(d->z, 0.75f);
    EXPECT_EQ(d->maxDistanceM, 20.0f);
    EXPECT_EQ(d->frame, mavlink::kMavFrameBodyFrd);
}

TEST(LatencyStats, PercentilesByNearestRank) {
    flight::LatencyStats s;
    EXPECT_TRUE(std::isnan(s.median()));
    for (int i = 1; i <= 100; ++i) s.add(i);
    s.add(NAN);  // a frame without a capture time is not counted
    EXPECT_EQ(s.count(), 100u);
    EXPECT_EQ(s.median(), 50);
    EXPECT_EQ(s.percentile(95), 95);
    EXPECT_EQ(s.percentile(99), 99);
    EXPECT_EQ(s.percentile(100), 100);
}

TEST(PacedSource, ARecordingIsReplayedAtItsFrameTimes) {
    std::vector<StereoFrame> frames(6);
    for (auto& f : frames) f.left = f.right = cv::Mat(4, 4, CV_8U, cv::Scalar(0));
    capture::MemorySource clip(frames, 20.0);  // 20 frames/s: 0.25 s from the first to the last
    capture::PacedSource paced(clip);
    std::vector<std::int64_t> readAt, captured;
    while (true) {
        auto f = paced.read();
        ASSERT_TRUE(f);
        if (!f->has_value()) break;
        readAt.push_back(steadyNowNs());
        captured.push_back((*f)->captureNs);
    }
    ASSERT_EQ(readAt.size(), 6u);
    for (std::size_t i = 1; i < 6; ++i) {
        EXPECT_EQ(captured[i] - captured[0], static_cast<std::int64_t>(i) * 50'000'000) << "frame " << i;  // the schedule
        EXPECT_GE(readAt[i], captured[i]) << "frame " << i << " returned before it was due";
    }
    // a loop back to frame 0 starts the schedule again instead of waiting for a time in the past
    ASSERT_TRUE(paced.seek(0));
    const std::int64_t before = steadyNowNs();
    ASSERT_TRUE(paced.read());
    EXPECT_LT(steadyNowNs() - before, 40'000'000);
}

TEST(LinkMonitor, PolarPlotPutsTheNoseUpAndTheRightOnTheRight) {
    mavlink::ObstacleDistance m;
    m.maxDistanceCm = 1000;
    m.distancesCm.fill(0xFFFF);
    m.distancesCm[0] = 500;   // ahead, half way out
    m.distancesCm[18] = 1001; // right: free, on the rim
    const std::string plot = flight::polarPlot(m, 4);
    std::vector<std::string> rows;
    for (std::size_t a = 0, b; (b = plot.find('\n', a)) != std::string::npos; a = b + 1) rows.push_back(plot.substr(a, b - a));
    ASSERT_EQ(rows.size(), 9u);
    const std::size_t centre = rows[4].find('^');
    ASSERT_NE(centre, std::string::npos);
    EXPECT_EQ(rows[2][centre], 'o');              // 2 rows above the vehicle (5 m of 10 m, radius 4)
    EXPECT_EQ(rows[4][centre + 8], '.');          // right, on the rim (two characters per unit across)
    EXPECT_EQ(std::count(plot.begin(), plot.end(), 'o'), 1);
}

TEST(LinkMonitor, CountsMessagesAndKeepsTheLatestScanOf3dPoints) {
    mavlink::Encoder e(1, 196);
    mavlink::Parser p;
    flight::LinkMonitor monitor;
    auto feed = [&](const std::vector<std::uint8_t>& bytes, double t) {
        p.feed(bytes.data(), bytes.size());
        while (auto f = p.next()) monitor.add(*f, t);
    };
    mavlink::ObstacleDistance3d a;
    a.timeBootMs = 100;
    a.obstacleId = 1;
    a.x = 2;
    mavlink::ObstacleDistance3d b = a;
    b.obstacleId = 2;
    feed(e.encode(a), 0.0);
    feed(e.encode(b), 0.0);
    EXPECT_EQ(monitor.obstacles3d().size(), 2u);  // one time_boot_ms: one scan
    mavlink::ObstacleDistance3d marker;
    marker.timeBootMs = 200;
    marker.obstacleId = 0xFFFF;
    feed(e.encode(marker), 0.1);
    EXPECT_TRUE(monitor.obstacles3d().empty());  // the next frame had none
    for (int i = 0; i < 11; ++i) feed(e.encode(mavlink::Heartbeat{}), 0.5 * i);
    const auto rates = monitor.rates();
    auto hb = std::find_if(rates.begin(), rates.end(), [](const auto& r) { return r.name == "HEARTBEAT"; });
    ASSERT_NE(hb, rates.end());
    EXPECT_EQ(hb->count, 11u);
    EXPECT_NEAR(hb->perSecond, 2.0, 1e-9);  // over the last 5 s: 11 arrivals 0.5 s apart
    EXPECT_NEAR(monitor.heartbeatAgeS(6.0), 1.0, 1e-9);
}

TEST(FlightMessages, ARangeSensorCullsOnlyTheCameraItFaces) {
    EXPECT_TRUE(flight::rangeSensorFacesCamera(0, 0));     // forward rangefinder, forward camera
    EXPECT_TRUE(flight::rangeSensorFacesCamera(4, 180));   // yaw 180, rear camera
    EXPECT_TRUE(flight::rangeSensorFacesCamera(4, -170));
    EXPECT_TRUE(flight::rangeSensorFacesCamera(7, -45));   // yaw 315 = -45
    EXPECT_FALSE(flight::rangeSensorFacesCamera(0, 180));
    EXPECT_FALSE(flight::rangeSensorFacesCamera(2, 0));    // right-facing, forward camera
    EXPECT_FALSE(flight::rangeSensorFacesCamera(25, 0));   // MAV_SENSOR_ROTATION_PITCH_270: down (altitude)
    EXPECT_FALSE(flight::rangeSensorFacesCamera(24, 0));   // up
}

namespace {

pipeline::FrameResult frameWithSectors(std::int64_t index, std::initializer_list<std::pair<int, std::uint16_t>> readings) {
    pipeline::FrameResult r;
    r.index = index;
    r.timestampS = 0.1 * static_cast<double>(index);
    r.captureNs = steadyNowNs();
    ground::Regions regions;
    regions.maxDistanceCm = kMax;
    regions.sectorsCm.fill(kUnknown);
    for (auto [s, cm] : readings) regions.sectorsCm[static_cast<std::size_t>(s)] = cm;
    r.regions = regions;
    return r;
}

}  // namespace

TEST(MavlinkOutput, TwoHeadsAreFusedNearestFirstAndASilentHeadSeesNothing) {
    config::PipelineConfig front, rear;
    front.mavlink.sectorHoldFrames = rear.mavlink.sectorHoldFrames = 0;
    rear.regions.mountYawDeg = 180;
    flight::MavlinkOutput out({front, rear}, flight::MavlinkOutput::TimeBase::CaptureClock);
    ASSERT_TRUE(out.publish(frameWithSectors(0, {{0, 500}, {1, kFree}}), 0));
    auto sent = out.publish(frameWithSectors(0, {{36, 700}, {0, 400}, {1, 900}, {2, kFree}}), 1);
    ASSERT_TRUE(sent);
    EXPECT_EQ(sent->sectorsCm[0], 400);      // both see it: the nearer
    EXPECT_EQ(sent->sectorsCm[1], 900);      // free for one, 9 m for the other: 9 m, never free
    EXPECT_EQ(sent->sectorsCm[2], kFree);    // free where one sees it free and none nearer
    EXPECT_EQ(sent->sectorsCm[36], 700);
    EXPECT_EQ(sent->sectorsCm[18], kUnknown);  // nobody sees it
    // the rear head falls silent: after kHeadTimeoutS its sectors are no longer vouched for
    std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int>(flight::MavlinkOutput::kHeadTimeoutS * 1000) + 100));
    sent = out.publish(frameWithSectors(1, {{0, 500}}), 0);
    ASSERT_TRUE(sent);
    EXPECT_EQ(sent->sectorsCm[0], 500);
    EXPECT_EQ(sent->sectorsCm[36], kUnknown);
}

TEST(MavlinkOutput, HeadsPublishFromTheirOwnThreads) {
    // fly's cameras publish from their engines' threads while the heartbeat timer sends: every frame's messages go
    // out whole (the parser finds every one, no CRC error), none is lost. Run under ThreadSanitizer in CI.
    config::PipelineConfig front, rear;
    rear.regions.mountYawDeg = 180;
    front.mavlink.sendObstacles3d = rear.mavlink.sendObstacles3d = true;
    flight::MavlinkOutput out({front, rear}, flight::MavlinkOutput::TimeBase::CaptureClock);
    std::mutex bytesMutex;
    mavlink::Parser parser;
    out.setTap([&](const std::vector<std::uint8_t>& bytes) {
        std::lock_guard lock(bytesMutex);
        parser.feed(bytes.data(), bytes.size());
    });
    constexpr int kFrames = 50;
    auto fly = [&](std::size_t head) {
        for (int i = 0; i < kFrames; ++i) ASSERT_TRUE(out.publish(frameWithSectors(i, {{head == 0 ? 0 : 36, 500}}), head));
    };
    std::thread a(fly, 0), b(fly, 1), beat([&] {
        for (int i = 0; i < 10; ++i) ASSERT_TRUE(out.heartbeat());
    });
    a.join();
    b.join();
    beat.join();
    int sectors = 0, points = 0, heartbeats = 0;
    while (auto f = parser.next()) {
        sectors += f->messageId == mavlink::kObstacleDistanceId;
        points += f->messageId == mavlink::kObstacleDistance3dId;
        heartbeats += f->messageId == mavlink::kHeartbeatId;
    }
    EXPECT_EQ(parser.badCrc(), 0u);
    EXPECT_EQ(sectors, 2 * kFrames);
    EXPECT_GE(points, 2 * kFrames);  // no sphere obstacles: the blocked sectors as points (both messages are on)
    EXPECT_EQ(heartbeats, 10);
    EXPECT_EQ(out.latency().count(), 2u * kFrames);
}

TEST(FlightMessages, PitchAndOffsetPlaceTheCameraOnTheVehicle) {
    // pitched up 90 deg: the camera looks up (-z in FRD); its right stays right
    EXPECT_LT(cv::norm(flight::cameraToBodyFrd({0, 0, 5}, 0, 90) - cv::Vec3d(0, 0, -5)), 1e-12);
    EXPECT_LT(cv::norm(flight::cameraToBodyFrd({1, 0, 0}, 0, 90) - cv::Vec3d(0, 1, 0)), 1e-12);
    // pitched down 30 deg: ahead becomes ahead and below
    const cv::Vec3d down30 = flight::cameraToBodyFrd({0, 0, 2}, 0, -30);
    EXPECT_NEAR(down30[0], 2 * std::cos(CV_PI / 6), 1e-12);
    EXPECT_NEAR(down30[2], 2 * std::sin(CV_PI / 6), 1e-12);
    // a rear camera 0.3 m behind the centre and 0.1 m below: a point 2 m behind it is 2.3 m behind the centre
    EXPECT_LT(cv::norm(flight::cameraToBodyFrd({0, 0, 2}, 180, 0, {-0.3, 0, 0.1}) - cv::Vec3d(-2.3, 0, 0.1)), 1e-12);
}

TEST(Sectors, FromTheVehicleCentreOfAnOffsetCamera) {
    ground::SectorsCm cam;
    cam.fill(ground::kSectorUnknown);
    cam[0] = 300;           // 3 m straight ahead of the camera
    cam[1] = kFree;
    cam[18] = 200;          // 2 m to its right
    // camera 0.5 m ahead of the centre: ahead is 3.5 m from the centre; right is atan(2/0.5) = 76 deg, sqrt(4.25) m
    const auto centred = ground::fromVehicleCentre(cam, kMax, 0.5, 0);
    EXPECT_EQ(centred[0], 350);
    EXPECT_EQ(centred[1], kFree);            // free and unknown keep their state
    EXPECT_EQ(centred[36], kUnknown);
    EXPECT_EQ(centred[15], 206);             // the obstacle at bearing 76 deg, sqrt(0.25 + 4) m: bin 15
    EXPECT_LE(centred[18], 206);             // and its own sector keeps it (moved), never lost to the bin boundary
    EXPECT_EQ(ground::fromVehicleCentre(cam, kMax, 0, 0), cam);  // a camera at the centre: unchanged
}

TEST(MavlinkOutput, WithBothMessagesTheScanCarriesTheSectorsAndGoesFirst) {
    // ArduPilot lets a 3D scan replace the faces the sectors filled: the scan must hold every blocked sector too (no
    // face farther than its sectors), and go before the sectors of its frame.
    config::PipelineConfig cfg;
    cfg.mavlink.sendObstacles3d = true;
    cfg.mavlink.sectorHoldFrames = 0;
    flight::MavlinkOutput out(cfg, flight::MavlinkOutput::TimeBase::CaptureClock);
    std::vector<std::uint32_t> order;
    mavlink::Parser parser;
    out.setTap([&](const std::vector<std::uint8_t>& bytes) { parser.feed(bytes.data(), bytes.size()); });
    ASSERT_TRUE(out.publish(frameWithSectors(0, {{0, 200}, {18, 700}, {36, kFree}})));
    std::vector<mavlink::ObstacleDistance3d> points;
    while (auto f = parser.next()) {
        order.push_back(f->messageId);
        if (auto p = mavlink::decodeObstacleDistance3d(*f)) points.push_back(*p);
    }
    ASSERT_FALSE(order.empty());
    EXPECT_EQ(order.back(), mavlink::kObstacleDistanceId);  // the sectors last
    ASSERT_EQ(points.size(), 2u);                           // sectors 0 and 18; free 36 gives none
    EXPECT_NEAR(points[0].x, 2.0, 1e-5);
    EXPECT_NEAR(points[0].y, 0.0, 1e-5);
    EXPECT_NEAR(points[1].x, 0.0, 1e-5);  // bearing 90 deg: to the right
    EXPECT_NEAR(points[1].y, 7.0, 1e-5);
    EXPECT_EQ(points[1].obstacleId, 0xFFFF);
}
