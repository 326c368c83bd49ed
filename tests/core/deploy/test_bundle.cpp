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
    EXPECT_FALSE(std::filesystem::exists(dir + ".old"));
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
