#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "base/atomic_file.hpp"
#include "deploy/bundle.hpp"
#include "support/test_support.hpp"

using namespace parallax;

namespace {
calib::StereoCalibration nominal() { return calib::rectifiedCalibration({320, 240}, 280, 0.12, 159.5, 119.5); }
}  // namespace

TEST(Bundle, WritesAndReadsBackExactly) {
    const std::string scratch = test::scratchDir(), dir = scratch + "/bundle_roundtrip";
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
    // Writing again replaces it whole (no temporary folder left behind).
    ASSERT_TRUE(deploy::writeBundle(dir, cfg, nominal(), "test").isOk());
    for (const auto& e : std::filesystem::directory_iterator(scratch))
        EXPECT_EQ(e.path().filename().string().find(".bundle_roundtrip."), std::string::npos) << e.path();
    const auto again = deploy::readBundle(dir);
    EXPECT_TRUE(again.isOk()) << again.error();
}

// The vehicle's own parts in view travel to the drone inside calibration.yaml, and `fly` configures its pipeline from
// the bundle's calibration as read here; a mask over most of a view is refused for the drone.
TEST(Bundle, CarriesTheSelfMaskAndRefusesABlindingOne) {
    const std::string scratch = test::scratchDir();
    calib::StereoCalibration c = nominal();
    c.selfMask.right = {{{0, 200}, {320, 180}, {320, 240}, {0, 240}}};
    c.selfMask.left = {{{300, 240}, {320, 220}, {320, 240}}};
    ASSERT_TRUE(deploy::writeBundle(scratch + "/masked", config::PipelineConfig{}, c, "test").isOk());
    auto b = deploy::readBundle(scratch + "/masked");
    ASSERT_TRUE(b.isOk()) << b.error();
    EXPECT_EQ(b->calibration.selfMask, c.selfMask);
    c.selfMask.left = {{{0, 0}, {320, 0}, {320, 200}, {0, 200}}};  // rows 0-200 with the outline: 84 % of the left view
    const Status blind = deploy::writeBundle(scratch + "/blind", config::PipelineConfig{}, c, "test");
    ASSERT_FALSE(blind.isOk());
    EXPECT_NE(blind.message().find("self_mask_left covers 84 % of the view"), std::string::npos) << blind.message();
    EXPECT_FALSE(std::filesystem::exists(scratch + "/blind"));
}

namespace {
std::string slurp(const std::string& path) {
    std::ifstream in(path);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
}  // namespace

// Issue 15, item 1: export --out deleted whatever was at the path, and a sibling PATH.tmp.
TEST(Bundle, NeverReplacesWhatIsNotABundle) {
    namespace fs = std::filesystem;
    const std::string root = test::scratchDir() + "/bundle_user_files";
    fs::create_directories(root + "/thesis");
    std::ofstream(root + "/thesis/chapter1.tex") << "my work\n";
    std::ofstream(root + "/notes.txt") << "a file\n";
    fs::create_directories(root + "/out.tmp");
    std::ofstream(root + "/out.tmp/keep.txt") << "mine\n";

    const auto folder = deploy::writeBundle(root + "/thesis", {}, nominal(), "test");
    ASSERT_FALSE(folder.isOk());
    EXPECT_NE(folder.message().find("not a Parallax bundle"), std::string::npos) << folder.message();
    EXPECT_EQ(slurp(root + "/thesis/chapter1.tex"), "my work\n");
    const auto file = deploy::writeBundle(root + "/notes.txt", {}, nominal(), "test");
    ASSERT_FALSE(file.isOk());
    EXPECT_NE(file.message().find("not a bundle folder"), std::string::npos) << file.message();
    EXPECT_EQ(slurp(root + "/notes.txt"), "a file\n");

    // A new bundle beside the user's out.tmp leaves it alone; a trailing slash is the same folder.
    ASSERT_TRUE(deploy::writeBundle(root + "/out/", {}, nominal(), "test").isOk());
    EXPECT_TRUE(deploy::readBundle(root + "/out").isOk());
    EXPECT_EQ(slurp(root + "/out.tmp/keep.txt"), "mine\n");
    ASSERT_TRUE(deploy::writeBundle(root + "/out/", {}, nominal(), "test").isOk());
    EXPECT_EQ(slurp(root + "/out.tmp/keep.txt"), "mine\n");

    // A bundle the user put a file into is not replaced either: that file would go with it.
    std::ofstream(root + "/out/flight-notes.md") << "field day\n";
    const auto extra = deploy::writeBundle(root + "/out", {}, nominal(), "test");
    ASSERT_FALSE(extra.isOk());
    EXPECT_NE(extra.message().find("flight-notes.md"), std::string::npos) << extra.message();
    EXPECT_EQ(slurp(root + "/out/flight-notes.md"), "field day\n");

    // Nothing half-written: a failed write leaves no new entry in the parent folder.
    std::size_t entries = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(root)) ++entries;
    EXPECT_EQ(entries, 4u);  // thesis, notes.txt, out.tmp, out
    const auto missingParent = deploy::writeBundle(root + "/no/such/parent", {}, nominal(), "test");
    ASSERT_FALSE(missingParent.isOk());
    EXPECT_FALSE(fs::exists(root + "/no"));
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

TEST(AtomicSave, TheDestinationIsCheckedBeforeTheWork) {
    // What writeFileAtomically would refuse, said before an eval or a bench that ends in writing it.
    const std::string dir = test::scratchDir() + "/destination";
    std::filesystem::create_directories(dir);
    EXPECT_TRUE(checkWritableDestination(dir + "/new.json").isOk());
    std::ofstream(dir + "/old.json") << "{}";
    EXPECT_TRUE(checkWritableDestination(dir + "/old.json").isOk());
    EXPECT_TRUE(checkWritableDestination("/dev/null").isOk());  // written in place, as the writer does
    EXPECT_NE(checkWritableDestination(dir).message().find("is a folder"), std::string::npos);
    EXPECT_NE(checkWritableDestination(dir + "/nodir/x.json").message().find("the folder " + dir + "/nodir does not exist"),
              std::string::npos);
    if (::geteuid() != 0) {  // root writes anywhere
        std::filesystem::create_directories(dir + "/readonly");
        std::filesystem::permissions(dir + "/readonly", std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
        EXPECT_NE(checkWritableDestination(dir + "/readonly/x.json").message().find("cannot write into the folder"),
                  std::string::npos);
        std::filesystem::permissions(dir + "/readonly", std::filesystem::perms::owner_all);
    }
    // And the writer agrees: what the check passes is written.
    EXPECT_TRUE(writeFileAtomically(dir + "/new.json", "{}\n").isOk());
}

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
