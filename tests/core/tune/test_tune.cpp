// The tuner: search spaces read against the registry, values on the registry's grid, and the search itself on a
// synthetic objective (fast, exact): deterministic for a seed, resumable, refusing another tune's folder, rejecting
// slow configurations, and better than the base on a bowl-shaped objective.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/test_support.hpp"
#include "config/config_io.hpp"
#include "tune/sweep.hpp"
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

TEST(SearchSpace, ASpaceOverTheSharedLeftRightCheckTunesSgmsToo) {
    // Spaces and sweeps written before sgm had its own sgm.lr_check varied refine.lr_check for sgm as well.
    auto old = tune::searchSpaceOfKeys({"refine.lr_check"});
    ASSERT_TRUE(old.isOk()) << old.error();
    config::PipelineConfig base;
    base.stereo.algorithm = stereo::Algorithm::Sgm;
    auto c = old->apply(base, {param::Value(-1LL)});
    ASSERT_TRUE(c.isOk()) << c.error();
    EXPECT_EQ(c->refine.lrCheck, -1);
    EXPECT_EQ(c->sgm.lrCheck, -1);
    auto both = tune::searchSpaceOfKeys({"refine.lr_check", "sgm.lr_check"});
    ASSERT_TRUE(both.isOk()) << both.error();
    c = both->apply(base, {param::Value(-1LL), param::Value(3LL)});
    ASSERT_TRUE(c.isOk()) << c.error();
    EXPECT_EQ(c->sgm.lrCheck, 3);
}

TEST(SearchSpace, MistakesAreRefusedByKey) {
    auto refuse = [](const std::string& yaml, const std::string& expected) {
        auto s = tune::loadSearchSpace(writeFile("bad.yaml", yaml));
        ASSERT_FALSE(s) << yaml;
        EXPECT_NE(s.error().find(expected), std::string::npos) << s.error();
    };
    refuse("keys:\n  census.windw: {}\n", "bad.yaml:2:3: census.windw: no such parameter (did you mean census.window?)");
    refuse("keys:\n  census.window: {min: 11, max: 5}\n", "min must be below max");
    refuse("keys:\n  census.window: {min: 1, max: 99}\n", "leaves the registry's range");
    refuse("keys:\n  stereo.algorithm: [census, nosuch]\n", "stereo.algorithm");
    refuse("keys:\n  census.window: {low: 3}\n", "unknown field `low`");
    refuse("nothing: 1\n", "expected a non-empty map `keys:`");
    refuse("keys:\n  census.window: {}\n  census.window: {}\n", "bad.yaml:3:3: key 'census.window' appears twice");
    refuse("keys:\n  ? [census.window]\n  : {}\n", "bad.yaml:2:5: a key must be a parameter name");  // it aborted the process
    refuse("keys:\n  census.window: [5, [7]]\n", "census.window: a value must be a number or a name");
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

TEST(Tuner, AStopEndsTheSearchAndTheSameCallResumes) {
    tune::TuneSettings s;
    s.space = space("keys:\n  guided.epsilon: {}\n  census.window: {}\n");
    s.outDir = test::scratchDir() + "/tune_stop";
    s.budget = 8;
    int calls = 0, reported = 0;
    auto counted = [&](const config::PipelineConfig& c) { return bowl(c, &calls); };
    auto stopped = tune::runTune(
        s, counted, [&](const tune::Trial& t, int done, int total) {
            EXPECT_EQ(t.index, done - 1);
            EXPECT_EQ(total, 9);
            ++reported;
        },
        [&] { return calls >= 3; });
    ASSERT_TRUE(stopped);
    EXPECT_TRUE(stopped->stopped);
    EXPECT_EQ(stopped->trials.size(), 3u);
    EXPECT_EQ(reported, 3);
    calls = 0;
    auto resumed = tune::runTune(s, counted);
    ASSERT_TRUE(resumed);
    EXPECT_FALSE(resumed->stopped);
    EXPECT_EQ(resumed->reused, 3);
    EXPECT_EQ(calls, 6);
    // a trial cut short by the stop (its evaluation fails once the stop is asked) is not recorded as a failure
    s.outDir = test::scratchDir() + "/tune_cut";
    bool stop = false;
    calls = 0;
    auto cut = tune::runTune(
        s,
        [&](const config::PipelineConfig& c) -> Result<pipeline::ClipScore> {
            if (calls == 2) {
                stop = true;  // asked while the third trial runs
                return Status::error(pipeline::kScoreCancelled);
            }
            return bowl(c, &calls);
        },
        {}, [&] { return stop; });
    ASSERT_TRUE(cut);
    EXPECT_TRUE(cut->stopped);
    EXPECT_EQ(cut->trials.size(), 2u);
    for (const auto& t : cut->trials) EXPECT_EQ(t.status, tune::TrialStatus::Ok);
}

TEST(Tuner, TheUnsupervisedObjectiveCountsOnlyTheDensityBothViewsAgreeOn) {
    pipeline::ClipScore m;
    m.density = 0.9;
    m.sectorFlipShare = 0;
    m.sectorChangeM = 0;
    EXPECT_DOUBLE_EQ(tune::objectiveValue(tune::Objective::Unsupervised, m), 1.0 - 0.9);  // no consistency measured
    m.leftRightConsistency = 0.5;
    EXPECT_DOUBLE_EQ(tune::objectiveValue(tune::Objective::Unsupervised, m), 1.0 - 0.45);
    // the Karlsruhe case: census without its check (denser, less consistent) no longer beats it with the check
    pipeline::ClipScore checked = m, unchecked = m;
    checked.density = 0.728, checked.leftRightConsistency = 0.989;
    unchecked.density = 0.939, unchecked.leftRightConsistency = 0.773;
    const double withCheck = tune::objectiveValue(tune::Objective::Unsupervised, checked);
    const double without = tune::objectiveValue(tune::Objective::Unsupervised, unchecked);
    EXPECT_LT(std::abs(withCheck - without), 0.02);  // raw density would have preferred "without" by 0.21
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
        if (t.status == tune::TrialStatus::Slow) {
            ++slow;
            EXPECT_TRUE(std::isinf(t.objective));
        }
    }
    EXPECT_GT(slow, 0);
    EXPECT_LE(std::stoi(r->trials[static_cast<std::size_t>(r->best)].values[0]), 7);
}

// Sweeps: the same evaluation cut into tasks that run in any order, any number of times, and merge into tune's table.
namespace {

tune::SweepRequest sweepRequest(const std::string& yaml) {
    tune::SweepRequest r;
    r.space = space(yaml);
    r.clips = {pipeline::ClipEntry{"sample:/nowhere/clip", 1.0, ""}};  // never opened: the bowl scores
    r.base.guided.epsilon = 0.5;
    r.base.census.window = 9;
    return r;
}

/// A new folder in this test's scratch folder (test::scratchDir() empties that folder on every call: once per test).
std::string freshDir(const std::string& name) {
    static std::string test, root;
    const std::string current = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    if (current != test) {
        test = current;
        root = test::scratchDir();
    }
    const std::string dir = root + "/" + name;
    std::filesystem::remove_all(dir);
    return dir;
}

std::string readAll(const std::string& path) {
    std::ifstream in(path);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

/// trials.csv without the columns a machine measures (frames/s, seconds): what must agree between runs.
std::string withoutTimes(const std::string& csv) {
    std::istringstream in(csv);
    std::string line, out;
    while (std::getline(in, line)) {
        for (int cut = 0; cut < 2; ++cut) line = line.substr(0, line.rfind(','));
        out += line + "\n";
    }
    return out;
}

}  // namespace

TEST(Sweep, AGridEnumeratesTheRegistrysValues) {
    auto r = sweepRequest("keys:\n  census.window: {min: 5, max: 11}\n  stereo.algorithm: [census, sad, sgm]\n  guided.epsilon: {min: 0.001, max: 1}\n");
    r.gridPoints = 3;
    auto plan = tune::makeSweepPlan(r, freshDir("sweep_grid"));
    ASSERT_TRUE(plan) << plan.error();
    // 4 odd windows are more than 3 points: 5, 9, 11 evenly; x 3 algorithms x 3 epsilons (log-spaced), plus the base
    ASSERT_EQ(plan->tasks.size(), 1u + 3 * 3 * 3);
    EXPECT_EQ(plan->tasks[0], (std::vector<std::string>{"9", "census", "0.5"}));  // task 0: the base config
    EXPECT_EQ(plan->tasks[1][0], "5");
    EXPECT_EQ(plan->tasks.back()[0], "11");
    EXPECT_EQ(plan->tasks[1][2], "0.001");
    EXPECT_EQ(plan->tasks[3][2], "1.0");  // the last key varies fastest
    r.gridPoints = 5;  // now every odd window: 5 7 9 11
    auto all = tune::makeSweepPlan(r, freshDir("sweep_grid5"));
    ASSERT_TRUE(all);
    EXPECT_EQ(all->tasks.size(), 1u + 4 * 3 * 5);
    // samples: the tuner's exploration sequence for the seed
    r.design = tune::SweepDesign::Samples;
    r.samples = 6;
    r.seed = 3;
    auto samples = tune::makeSweepPlan(r, freshDir("sweep_samples"));
    ASSERT_TRUE(samples);
    ASSERT_EQ(samples->tasks.size(), 7u);
    const auto third = tune::quasiRandomValues(r.space, 3, 3);
    for (std::size_t i = 0; i < third.size(); ++i) EXPECT_EQ(samples->tasks[3][i], param::toText(third[i]));
    // a grid too large is refused with what to do instead
    r.design = tune::SweepDesign::Grid;
    r.gridPoints = 1000;
    r.space = space("keys:\n  guided.epsilon: {}\n  guided.radius: {}\n  census.window: {}\n  stereo.num_disparities: {}\n");
    const std::string hugeDir = freshDir("sweep_huge");
    auto huge = tune::makeSweepPlan(r, hugeDir);
    ASSERT_FALSE(huge);
    EXPECT_NE(huge.error().find("use --samples N"), std::string::npos) << huge.error();
    EXPECT_FALSE(std::filesystem::exists(hugeDir));  // nothing written
}

TEST(Sweep, PlanningAgainIsAllowedOnlyForTheSamePlan) {
    auto r = sweepRequest("keys:\n  census.window: {min: 5, max: 9}\n");
    const std::string dir = freshDir("sweep_again");
    auto first = tune::makeSweepPlan(r, dir);
    ASSERT_TRUE(first);
    auto same = tune::makeSweepPlan(r, dir);
    ASSERT_TRUE(same) << same.error();
    EXPECT_EQ(same->id, first->id);
    r.base.guided.epsilon = 0.25;  // another base: another plan
    const std::string before = readAll(dir + "/plan.yaml");
    auto other = tune::makeSweepPlan(r, dir);
    ASSERT_FALSE(other);
    EXPECT_NE(other.error().find("holds another sweep plan"), std::string::npos) << other.error();
    EXPECT_EQ(readAll(dir + "/plan.yaml"), before);
    // a user's folder is not made a plan
    const std::string users = freshDir("sweep_users");
    std::filesystem::create_directories(users);
    std::ofstream(users + "/notes.txt") << "mine";
    auto refused = tune::makeSweepPlan(r, users);
    ASSERT_FALSE(refused);
    EXPECT_NE(refused.error().find("is not a sweep plan"), std::string::npos) << refused.error();
    EXPECT_EQ(readAll(users + "/notes.txt"), "mine");
    EXPECT_FALSE(std::filesystem::exists(users + "/plan.yaml"));
}

TEST(Sweep, TasksInAnyOrderMergeIntoOneTableAndRunOnce) {
    auto r = sweepRequest("keys:\n  guided.epsilon: {}\n  census.window: {min: 5, max: 11}\n  stereo.algorithm: [census, sgm]\n");
    r.gridPoints = 4;  // every odd window 5..11
    const std::string forward = freshDir("sweep_forward"), backward = freshDir("sweep_backward");
    auto a = tune::makeSweepPlan(r, forward);
    auto b = tune::makeSweepPlan(r, backward);
    ASSERT_TRUE(a && b);
    EXPECT_EQ(a->id, b->id);  // the plan's id is its content, not its folder
    int calls = 0;
    auto counted = [&](const config::PipelineConfig& c) { return bowl(c, &calls); };
    const int n = static_cast<int>(a->tasks.size());
    for (int i = 0; i < n; ++i) ASSERT_TRUE(tune::runSweepTask(*a, i, counted));
    EXPECT_EQ(calls, n);
    // the other folder: backwards, half of them twice (a requeued array task): each evaluated once
    calls = 0;
    for (int i = n - 1; i >= 0; --i) {
        auto t = tune::runSweepTask(*b, i, counted);
        ASSERT_TRUE(t);
        EXPECT_EQ(t->outcome, tune::TaskOutcome::Evaluated);
        if (i % 2 == 0) {
            auto again = tune::runSweepTask(*b, i, counted);
            ASSERT_TRUE(again);
            EXPECT_EQ(again->outcome, tune::TaskOutcome::AlreadyDone);
            EXPECT_EQ(again->trial.objective, t->trial.objective);
        }
    }
    EXPECT_EQ(calls, n);
    auto ma = tune::mergeSweep(*a, "", false);
    auto mb = tune::mergeSweep(*b, "", false);
    ASSERT_TRUE(ma && mb) << (ma ? "" : ma.error());
    EXPECT_EQ(withoutTimes(readAll(forward + "/trials.csv")), withoutTimes(readAll(backward + "/trials.csv")));
    // the best is the bowl's bottom on this grid (epsilon 0.01 lies between the grid's values: the nearest wins)
    const auto& best = ma->result.trials[static_cast<std::size_t>(ma->result.best)];
    EXPECT_EQ(best.values[1], "7");
    EXPECT_EQ(best.values[2], "sgm");
    EXPECT_LT(best.objective, ma->result.trials.front().objective);
    for (const char* f : {"best.yaml", "report.md", "score_by_trial.png", "effect_census_window.png"})
        EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(forward) / f)) << f;
    auto bestConfig = config::loadConfigFile(forward + "/best.yaml");
    ASSERT_TRUE(bestConfig.config) << bestConfig.report();
    EXPECT_EQ(bestConfig.config->census.window, 7);
    EXPECT_NE(readAll(forward + "/report.md").find("# Sweep: objective `obstacles`, grid of"), std::string::npos);
}

TEST(Sweep, MergeNamesMissingTasksAndIgnoresOtherPlansResults) {
    auto r = sweepRequest("keys:\n  census.window: {min: 5, max: 11}\n");
    const std::string dir = freshDir("sweep_missing");
    auto plan = tune::makeSweepPlan(r, dir);
    ASSERT_TRUE(plan);
    ASSERT_EQ(plan->tasks.size(), 5u);
    auto bowlFn = [](const config::PipelineConfig& c) { return bowl(c); };
    for (int i : {1, 3}) ASSERT_TRUE(tune::runSweepTask(*plan, i, bowlFn));
    auto noBase = tune::mergeSweep(*plan, "", true);
    ASSERT_FALSE(noBase);
    EXPECT_NE(noBase.error().find("task 0 has no result yet"), std::string::npos) << noBase.error();
    ASSERT_TRUE(tune::runSweepTask(*plan, 0, bowlFn));
    auto strict = tune::mergeSweep(*plan, "", false);
    ASSERT_FALSE(strict);
    EXPECT_NE(strict.error().find("2 of 5 tasks have no result yet: 2, 4"), std::string::npos) << strict.error();
    EXPECT_FALSE(std::filesystem::exists(dir + "/trials.csv"));
    auto partial = tune::mergeSweep(*plan, "", true);
    ASSERT_TRUE(partial) << partial.error();
    EXPECT_EQ(partial->result.trials.size(), 3u);
    EXPECT_EQ(partial->missing, (std::vector<int>{2, 4}));
    // a task index outside the plan is refused by name
    auto outside = tune::runSweepTask(*plan, 5, bowlFn);
    ASSERT_FALSE(outside);
    EXPECT_NE(outside.error().find("task 5 does not exist (the plan has tasks 0..4)"), std::string::npos) << outside.error();
    // a result written for another plan (copied in by hand) is not taken: the task runs again
    const std::string otherDir = freshDir("sweep_other");
    r.base.guided.epsilon = 0.25;
    auto other = tune::makeSweepPlan(r, otherDir);
    ASSERT_TRUE(other);
    ASSERT_TRUE(tune::runSweepTask(*other, 2, bowlFn));
    std::filesystem::copy_file(otherDir + "/results/trial-000002.csv", dir + "/results/trial-000002.csv");
    EXPECT_FALSE(tune::readSweepResult(*plan, 2));
    int calls = 0;
    auto t = tune::runSweepTask(*plan, 2, [&](const config::PipelineConfig& c) { return bowl(c, &calls); });
    ASSERT_TRUE(t);
    EXPECT_EQ(t->outcome, tune::TaskOutcome::Evaluated);
    EXPECT_EQ(calls, 1);
    // a failing configuration is a finished task, not an error
    auto failed = tune::runSweepTask(*plan, 4, [](const config::PipelineConfig&) -> Result<pipeline::ClipScore> { return Status::error("clip gone"); });
    ASSERT_TRUE(failed);
    EXPECT_EQ(failed->trial.status, tune::TrialStatus::Failed);
    EXPECT_EQ(failed->trial.statusText(), "failed: clip gone");
    ASSERT_TRUE(tune::mergeSweep(*plan, "", false));
    // merging into a folder that holds another run's table is refused, that table untouched
    const std::string tuneDir = freshDir("a_tune");
    std::filesystem::create_directories(tuneDir);
    std::ofstream(tuneDir + "/trials.csv") << "# parallax tune: objective=obstacles\n";
    auto over = tune::mergeSweep(*plan, tuneDir, false);
    ASSERT_FALSE(over);
    EXPECT_NE(over.error().find("holds another tune or sweep"), std::string::npos) << over.error();
    EXPECT_EQ(readAll(tuneDir + "/trials.csv"), "# parallax tune: objective=obstacles\n");
    EXPECT_TRUE(tune::mergeSweep(*plan, "", false));  // its own folder again: the same table, rewritten
}
