// The flight runtime in process: a bundle flown on a recorded clip against a flight controller played by the test on
// a UDP socket. It hears the heartbeat and one OBSTACLE_DISTANCE per frame, its DISTANCE_SENSOR reaches the culling
// of later frames, a stop ends a looping flight, and a flight that cannot start leaves no recording behind.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <thread>

#include "deploy/bundle.hpp"
#include "flight/flight.hpp"
#include "mavlink/link.hpp"
#include "mavlink/mavlink.hpp"
#include "sim/clip.hpp"
#include "support/test_support.hpp"

using namespace parallax;
namespace fs = std::filesystem;

namespace {

/// A 12-frame clip at 10 frames/s and a bundle for it, in the test's own folder (ctest runs the tests in parallel
/// processes: a shared folder would be written by two at once).
struct Bench {
    std::string clip, bundle;
};
Bench makeBench(const std::string& dir) {
    Bench out{dir + "/clip", dir + "/bundle"};
    sim::SceneSpec spec;
    spec.frames = 12;
    const Status clip = sim::writeClip(spec, out.clip);
    EXPECT_TRUE(clip.isOk()) << clip.message();
    const Status bundle = deploy::writeBundle(out.bundle, config::PipelineConfig{}, sim::calibrationOf(spec), "test");
    EXPECT_TRUE(bundle.isOk()) << bundle.message();
    return out;
}

}  // namespace

TEST(Flight, AFlightControllerHearsEveryFrameAndItsRangeSensorIsUsed) {
    const Bench b = makeBench(test::scratchDir());
    const int port = test::freeLoopbackUdpPort();
    ASSERT_GT(port, 0);
    auto fc = mavlink::openListener("udp:127.0.0.1:" + std::to_string(port));  // the flight controller
    ASSERT_TRUE(fc) << fc.error();

    flight::FlightSettings settings;
    settings.heads = {{b.bundle, "sample:" + b.clip}};
    settings.mavlinkUri = "udp:127.0.0.1:" + std::to_string(port);
    settings.pace = true;  // 12 frames at 10 frames/s: time for the flight controller to answer
    auto prepared = flight::Flight::prepare(settings);
    ASSERT_TRUE(prepared) << prepared.error();
    flight::Flight& f = **prepared;

    std::atomic<bool> listening{true};
    std::atomic<int> heartbeats{0}, sectors{0};
    std::jthread controller([&] {
        mavlink::Parser parser;
        mavlink::Encoder encoder(1, 1);
        bool answered = false;
        while (listening) {
            auto got = (*fc)->receive(20);
            if (!got || got->empty()) continue;
            parser.feed(got->data(), got->size());
            while (auto frame = parser.next()) {
                if (mavlink::decodeHeartbeat(*frame)) ++heartbeats;
                if (frame->messageId == mavlink::kObstacleDistanceId) ++sectors;
            }
            if (sectors > 0 && !answered) {  // a forward ultrasonic sensor sees something at 1.5 m
                mavlink::DistanceSensor d;
                d.minDistanceCm = 20;
                d.maxDistanceCm = 700;
                d.currentDistanceCm = 150;
                d.type = 1;
                d.orientation = 0;
                ASSERT_TRUE((*fc)->send(encoder.encode(d)));
                answered = true;
            }
        }
    });
    std::mutex mutex;
    std::vector<std::vector<filter::CullReport>> culling;
    const Status flown = f.fly([&](const pipeline::FrameResult& r, std::size_t head, const flight::SentFrame&) {
        EXPECT_EQ(head, 0u);
        std::lock_guard lock(mutex);
        culling.push_back(r.culling);
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    listening = false;
    controller.join();
    ASSERT_TRUE(flown) << flown.message();

    EXPECT_EQ(f.report().framesPerHead, std::vector<std::int64_t>{12});
    EXPECT_EQ(sectors, 12);
    EXPECT_GE(heartbeats, 1);
    // Early frames cull with the clip's recorded readings (no live one yet); once the flight controller's reading
    // arrived, it is the one used.
    ASSERT_EQ(culling.size(), 12u);
    bool live = false;
    for (const auto& frame : culling)
        for (const auto& c : frame) live = live || (c.sensor == "ultrasonic" && std::abs(c.distanceM - 1.5) < 1e-9);
    EXPECT_TRUE(live) << "the DISTANCE_SENSOR never reached the culling";
    EXPECT_NE(culling.front().size(), 0u) << "the first frames use the clip's recorded ranges";
}

TEST(Flight, StopEndsALoopingFlightAndJoinsItsThreads) {
    const Bench b = makeBench(test::scratchDir());
    flight::FlightSettings settings;
    settings.heads = {{b.bundle, "sample:" + b.clip}, {b.bundle, "sample:" + b.clip}};  // two heads, no link
    settings.loop = true;
    settings.pace = true;
    auto prepared = flight::Flight::prepare(settings);
    ASSERT_TRUE(prepared) << prepared.error();
    flight::Flight& f = **prepared;
    std::atomic<int> frames{0};
    std::atomic<bool> landed{false};
    std::jthread stopper([&] {
        while (frames < 20 && !landed) std::this_thread::sleep_for(std::chrono::milliseconds(10));  // past the first loop of each
        f.stop();
    });
    const auto start = std::chrono::steady_clock::now();
    const Status flown = f.fly([&](const pipeline::FrameResult&, std::size_t, const flight::SentFrame&) { ++frames; });
    landed = true;
    EXPECT_TRUE(flown) << flown.message();
    const auto report = f.report();
    ASSERT_EQ(report.framesPerHead.size(), 2u);
    EXPECT_GE(report.framesPerHead[0] + report.framesPerHead[1], 20);
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(60)) << "it stopped";
}

TEST(Flight, AFlightThatCannotStartLeavesNothingBehind) {
    const std::string scratch = test::scratchDir();
    const Bench b = makeBench(scratch);
    const std::string record = scratch + "/never";
    flight::FlightSettings settings;
    settings.heads = {{b.bundle, "sample:" + b.clip}, {b.bundle, "seq:/nonexistent/a_*.png,/nonexistent/b_*.png"}};
    settings.recordMavlink = record + ".tlog";
    auto prepared = flight::Flight::prepare(settings);
    ASSERT_FALSE(prepared);
    EXPECT_NE(prepared.error().find("/nonexistent"), std::string::npos) << prepared.error();
    EXPECT_FALSE(fs::exists(record + ".tlog"));

    // A source of another size than its bundle's camera is refused by name.
    sim::SceneSpec small;
    small.width = 160;
    small.height = 120;
    small.frames = 2;
    const std::string other = scratch + "/small_clip";
    ASSERT_TRUE(sim::writeClip(small, other).isOk());
    settings.heads = {{b.bundle, "sample:" + other}};
    prepared = flight::Flight::prepare(settings);
    ASSERT_FALSE(prepared);
    EXPECT_NE(prepared.error().find("its calibration is for"), std::string::npos) << prepared.error();
}
