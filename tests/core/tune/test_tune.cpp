// The tuner: search spaces read against the registry, values on the registry's grid, and the search itself on a
// synthetic objective (fast, exact): deterministic for a seed, resumable, refusing another tune's folder, rejecting
// slow configurations, and better than the base on a bowl-shaped objective.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "support/test_support.hpp"
#include "tune/tuner.hpp"

using namespace parallax;

namespace {

std::string writeFile(const std::string& name, const std::string& text) {
    const std::string path = test::scratchDir() + "/tune_" + name;
    std::filesystem::create_directories(test::scratchDir());
    std::ofstream(path) << text;
    return path;
}

tune::SearchSpace space(const std::string& yaml) {
    auto s = tune::loadSearchSpace(writeFile("space.yaml", yaml));
    EXPECT_TRUE(s) << (s ? "" : s.error());
    return s ? *s : tune::SearchSpace{};
}

/// A bowl: best at guided.epsilon = 0.01, census.window = 7, stereo.algorithm = sgm; frames/s falls with the window.
Result<pipeline::ClipScore> bowl(const config::PipelineConfig& c, int* calls = nullptr) {
    if (calls) ++*calls;
    pipeline::ClipScore s;
    s.hasTruth = true;
    const double e = std::log10(c.guided.epsilon) + 2.0;
    s.sectorMissedShare = 0.001 * (e * e + (c.census.window - 7) * (c.census.window - 7)) + (c.stereo.algorithm == stereo::Algorithm::Sgm ? 0 : 0.002);
    s.recall = 1.0;
    s.framesPerSecond = 200.0 / c.census.window;
    return s;
}

}  // namespace

TEST(SearchSpace, KeysComeFromTheRegistry) {
    const auto s = space("keys:\n  census.window: {min: 5, max: 11}\n  guided.epsilon: {}\n  stereo.algorithm: [census, sad]\n  guided.enabled: {}\n");
    ASSERT_EQ(s.dimensions.size(), 4u);
    const auto& window = s.dimensions[0];
    for (double u = 0; u <= 1.0; u += 0.05) {  // odd values inside the narrowed range only
        const long long w = std::get<long long>(window.valueAt(u));
        EXPECT_TRUE(w >= 5 && w <= 11 && w % 2 == 1) << w;
    }
    EXPECT_EQ(std::get<long long>(window.valueAt(0)), 5);
    EXPECT_EQ(std::get<long long>(window.valueAt(1)), 11);
    EXPECT_TRUE(s.dimensions[1].logScale);  // guided.epsilon spans decades
    EXPECT_NEAR(std::get<double>(s.dimensions[1].valueAt(s.dimensions[1].unitOf(0.01))), 0.01, 2e-5);  // on the registry's step
    EXPECT_EQ(s.dimensions[2].choices.size(), 2u);
    EXPECT_EQ(std::get<std::string>(s.dimensions[2].valueAt(0.99)), "sad");
    EXPECT_EQ(s.dimensions[3].choices.size(), 2u);  // a bool: both values
}

TEST(SearchSpace, MistakesAreRefusedByKey) {
    auto refuse = [](const std::string& yaml, const std::string& expected) {
        auto s = tune::loadSearchSpace(writeFile("bad.yaml", yaml));
        ASSERT_FALSE(s) << yaml;
        EXPECT_NE(s.error().find(expected), std::string::npos) << s.error();
    };
    refuse("keys:\n  census.windw: {}\n", "census.windw: no such parameter (did you mean census.window?)");
    refuse("keys:\n  census.window: {min: 11, max: 5}\n", "min must be below max");
    refuse("keys:\n  census.window: {min: 1, max: 99}\n", "leaves the registry's range");
    refuse("keys:\n  stereo.algorithm: [census, nosuch]\n", "stereo.algorithm");
    refuse("keys:\n  census.window: {low: 3}\n", "unknown field `low`");
    refuse("nothing: 1\n", "expected a non-empty map `keys:`");
}

TEST(Tuner, DeterministicForASeedAndBetterThanTheBase) {
    tune::TuneSettings s;
    s.space = space("keys:\n  guided.epsilon: {}\n  census.window: {}\n  stereo.algorithm: [census, sgm]\n");
    s.budget = 30;
    s.base.guided.epsilon = 0.5;
    s.base.census.window = 13;
    auto run = [&](std::uint32_t seed, const std::string& dir) {
        s.seed = seed;
        s.outDir = test::scratchDir() + "/" + dir;
        std::filesystem::remove_all(s.outDir);
        auto r = tune::runTune(s, [](const config::PipelineConfig& c) { return bowl(c); });
        EXPECT_TRUE(r) << (r ? "" : r.error());
        return *r;
    };
    const auto a = run(7, "tune_a"), b = run(7, "tune_b"), c = run(8, "tune_c");
    ASSERT_EQ(a.trials.size(), 31u);
    for (std::size_t i = 0; i < a.trials.size(); ++i) EXPECT_EQ(a.trials[i].values, b.trials[i].values) << "trial " << i;
    EXPECT_NE(a.trials[1].values, c.trials[1].values);  // another seed, another sequence
    const double base = a.trials[0].objective, best = a.trials[static_cast<std::size_t>(a.best)].objective;
    EXPECT_LT(best, 0.25 * base) << "base " << base << " best " << best;
    ASSERT_TRUE(tune::writeTuneReport(s, a));
    for (const char* f : {"best.yaml", "report.md", "score_by_trial.png", "effect_guided_epsilon.png", "trials.csv"})
        EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(s.outDir) / f)) << f;
}

TEST(Tuner, ARerunResumesAndAnotherTunesFolderIsRefused) {
    tune::TuneSettings s;
    s.space = space("keys:\n  guided.epsilon: {}\n  census.window: {}\n");
    s.outDir = test::scratchDir() + "/tune_resume";
    std::filesystem::remove_all(s.outDir);
    s.budget = 6;
    int calls = 0;
    auto counted = [&](const config::PipelineConfig& c) { return bowl(c, &calls); };
    auto first = tune::runTune(s, counted);
    ASSERT_TRUE(first);
    EXPECT_EQ(calls, 7);
    calls = 0;  // the same command again: nothing is evaluated twice
    auto again = tune::runTune(s, counted);
    ASSERT_TRUE(again);
    EXPECT_EQ(again->reused, 7);
    EXPECT_EQ(calls, 0);
    s.budget = 10;  // a larger budget keeps the base and the exploration done (60 % of 6: 4 trials), refines anew
    calls = 0;
    auto second = tune::runTune(s, counted);
    ASSERT_TRUE(second);
    EXPECT_EQ(second->reused, 5);
    EXPECT_EQ(calls, 6);
    for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(second->trials[i].values, first->trials[i].values);
    // a run cut short (the evaluator fails from the fifth call) keeps what it did; the rerun goes on from there
    std::filesystem::remove_all(s.outDir);
    calls = 0;
    auto failing = [&](const config::PipelineConfig& c) -> Result<pipeline::ClipScore> {
        if (calls >= 4) throw std::runtime_error("power cut");
        return bowl(c, &calls);
    };
    EXPECT_THROW((void)tune::runTune(s, failing), std::runtime_error);
    calls = 0;
    auto resumed = tune::runTune(s, counted);
    ASSERT_TRUE(resumed);
    EXPECT_EQ(resumed->reused, 4);
    EXPECT_EQ(calls, 7);
    // another seed in the same folder: refused, the folder untouched
    const auto before = std::filesystem::file_size(std::filesystem::path(s.outDir) / "trials.csv");
    s.seed = 99;
    auto other = tune::runTune(s, counted);
    ASSERT_FALSE(other);
    EXPECT_NE(other.error().find("another space, objective, seed"), std::string::npos) << other.error();
    EXPECT_EQ(std::filesystem::file_size(std::filesystem::path(s.outDir) / "trials.csv"), before);
}

TEST(Tuner, SlowConfigurationsAreRejected) {
    tune::TuneSettings s;
    s.space = space("keys:\n  census.window: {}\n");
    s.outDir = test::scratchDir() + "/tune_slow";
    std::filesystem::remove_all(s.outDir);
    s.budget = 12;
    s.minFps = 25;  // windows above 8 are too slow in the bowl
    auto r = tune::runTune(s, [](const config::PipelineConfig& c) { return bowl(c); });
    ASSERT_TRUE(r);
    int slow = 0;
    for (const auto& t : r->trials) {
        if (t.status == "slow") {
            ++slow;
            EXPECT_TRUE(std::isinf(t.objective));
        }
    }
    EXPECT_GT(slow, 0);
    EXPECT_LE(std::stoi(r->trials[static_cast<std::size_t>(r->best)].values[0]), 7);
}
