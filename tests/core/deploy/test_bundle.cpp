#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "deploy/bundle.hpp"
#include "support/test_support.hpp"

using namespace parallax;

namespace {
calib::StereoCalibration nominal() { return calib::rectifiedCalibration({320, 240}, 280, 0.12, 159.5, 119.5); }
}  // namespace

TEST(Bundle, WritesAndReadsBackExactly) {
    const std::string dir = test::scratchDir() + "/bundle_roundtrip";
    config::PipelineConfig cfg;
    cfg.sad.window = 9;
    cfg.regions.marginM = 0.45;
    ASSERT_TRUE(deploy::writeBundle(dir, cfg, nominal(), "test").isOk());
    auto b = deploy::readBundle(dir);
    ASSERT_TRUE(b.isOk()) << b.error();
    EXPECT_EQ(b->config.sad.window, 9);
    EXPECT_DOUBLE_EQ(b->config.regions.marginM, 0.45);
    EXPECT_EQ(b->calibration.imageSize, cv::Size(320, 240));
    EXPECT_NEAR(b->calibration.baselineM(), 0.12, 1e-12);
    // Writing again replaces it whole (no .tmp or .old left behind).
    ASSERT_TRUE(deploy::writeBundle(dir, cfg, nominal(), "test").isOk());
    EXPECT_FALSE(std::filesystem::exists(dir + ".tmp"));
    EXPECT_TRUE(deploy::readBundle(dir).isOk());
}

TEST(Bundle, SummaryTellsPeopleWhatChangedAndIsChecksummed) {
    const std::string dir = test::scratchDir() + "/bundle_summary";
    config::PipelineConfig cfg;
    cfg.sad.window = 9;
    ASSERT_TRUE(deploy::writeBundle(dir, cfg, nominal(), "test").isOk());
    std::ifstream in(dir + "/summary.txt");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("camera: 320x240, baseline 0.120 m"), std::string::npos) << text;
    EXPECT_NE(text.find("1 parameter(s) differ from the defaults"), std::string::npos) << text;
    EXPECT_NE(text.find("sad.window = 9"), std::string::npos) << text;
    std::ofstream(dir + "/summary.txt", std::ios::app) << "edited\n";
    auto altered = deploy::readBundle(dir);
    ASSERT_FALSE(altered.isOk());
    EXPECT_NE(altered.error().find("summary.txt does not match its checksum"), std::string::npos) << altered.error();
}

TEST(Bundle, RefusesAlteredMissingOrForeignContent) {
    const std::string dir = test::scratchDir() + "/bundle_refuse";
    ASSERT_TRUE(deploy::writeBundle(dir, {}, nominal(), "test").isOk());
    {
        std::ofstream f(dir + "/config.yaml", std::ios::app);
        f << "# edited by hand\n";
    }
    auto altered = deploy::readBundle(dir);
    ASSERT_FALSE(altered.isOk());
    EXPECT_NE(altered.error().find("config.yaml does not match its checksum"), std::string::npos) << altered.error();

    ASSERT_TRUE(deploy::writeBundle(dir, {}, nominal(), "test").isOk());
    std::filesystem::remove(dir + "/calibration.yaml");
    auto missing = deploy::readBundle(dir);
    ASSERT_FALSE(missing.isOk());
    EXPECT_NE(missing.error().find("calibration.yaml is missing"), std::string::npos) << missing.error();

    ASSERT_TRUE(deploy::writeBundle(dir, {}, nominal(), "test").isOk());
    {
        std::ofstream f(dir + "/manifest.json", std::ios::trunc);
        f << R"({"format": "parallax-bundle", "bundle_version": 99})";
    }
    auto version = deploy::readBundle(dir);
    ASSERT_FALSE(version.isOk());
    EXPECT_NE(version.error().find("bundle_version 99 is not supported"), std::string::npos) << version.error();

    auto none = deploy::readBundle(dir + "/nowhere");
    ASSERT_FALSE(none.isOk());
    EXPECT_NE(none.error().find("not a bundle folder"), std::string::npos);
}

TEST(Bundle, RefusesAnInvalidConfigBeforeWriting) {
    const std::string dir = test::scratchDir() + "/bundle_invalid";
    config::PipelineConfig cfg;
    cfg.sgbm.p2 = 1;  // below P1: a cross-field rule
    cfg.sgbm.p1 = 100;
    const Status s = deploy::writeBundle(dir, cfg, nominal(), "test");
    EXPECT_FALSE(s.isOk());
    EXPECT_FALSE(std::filesystem::exists(dir));
}

#include <csignal>
#include <random>
#include <sys/wait.h>
#include <unistd.h>

#include "config/config_io.hpp"

namespace {

/// Forks a writer that saves in a loop, kills it with SIGKILL after a random delay, and checks the file still loads.
template <class Save, class Check>
void killWriterRepeatedly(Save save, Check check, int rounds) {
    std::mt19937 rng(42);
    for (int i = 0; i < rounds; ++i) {
        const pid_t pid = ::fork();
        ASSERT_GE(pid, 0);
        if (pid == 0) {
            for (int k = 0;; ++k) save(k);  // until killed
        }
        ::usleep(static_cast<useconds_t>(std::uniform_int_distribution<int>(2000, 40000)(rng)));
        ::kill(pid, SIGKILL);
        int status = 0;
        ::waitpid(pid, &status, 0);
        ASSERT_TRUE(WIFSIGNALED(status)) << "the writer must have been killed mid-loop";
        check(i);
    }
}

}  // namespace

TEST(AtomicSave, KillingTheConfigWriterNeverLeavesATruncatedFile) {
    const std::string path = test::scratchDir() + "/config.yaml";
    ASSERT_TRUE(config::saveConfigFile({}, path).isOk());
    killWriterRepeatedly(
        [&](int k) {
            config::PipelineConfig c;
            c.sad.window = 3 + 2 * (k % 10);
            (void)config::saveConfigFile(c, path);
        },
        [&](int round) {
            const auto loaded = config::loadConfigFile(path);
            EXPECT_TRUE(loaded.config.has_value()) << "round " << round << ": " << loaded.report();
        },
        20);
}

TEST(AtomicSave, KillingTheBundleWriterLeavesTheOldOrTheNewBundle) {
    const std::string dir = test::scratchDir() + "/bundle";
    ASSERT_TRUE(deploy::writeBundle(dir, {}, nominal(), "test").isOk());
    killWriterRepeatedly(
        [&](int k) {
            config::PipelineConfig c;
            c.regions.grids = 8 + k % 8;
            (void)deploy::writeBundle(dir, c, nominal(), "test");
        },
        [&](int round) {
            const auto b = deploy::readBundle(dir);  // the old one or the new one, complete, at every moment
            EXPECT_TRUE(b.isOk()) << "round " << round << ": " << b.error();
        },
        20);
}
