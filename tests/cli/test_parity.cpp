// Parity: one clip and one config through the desk app's path (Runner, playing as the GUI plays), `parallax-cli run`
// and `parallax-cli fly` (MAVLink to a UDP listener on 127.0.0.1) give byte-identical obstacles.jsonl lines and
// OBSTACLE_DISTANCE payloads (time_usec aside: it is the capture clock of each run). What the desk app shows is what
// the drone does.
//
// test_parity CLI SOURCE_DIR SCRATCH [EMULATOR...]: EMULATOR runs CLI (qemu-aarch64 -L SYSROOT in the arm64 stage).
// With PARALLAX_PARITY_REFERENCE=DIR the lines are also compared with DIR/obstacles.jsonl (the x86 build's, written
// to SCRATCH/desk/obstacles.jsonl by its own run of this test).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "base/strings.hpp"
#include "config/config_io.hpp"
#include "flight/mavlink_output.hpp"
#include "mavlink/link.hpp"
#include "mavlink/mavlink.hpp"
#include "pipeline/result_io.hpp"
#include "pipeline/runner.hpp"
#include "pipeline/sources.hpp"
#include "support/test_support.hpp"

using namespace parallax;
namespace fs = std::filesystem;

namespace {

std::string g_cli, g_sourceDir, g_scratch, g_emulator;

std::string shellQuoted(const std::string& s) { return "'" + s + "'"; }

/// Runs the CLI (through the emulator, if any) in the scratch folder; its stdout.
std::string runCli(const std::string& args, int& exitCode) {
    const std::string command = "cd " + shellQuoted(g_scratch) + " && " + g_emulator + shellQuoted(g_cli) + " " + args + " 2>cli-stderr.txt";
    std::string out;
    FILE* pipe = popen(command.c_str(), "r");
    if (!pipe) {
        exitCode = -1;
        return out;
    }
    char buffer[4096];
    while (std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) out.append(buffer, n);
    const int status = pclose(pipe);
    exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return out;
}

std::string cliStderr() {
    std::ifstream in(g_scratch + "/cli-stderr.txt");
    return {std::istreambuf_iterator<char>(in), {}};
}

std::vector<std::string> lines(const std::string& text) {
    std::vector<std::string> out;
    std::size_t start = 0;
    while (start < text.size()) {
        std::size_t end = text.find('\n', start);
        if (end == std::string::npos) end = text.size();
        if (end > start) out.push_back(text.substr(start, end - start));
        start = end + 1;
    }
    return out;
}

std::vector<std::string> fileLines(const std::string& path) {
    std::ifstream in(path);
    return lines({std::istreambuf_iterator<char>(in), {}});
}

/// OBSTACLE_DISTANCE payloads in a byte stream, time_usec (the first 8 bytes) zeroed.
std::vector<std::vector<std::uint8_t>> sectorPayloads(mavlink::Parser& parser) {
    std::vector<std::vector<std::uint8_t>> out;
    while (auto f = parser.next()) {
        if (f->messageId != mavlink::kObstacleDistanceId) continue;
        std::fill_n(f->payload.begin(), 8, 0);
        out.push_back(f->payload);
    }
    return out;
}

}  // namespace

TEST(Parity, TheDeskAppRunAndFlyGiveTheSameObstaclesAndSectors) {
    ASSERT_FALSE(g_cli.empty()) << "usage: test_parity CLI SOURCE_DIR SCRATCH [EMULATOR...]";
    fs::remove_all(g_scratch);
    fs::create_directories(g_scratch);
    const std::string configPath = g_sourceDir + "/samples/sample-flight.yaml";
    int rc = 0;
    runCli("sample --out clip --frames 30", rc);
    ASSERT_EQ(rc, 0) << cliStderr();
    runCli("export --config " + shellQuoted(configPath) + " --calibration clip/calibration.yaml --out bundle", rc);
    ASSERT_EQ(rc, 0) << cliStderr();

    // The desk app's path: the Runner plays the clip once, as fast as processing allows; the listener takes every
    // result as it comes (on the engine's thread), and the Flight link view's MavlinkOutput encodes it.
    const auto loaded = config::loadConfigFile(configPath);
    ASSERT_TRUE(loaded.config) << loaded.report();
    auto opened = pipeline::openAnySource("sample:" + g_scratch + "/clip");
    ASSERT_TRUE(opened) << opened.error();
    std::vector<std::string> desk;
    mavlink::Parser deskBytes;
    flight::MavlinkOutput deskOutput(*loaded.config, flight::MavlinkOutput::TimeBase::CaptureClock);
    deskOutput.setTap([&](const std::vector<std::uint8_t>& bytes) { deskBytes.feed(bytes.data(), bytes.size()); });
    std::mutex deskMutex;
    std::atomic<bool> ended{false};
    {
        pipeline::Runner* self = nullptr;
        pipeline::Runner runner(std::move(*opened), *loaded.config, [&] {
            if (!self) return;
            if (auto r = self->takeLatest()) {
                std::lock_guard lock(deskMutex);
                desk.push_back(pipeline::obstaclesJson(*r));
                ASSERT_TRUE(deskOutput.publish(*r));
            }
            if (!self->playing()) ended = true;
        }, {false, false, 0.0});
        self = &runner;
        runner.setPlaying(true);  // only now: the listener needs `self`
        // The clip's end pauses playback (ended) while its last frames may still be in flight: wait for them too.
        for (int i = 0; i < 6000 && !(ended && runner.framesDone() == 30); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
        ASSERT_TRUE(ended) << "the desk app's run did not reach the clip's end";
        ASSERT_EQ(runner.framesDone(), 30u);
        EXPECT_EQ(runner.lastError(), "");
    }
    ASSERT_EQ(desk.size(), 30u);
    fs::create_directories(g_scratch + "/desk");
    {
        std::ofstream out(g_scratch + "/desk/obstacles.jsonl");
        for (const auto& l : desk) out << l << "\n";
    }

    // parallax-cli run.
    runCli("run --source sample:clip --config " + shellQuoted(configPath) + " --out run", rc);
    ASSERT_EQ(rc, 0) << cliStderr();
    const auto run = fileLines(g_scratch + "/run/obstacles.jsonl");

    // parallax-cli fly: MAVLink to a UDP listener here, the JSON lines on stdout (less fly's own head and link fields).
    const int port = test::freeLoopbackUdpPort();
    ASSERT_GT(port, 0);
    auto listener = mavlink::openListener("udp:127.0.0.1:" + std::to_string(port));
    ASSERT_TRUE(listener) << listener.error();
    mavlink::Parser flyBytes;
    std::atomic<bool> listening{true};
    std::thread receiver([&] {
        while (listening) {
            auto got = (*listener)->receive(50);
            if (got && !got->empty()) flyBytes.feed(got->data(), got->size());
        }
    });
    const std::string flyOut = runCli("fly --bundle bundle --source sample:clip --no-pace --json - --mavlink udp:127.0.0.1:" + std::to_string(port), rc);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the last datagrams
    listening = false;
    receiver.join();
    ASSERT_EQ(rc, 0) << cliStderr();
    std::vector<std::string> fly;
    for (const auto& l : lines(flyOut)) {
        auto j = nlohmann::json::parse(l, nullptr, false);
        if (j.is_discarded() || j.contains("summary")) continue;
        j.erase("head");
        j.erase("link");
        fly.push_back(j.dump());
    }

    ASSERT_EQ(run.size(), desk.size());
    ASSERT_EQ(fly.size(), desk.size());
    for (std::size_t i = 0; i < desk.size(); ++i) {
        EXPECT_EQ(run[i], desk[i]) << "frame " << i << ": run and the desk app differ";
        EXPECT_EQ(fly[i], desk[i]) << "frame " << i << ": fly and the desk app differ";
    }
    const auto deskSectors = sectorPayloads(deskBytes), flySectors = sectorPayloads(flyBytes);
    EXPECT_EQ(deskSectors.size(), desk.size());
    ASSERT_EQ(flySectors.size(), deskSectors.size()) << "OBSTACLE_DISTANCE messages received from fly";
    for (std::size_t i = 0; i < deskSectors.size(); ++i) EXPECT_EQ(flySectors[i], deskSectors[i]) << "OBSTACLE_DISTANCE of frame " << i;
    EXPECT_EQ(flyBytes.badCrc(), 0u);

    // The frames are not trivially equal: something is seen, and the sectors are not all free.
    std::size_t withObstacles = 0;
    for (const auto& l : desk) withObstacles += nlohmann::json::parse(l)["obstacles"].empty() ? 0 : 1;
    EXPECT_GT(withObstacles, 0u);

    if (const char* reference = std::getenv("PARALLAX_PARITY_REFERENCE")) {
        const auto other = fileLines(std::string(reference) + "/obstacles.jsonl");
        ASSERT_EQ(other.size(), desk.size()) << reference;
        for (std::size_t i = 0; i < desk.size(); ++i) EXPECT_EQ(desk[i], other[i]) << "frame " << i << ": this build and " << reference << " differ";
    }
}

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    if (argc >= 4) {
        g_cli = argv[1];
        g_sourceDir = argv[2];
        g_scratch = argv[3];
        for (int i = 4; i < argc; ++i) g_emulator += shellQuoted(argv[i]) + " ";
    }
    return RUN_ALL_TESTS();
}
