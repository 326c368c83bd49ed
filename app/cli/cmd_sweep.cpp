// parallax-cli sweep plan|task|merge: the tuner's evaluation as independent tasks for a cluster (tune/sweep.hpp,
// packaging/slurm/, docs/tuning.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "commands.hpp"
#include "search_common.hpp"
#include "tune/sweep.hpp"

namespace parallax::cli {
namespace {

struct PlanOptions {
    std::string clips, space, objective = "obstacles", out, config;
    std::vector<std::string> sets;
    bool grid = false;
    int samples = 0, gridPoints = 5;
    std::uint32_t seed = 1;
    double minFps = 0;
};

struct TaskOptions {
    std::string plan;
    int index = -1;
    int perIndex = 1;
};

struct StatusOptions {
    std::string plan;
    bool count = false;
};

struct MergeOptions {
    std::string plan, out;
    bool partial = false;
};

std::string describe(const tune::SweepPlan& plan, const tune::Trial& t) {
    std::string text;
    for (std::size_t i = 0; i < t.values.size(); ++i) text += (i ? " " : "") + plan.space.dimensions[i].key() + "=" + t.values[i];
    return text;
}

int planCommand(const PlanOptions& o) {
    if (o.grid == (o.samples > 0)) return failUsage("sweep plan: give exactly one of --grid and --samples N");
    tune::SweepRequest request;
    if (int rc = loadSettings(o.config, o.sets, request.base); rc != kExitOk) return rc;
    auto objective = tune::parseObjective(o.objective);
    if (!objective) return failUsage("--objective: " + objective.error());
    auto inputs = loadSearchInputs(o.space, o.clips);
    if (!inputs) return fail(inputs.error());
    request.space = std::move(inputs->space);
    request.clips = std::move(inputs->clips);
    request.objective = *objective;
    request.design = o.grid ? tune::SweepDesign::Grid : tune::SweepDesign::Samples;
    request.samples = o.samples;
    request.gridPoints = o.gridPoints;
    request.seed = o.seed;
    request.minFps = o.minFps;
    auto plan = tune::makeSweepPlan(request, o.out);
    if (!plan) return fail(plan.error());
    const int count = static_cast<int>(plan->tasks.size());
    std::printf("sweep plan %s: %d tasks (task 0 the base config, then a %s of %zu keys), objective %s, %zu clips\n", plan->id.c_str(), count,
                tune::sweepDesignName(plan->design), plan->space.dimensions.size(), tune::objectiveName(plan->objective), plan->clips.size());
    std::printf("run: parallax-cli sweep task %s --index I   (I = 0..%d, any order, any node)\n", o.out.c_str(), count - 1);
    std::printf("or:  packaging/slurm/submit.sh %s   then: parallax-cli sweep merge %s\n", o.out.c_str(), o.out.c_str());
    return kExitOk;
}

int taskCommand(const TaskOptions& o) {
    int index = o.index;
    if (index < 0) {
        const char* array = std::getenv("SLURM_ARRAY_TASK_ID");
        if (!array || !*array) return failUsage("sweep task: give --index I (or run it as a Slurm array task: SLURM_ARRAY_TASK_ID)");
        char* end = nullptr;
        const long v = std::strtol(array, &end, 10);
        if (*end != '\0' || v < 0 || v > 1000000000L) return failUsage(std::string("sweep task: SLURM_ARRAY_TASK_ID='") + array + "' is not an index");
        index = static_cast<int>(v);
    }
    auto plan = tune::loadSweepPlan(o.plan);
    if (!plan) return fail(plan.error());
    const int count = static_cast<int>(plan->tasks.size());
    // With --tasks-per-index K, index I runs tasks I*K .. I*K+K-1 (arrays are capped near 1000 indices).
    const long long first = static_cast<long long>(index) * o.perIndex;
    if (first >= count) {
        if (o.perIndex == 1) return fail(tune::taskExists(*plan, first).message());
        std::printf("sweep task: index %d starts past the plan's %d tasks: nothing to do\n", index, count);
        return kExitOk;
    }
    const tune::Evaluate evaluate = tune::clipsEvaluator(plan->clips, plan->base, plan->objective);
    for (long long i = first; i < std::min<long long>(count, first + o.perIndex); ++i) {
        auto report = tune::runSweepTask(*plan, static_cast<int>(i), evaluate);
        if (!report) return fail(report.error());
        const tune::Trial& t = report->trial;
        if (report->outcome == tune::TaskOutcome::AlreadyDone)
            std::printf("sweep task %lld of %d: already done (objective %.6g)\n", i, count, t.objective);
        else
            std::printf("sweep task %lld of %d: objective %.6g, %s, %.1f s (%s)\n", i, count, t.objective, t.statusText().c_str(), t.seconds,
                        describe(*plan, t).c_str());
    }
    return kExitOk;
}

int statusCommand(const StatusOptions& o) {
    auto plan = tune::loadSweepPlan(o.plan);
    if (!plan) return fail(plan.error());
    const int count = static_cast<int>(plan->tasks.size());
    if (o.count) {
        std::printf("%d\n", count);
        return kExitOk;
    }
    const std::vector<int> missing = tune::unfinishedTasks(*plan);
    std::printf("sweep plan %s: %d tasks, %d done, %zu to run%s\n", plan->id.c_str(), count, count - static_cast<int>(missing.size()),
                missing.size(), missing.empty() ? "" : (" (" + tune::taskList(missing) + ")").c_str());
    return kExitOk;
}

int mergeCommand(const MergeOptions& o) {
    auto plan = tune::loadSweepPlan(o.plan);
    if (!plan) return fail(plan.error());
    auto merged = tune::mergeSweep(*plan, o.out, o.partial);
    if (!merged) return fail(merged.error());
    std::printf("sweep merge: %zu of %zu tasks, ", merged->result.trials.size(), plan->tasks.size());
    printSearchSummary(plan->space, plan->objective, merged->result);
    std::printf("wrote %s/best.yaml, trials.csv, report.md\n", (o.out.empty() ? o.plan : o.out).c_str());
    return kExitOk;
}

}  // namespace

Handler addSweepCommand(CLI::App& app) {
    CLI::App* sweep = app.add_subcommand("sweep", "The tuner's evaluation as independent tasks for a cluster: plan, task, status, merge (docs/tuning.md)");
    sweep->require_subcommand(1);

    auto p = std::make_shared<PlanOptions>();
    CLI::App* plan = sweep->add_subcommand("plan", "Write a plan folder: the clips, space, base config and one task per configuration");
    plan->add_option("--clips", p->clips, "Clips manifest (as for score)")->required();
    plan->add_option("--space", p->space, "Search space YAML (as for tune)")->required();
    plan->add_flag("--grid", p->grid, "Every combination of the space (lists and enums whole, ranges at --grid-points values)");
    plan->add_option("--samples", p->samples, "N quasi-random configurations instead of a grid")->check(CLI::Range(1, tune::kMaxSweepTasks - 1));
    plan->add_option("--grid-points", p->gridPoints, "Values per numeric range in a grid")->check(CLI::Range(1, 1000))->capture_default_str();
    plan->add_option("--out", p->out, "The plan folder (new, or holding this very plan)")->required();
    plan->add_option("--objective", p->objective, "obstacles (default), sectors or unsupervised")->capture_default_str();
    plan->add_option("--seed", p->seed, "Seed of the samples")->capture_default_str();
    plan->add_option("--config", p->config, "Base config (default: the defaults)");
    plan->add_option("--set", p->sets, "Override a parameter of the base, key=value (repeatable)");
    plan->add_option("--min-fps", p->minFps, "Reject configurations slower than this on the node that runs them")->check(CLI::Range(0.0, 100000.0));

    auto t = std::make_shared<TaskOptions>();
    CLI::App* task = sweep->add_subcommand("task", "Evaluate one task of a plan (skipped when its result is already there)");
    task->add_option("plan", t->plan, "The plan folder")->required();
    task->add_option("--index", t->index, "Task index (default: $SLURM_ARRAY_TASK_ID)")->check(CLI::Range(0, 1000000000));
    task->add_option("--tasks-per-index", t->perIndex, "Run tasks I*K .. I*K+K-1 (arrays are capped near 1000 indices)")
        ->check(CLI::Range(1, 100000))
        ->capture_default_str();

    auto st = std::make_shared<StatusOptions>();
    CLI::App* status = sweep->add_subcommand("status", "How many tasks a plan has and which have no result yet");
    status->add_option("plan", st->plan, "The plan folder")->required();
    status->add_flag("--count", st->count, "Print only the number of tasks (for scripts)");

    auto m = std::make_shared<MergeOptions>();
    CLI::App* merge = sweep->add_subcommand("merge", "Collect the results into trials.csv, best.yaml and report.md, as tune writes them");
    merge->add_option("plan", m->plan, "The plan folder")->required();
    merge->add_option("--out", m->out, "Folder for the table and report (default: the plan folder)");
    merge->add_flag("--partial", m->partial, "Merge what is finished (the base, task 0, must be)");

    return [sweep, plan, task, status, p, t, st, m]() -> int {
        if (sweep->got_subcommand(plan)) return planCommand(*p);
        if (sweep->got_subcommand(task)) return taskCommand(*t);
        if (sweep->got_subcommand(status)) return statusCommand(*st);
        return mergeCommand(*m);
    };
}

}  // namespace parallax::cli
