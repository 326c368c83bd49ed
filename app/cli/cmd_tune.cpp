// parallax-cli tune: searches registry keys for the configuration that scores best on clips (tune/tuner.hpp).
#include <cmath>
#include <cstdio>

#include "commands.hpp"
#include "search_common.hpp"
#include "pipeline/clip_score.hpp"
#include "progress.hpp"
#include "tune/tuner.hpp"

namespace parallax::cli {
namespace {

struct TuneOptions {
    std::string clips, space, objective = "obstacles", method = "explore-refine", out, config;
    std::vector<std::string> sets;
    int budget = 20;
    std::uint32_t seed = 1;
    double minFps = 0;
};

int tuneCommand(const TuneOptions& o) {
    tune::TuneSettings settings;
    if (int rc = loadSettings(o.config, o.sets, settings.base); rc != kExitOk) return rc;
    auto method = tune::parseMethod(o.method);
    if (!method) return failUsage("--method: " + method.error());
    settings.method = *method;
    auto objective = tune::parseObjective(o.objective);
    if (!objective) return failUsage("--objective: " + objective.error());
    auto inputs = loadSearchInputs(o.space, o.clips);
    if (!inputs) return fail(inputs.error());
    const auto& clips = inputs->clips;
    settings.space = inputs->space;
    settings.objective = *objective;
    settings.budget = o.budget;
    settings.seed = o.seed;
    settings.minFps = o.minFps;
    settings.outDir = o.out;
    settings.context = tune::clipsContext(clips);
    const tune::Evaluate evaluate = tune::clipsEvaluator(clips, settings.base, settings.objective);
    ProgressBar bar("tune", o.budget + 1);
    auto result = tune::runTune(settings, evaluate, [&](const tune::Trial&, int done, int) { bar.update(done); });
    bar.finish();
    if (!result) return fail(result.error());
    if (Status s = tune::writeTuneReport(settings, *result); !s) return fail(s.message());
    std::printf("tune: %zu trials (%d from an earlier run), ", result->trials.size(), result->reused);
    printSearchSummary(settings.space, settings.objective, *result);
    std::printf("wrote %s/best.yaml, trials.csv, report.md\n", o.out.c_str());
    return kExitOk;
}

}  // namespace

void printSearchSummary(const tune::SearchSpace& space, tune::Objective objective, const tune::TuneResult& result) {
    const auto& base = result.trials.front();
    const auto& best = result.trials[static_cast<std::size_t>(result.best)];
    std::printf("objective %s: base %.4g, best %.4g (trial %d)", tune::objectiveName(objective), base.objective, best.objective, best.index);
    if (std::isfinite(base.objective) && base.objective > 0 && std::isfinite(best.objective))
        std::printf(", %.1f %% lower", 100.0 * (base.objective - best.objective) / base.objective);
    std::printf("\n");
    for (std::size_t i = 0; i < space.dimensions.size(); ++i)
        std::printf("  %-28s %s -> %s\n", space.dimensions[i].key().c_str(), base.values[i].c_str(), best.values[i].c_str());
}

Result<SearchInputs> loadSearchInputs(const std::string& spacePath, const std::string& clipsPath) {
    SearchInputs in;
    auto space = tune::loadSearchSpace(spacePath);
    if (!space) return space.status();
    auto clips = pipeline::loadClipManifest(clipsPath);
    if (!clips) return clips.status();
    in.space = std::move(*space);
    in.clips = std::move(*clips);
    return in;
}

Handler addTuneCommand(CLI::App& app) {
    auto o = std::make_shared<TuneOptions>();
    CLI::App* cmd = app.add_subcommand("tune", "Search registry keys for the configuration that scores best on clips (docs/tuning.md)");
    cmd->add_option("--clips", o->clips, "Clips manifest (as for score)")->required();
    cmd->add_option("--space", o->space, "Search space YAML: keys: {key: {} | {min, max} | [values]}")->required();
    cmd->add_option("--objective", o->objective, "obstacles (default), sectors or unsupervised")->capture_default_str();
    cmd->add_option("--method", o->method, "explore-refine (default) or random (plain random search, for comparison)")->capture_default_str();
    cmd->add_option("--budget", o->budget, "Trials after the base config")->check(CLI::Range(1, 100000))->capture_default_str();
    cmd->add_option("--out", o->out, "Folder for trials.csv, best.yaml, report.md (a rerun resumes)")->required();
    cmd->add_option("--seed", o->seed, "Seed of the search (same seed, same trials)")->capture_default_str();
    cmd->add_option("--config", o->config, "Base config (default: the defaults)");
    cmd->add_option("--set", o->sets, "Override a parameter of the base, key=value (repeatable)");
    cmd->add_option("--min-fps", o->minFps, "Reject configurations slower than this on this machine")->check(CLI::Range(0.0, 100000.0));
    return [o] { return tuneCommand(*o); };
}

}  // namespace parallax::cli
