#pragma once
/// A sweep (`parallax-cli sweep plan|task|merge`): the tuner's evaluation cut into independent tasks that a cluster
/// runs in any order, on any node, any number of times.
///
/// A plan is a folder:
///   plan.yaml     what is judged and how (objective, --min-fps, the clips with absolute paths) and the task list:
///                 trial 0 is the base config, then a grid or quasi-random samples of the space, as values in text
///   space.yaml    the space with every range and list written out
///   base.yaml     the base config, every key
///   results/      one trial-NNNNNN.csv per finished task (written atomically; a finished task is skipped)
/// and merging writes trials.csv, best.yaml and report.md into it, as `tune` does. Nothing in a task depends on
/// another task or on when it runs: the same plan gives the same table on one desktop or a thousand nodes (only the
/// measured time and frame rate differ).
#include <optional>
#include <string>
#include <vector>

#include "pipeline/clip_score.hpp"
#include "tune/tuner.hpp"

namespace parallax::tune {

enum class SweepDesign {
    Grid,     ///< every combination: each list and enum whole, each numeric range at `gridPoints` values
    Samples,  ///< `samples` quasi-random points (the tuner's exploration sequence for the seed)
};
const char* sweepDesignName(SweepDesign d);

struct SweepRequest {
    SearchSpace space;
    std::vector<pipeline::ClipEntry> clips;
    config::PipelineConfig base;
    Objective objective = Objective::Obstacles;
    SweepDesign design = SweepDesign::Grid;
    int gridPoints = 5;  ///< values per numeric range (fewer where the registry's step allows fewer)
    int samples = 0;
    std::uint32_t seed = 1;
    double minFps = 0;
};

/// More tasks than this is refused (a grid grows as a product; ask for --samples instead).
inline constexpr int kMaxSweepTasks = 100000;

struct SweepPlan {
    std::string dir;
    std::string id;  ///< fingerprint of the plan's three files: a result carries it, so no other plan's result is taken
    SweepDesign design = SweepDesign::Grid;
    std::uint32_t seed = 1;
    Objective objective = Objective::Obstacles;
    double minFps = 0;
    SearchSpace space;
    config::PipelineConfig base;
    std::vector<pipeline::ClipEntry> clips;
    std::vector<std::vector<std::string>> tasks;  ///< each task's values, one per dimension, as text
    /// The settings a tune with this plan's objective, space and base would have (for evaluateTrial and the report).
    TuneSettings settings(const std::string& outDir) const;
};

/// Writes the plan folder (assembled beside it and renamed into place: whole or absent). An existing folder is accepted
/// only when it already holds the very same plan (planning is repeatable) or is empty; another plan or anything else
/// there is refused untouched.
Result<SweepPlan> makeSweepPlan(const SweepRequest& request, const std::string& dir);
Result<SweepPlan> loadSweepPlan(const std::string& dir);

enum class TaskOutcome { Evaluated, AlreadyDone };
struct TaskReport {
    TaskOutcome outcome = TaskOutcome::Evaluated;
    Trial trial;
};

/// Evaluates task `index` (0 <= index < tasks.size()) and writes its result atomically; a task whose result is
/// already there is not evaluated again. A configuration that fails is a finished task (status "failed: why").
Result<TaskReport> runSweepTask(const SweepPlan& plan, int index, const Evaluate& evaluate);

/// The finished trial of a task, if its result file is there and belongs to this plan.
std::optional<Trial> readSweepResult(const SweepPlan& plan, int index);

/// Tasks without a result, in order; "4, 17, 99" (the first ten, then "...").
std::vector<int> unfinishedTasks(const SweepPlan& plan);
std::string taskList(const std::vector<int>& tasks);
/// An error naming the plan's task range when `index` is not one of its tasks.
Status taskExists(const SweepPlan& plan, long long index);

struct MergeReport {
    TuneResult result;
    std::vector<int> missing;  ///< tasks without a result (only with `partial`)
};

/// Collects every result into trials.csv, best.yaml and report.md in `outDir` (the plan folder when empty). Missing
/// results are an error naming them, unless `partial` (the base, task 0, must be there in any case). A trials.csv
/// of another tune or sweep in `outDir` is refused, untouched.
Result<MergeReport> mergeSweep(const SweepPlan& plan, const std::string& outDir, bool partial);

}  // namespace parallax::tune
