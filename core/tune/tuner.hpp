#pragma once
/// The tuner (`parallax-cli tune`): searches a SearchSpace for the configuration that scores best on clips.
/// Method: the base config first, then quasi-random exploration (a Halton sequence, shifted by the seed) over 60 % of
/// the budget, then local refinement around the best so far (Gaussian steps in the unit cube that shrink while they
/// fail to improve; enum and list keys switch with probability 1/4). Deterministic for a seed; resumable: every trial
/// is appended to DIR/trials.csv as it finishes, and a rerun takes the trials already there instead of evaluating them
/// (the same command resumes where it stopped; a larger budget keeps the base and the exploration done).
/// Why this method and how it compares with plain random search: docs/tuning.md.
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "pipeline/clip_score.hpp"
#include "tune/search_space.hpp"

namespace parallax::tune {

/// What is minimised (lower is better; +inf where the clips cannot say).
enum class Objective {
    Obstacles,     ///< sector misses first, then recall, then centre error (needs ground truth)
    Sectors,       ///< sector misses first, then the p95 sector error (needs ground truth)
    Unsupervised,  ///< flips, sector change and the density both views agree on: for clips without ground truth
};
Result<Objective> parseObjective(const std::string& name);
const char* objectiveName(Objective o);
double objectiveValue(Objective o, const pipeline::ClipScore& mean);

/// How a trial ended: scored, rejected for its frame rate (--min-fps), or its configuration failed.
enum class TrialStatus { Ok, Slow, Failed };
/// Where a trial's values came from: the base config, the tuner's exploration or refinement, plain random search, or
/// a sweep's grid point or sample.
enum class TrialPhase { Base, Explore, Refine, Random, Grid, Sample };
/// As trials.csv and the report write it: base, explore, refine, random, grid, sample.
const char* name(TrialPhase phase);
Result<TrialPhase> parseTrialPhase(const std::string& text);

struct Trial {
    int index = 0;                    ///< 0: the base config
    TrialPhase phase = TrialPhase::Base;
    std::vector<std::string> values;  ///< each dimension's value as text
    double objective = INFINITY;
    TrialStatus status = TrialStatus::Ok;
    std::string failure;              ///< Failed: why
    double recall = NAN, precision = NAN, sectorsMissed = NAN, sectorP95M = NAN, density = NAN, flips = NAN, fps = NAN;
    double seconds = 0;

    /// As trials.csv, the report and the progress lines write it: "ok", "slow", "failed: why".
    std::string statusText() const;
};

/// How candidates are drawn: the default, or plain random search (for comparison, docs/tuning.md).
enum class Method { ExploreRefine, Random };
Result<Method> parseMethod(const std::string& name);
const char* methodName(Method m);

struct TuneSettings {
    SearchSpace space;
    Method method = Method::ExploreRefine;
    Objective objective = Objective::Obstacles;
    int budget = 20;  ///< trials after the base
    std::uint32_t seed = 1;
    double minFps = 0;  ///< slower configs are rejected (status "slow")
    config::PipelineConfig base;
    std::string outDir;
    /// Whatever else decides a trial's result (the clips: their sources, weights, calibrations). With the base config,
    /// --min-fps and the space's ranges it makes the folder's fingerprint: a rerun on other clips or another base
    /// is refused instead of reusing results measured on something else.
    std::string context;
    /// report.md's first heading; empty: "Tune: objective ..., seed ..., N trials after the base".
    std::string reportHeading;
};

struct TuneResult {
    std::vector<Trial> trials;
    int best = 0;    ///< index into trials
    int reused = 0;  ///< trials taken from an earlier run in the same folder
    bool stopped = false;  ///< ended early by stopRequested
};

using Evaluate = std::function<Result<pipeline::ClipScore>(const config::PipelineConfig&)>;

/// A fingerprint (16 hex digits, the same on every machine) of what decides a trial's result besides its values:
/// the context (clips), --min-fps, the space's ranges and the base config's differences from the defaults.
std::string settingsFingerprint(const TuneSettings& settings);
/// FNV-1a (64 bit) of the text as 16 hex digits.
std::string fingerprintHex(const std::string& text);

/// The k-th point of the quasi-random exploration (a Halton sequence, shifted as a whole by the seed).
std::vector<param::Value> quasiRandomValues(const SearchSpace& space, std::uint32_t seed, int k);

/// One trial: the base config with `values`, evaluated and judged (objective, --min-fps); a config or clip that fails
/// gives a trial with status "failed: why", not an error.
Trial evaluateTrial(const TuneSettings& settings, int index, TrialPhase phase, const std::vector<param::Value>& values,
                    const Evaluate& evaluate);

/// Scores a config on every clip (the truth's sectors from `truthBase`, see scoreClip) and returns the weighted mean,
/// with the left-right consistency only where the objective uses it (it costs a second match per frame).
/// cancelled ends a trial within a frame (pipeline::kScoreCancelled): runTune then records nothing for it.
Evaluate clipsEvaluator(std::vector<pipeline::ClipEntry> clips, config::PipelineConfig truthBase, Objective objective,
                        std::function<bool()> cancelled = {});

/// The index of the lowest objective (the first of equals).
int bestTrial(const std::vector<Trial>& trials);

/// trials.csv's columns: trial, phase, one per dimension, the objective, status, scores, time.
std::string trialsHeader(const SearchSpace& space);
std::string trialRow(const Trial& trial);
Result<Trial> parseTrialRow(const std::string& line, std::size_t dimensions);
/// The whole file: its signature line (what run made it), the header, a row per trial.
std::string trialsTable(const std::string& signatureLine, const SearchSpace& space, const std::vector<Trial>& trials);

/// What identifies the clips in a tune's fingerprint (TuneSettings::context): each source, weight and calibration.
std::string clipsContext(const std::vector<pipeline::ClipEntry>& clips);

/// After each trial (evaluated or taken from an earlier run): the trial, trials done, trials in all.
using TrialProgress = std::function<void(const Trial& trial, int done, int total)>;

/// Runs (or resumes) the search. A folder holding a tune of another space, objective or seed is refused, untouched.
/// stopRequested, checked before each evaluation, ends the search early with the trials so far (stopped = true; the
/// same call later resumes from them); a trial that fails while a stop is requested (cut short) is not recorded.
Result<TuneResult> runTune(const TuneSettings& settings, const Evaluate& evaluate, const TrialProgress& progress = {},
                           const std::function<bool()>& stopRequested = {});

/// DIR/best.yaml (a valid config), DIR/report.md with DIR/score_by_trial.png and DIR/effect_<key>.png.
Status writeTuneReport(const TuneSettings& settings, const TuneResult& result);

}  // namespace parallax::tune
