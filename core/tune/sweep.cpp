#include "tune/sweep.hpp"

#include <algorithm>
#include <filesystem>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "base/atomic_file.hpp"
#include "base/text_file.hpp"
#include "config/config_io.hpp"

namespace parallax::tune {
namespace {

namespace fs = std::filesystem;

constexpr const char* kFormat = "parallax-sweep-plan";
constexpr int kVersion = 1;

/// A plan or result file's text; empty when it is missing or cannot be read (then it matches nothing expected).
std::string readText(const fs::path& path) {
    auto text = readTextFile(path.string(), "sweep file");
    return text ? *text : std::string();
}

/// The first lines of a file's text (up to `count`).
std::vector<std::string> firstLines(const std::string& text, std::size_t count) {
    std::vector<std::string> lines;
    std::istringstream in(text);
    for (std::string line; lines.size() < count && std::getline(in, line);) lines.push_back(line);
    return lines;
}

std::string planId(const std::string& planText, const std::string& spaceText, const std::string& baseText) {
    return fingerprintHex(planText + "\n--\n" + spaceText + "\n--\n" + baseText);
}

/// The values a grid takes along one dimension: every choice; a numeric range's distinct registry values when there
/// are no more than `points` of them (census.window 5..11 gives 5 7 9 11), else `points` values evenly over it.
std::vector<std::string> gridValues(const Dimension& d, int points) {
    std::vector<std::string> out;
    auto add = [&](const param::Value& v) {
        const std::string text = param::toText(v);
        if (std::find(out.begin(), out.end(), text) == out.end()) out.push_back(text);
    };
    if (!d.choices.empty()) {
        for (const auto& c : d.choices) add(c);
        return out;
    }
    constexpr int kScan = 4096;  // finer than any registry grid a sweep would enumerate
    for (int i = 0; i <= kScan && static_cast<int>(out.size()) <= points; ++i) add(d.valueAt(static_cast<double>(i) / kScan));
    if (static_cast<int>(out.size()) <= points) return out;
    out.clear();
    for (int i = 0; i < points; ++i) add(d.valueAt(points == 1 ? 0.5 : static_cast<double>(i) / (points - 1)));
    return out;
}

Result<std::vector<std::vector<std::string>>> designTasks(const SweepRequest& r) {
    std::vector<std::vector<std::string>> tasks;
    std::vector<std::string> base;
    for (const auto& v : r.space.valuesOf(r.base)) base.push_back(param::toText(v));
    tasks.push_back(base);  // task 0: the base config, what every gain is measured against
    if (r.design == SweepDesign::Samples) {
        if (r.samples < 1) return Status::error("sweep plan: --samples must be at least 1");
        if (r.samples >= kMaxSweepTasks) return Status::error("sweep plan: more than " + std::to_string(kMaxSweepTasks) + " tasks");
        for (int k = 1; k <= r.samples; ++k) {
            std::vector<std::string> values;
            for (const auto& v : quasiRandomValues(r.space, r.seed, k)) values.push_back(param::toText(v));
            tasks.push_back(std::move(values));
        }
        return tasks;
    }
    if (r.gridPoints < 1) return Status::error("sweep plan: --grid-points must be at least 1");
    std::vector<std::vector<std::string>> axes;
    long long count = 1;
    for (const auto& d : r.space.dimensions) {
        axes.push_back(gridValues(d, r.gridPoints));
        count *= static_cast<long long>(axes.back().size());
        if (count >= kMaxSweepTasks)
            return Status::error("sweep plan: the grid has " + std::to_string(kMaxSweepTasks) +
                                 " points or more; use --samples N, fewer --grid-points or fewer keys");
    }
    // Odometer order: the last key varies fastest.
    std::vector<std::size_t> at(axes.size(), 0);
    for (long long n = 0; n < count; ++n) {
        std::vector<std::string> values;
        for (std::size_t i = 0; i < axes.size(); ++i) values.push_back(axes[i][at[i]]);
        tasks.push_back(std::move(values));
        for (std::size_t i = axes.size(); i-- > 0;) {
            if (++at[i] < axes[i].size()) break;
            at[i] = 0;
        }
    }
    return tasks;
}

std::string planYaml(const SweepRequest& r, const std::vector<std::vector<std::string>>& tasks) {
    YAML::Emitter out;
    out << YAML::Comment("Parallax sweep plan: run each task with `parallax-cli sweep task PLAN --index I`, then `sweep merge PLAN`");
    out << YAML::BeginMap;
    out << YAML::Key << "format" << YAML::Value << kFormat;
    out << YAML::Key << "version" << YAML::Value << kVersion;
    out << YAML::Key << "design" << YAML::Value << sweepDesignName(r.design);
    out << YAML::Key << "seed" << YAML::Value << r.seed;
    out << YAML::Key << "objective" << YAML::Value << objectiveName(r.objective);
    out << YAML::Key << "min_fps" << YAML::Value << r.minFps;
    out << YAML::Key << "clips" << YAML::Value << YAML::BeginSeq;
    for (const auto& c : r.clips) {
        out << YAML::BeginMap << YAML::Key << "source" << YAML::Value << c.source << YAML::Key << "weight" << YAML::Value << c.weight;
        if (!c.calibration.empty()) out << YAML::Key << "calibration" << YAML::Value << c.calibration;
        if (!c.selfMask.empty()) out << YAML::Key << "self_mask" << YAML::Value << c.selfMask;
        out << YAML::EndMap;
    }
    out << YAML::EndSeq;
    out << YAML::Key << "keys" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const auto& d : r.space.dimensions) out << d.key();
    out << YAML::EndSeq;
    out << YAML::Key << "tasks" << YAML::Value << YAML::BeginSeq;
    for (const auto& t : tasks) {
        out << YAML::Flow << YAML::BeginSeq;
        for (const auto& v : t) out << v;
        out << YAML::EndSeq;
    }
    out << YAML::EndSeq << YAML::EndMap;
    return std::string(out.c_str()) + "\n";
}

fs::path resultPath(const SweepPlan& plan, int index) {
    char name[32];
    std::snprintf(name, sizeof name, "trial-%06d.csv", index);
    return fs::path(plan.dir) / "results" / name;
}

std::string resultSignature(const SweepPlan& plan, int index) {
    return "# parallax sweep result: plan=" + plan.id + " task=" + std::to_string(index);
}

std::string tableSignature(const SweepPlan& plan) {
    const std::string keys = plan.space.keyList();
    return "# parallax sweep: objective=" + std::string(objectiveName(plan.objective)) + " design=" + sweepDesignName(plan.design) +
           " seed=" + std::to_string(plan.seed) + " keys=" + keys + " plan=" + plan.id;
}

}  // namespace

const char* sweepDesignName(SweepDesign d) { return d == SweepDesign::Samples ? "samples" : "grid"; }

TuneSettings SweepPlan::settings(const std::string& outDir) const {
    TuneSettings s;
    s.space = space;
    s.objective = objective;
    s.seed = seed;
    s.minFps = minFps;
    s.base = base;
    s.outDir = outDir;
    s.context = "sweep plan " + id;
    s.reportHeading = std::string("Sweep: objective `") + objectiveName(objective) + "`, " + sweepDesignName(design) + " of " +
                      std::to_string(tasks.size() - 1) + " configurations after the base (plan " + id + ")";
    return s;
}

Result<SweepPlan> makeSweepPlan(const SweepRequest& request, const std::string& dirIn) {
    if (request.space.dimensions.empty()) return Status::error("sweep plan: the space names no keys");
    if (request.clips.empty()) return Status::error("sweep plan: no clips");
    auto tasks = designTasks(request);
    if (!tasks) return tasks.status();
    const std::string planText = planYaml(request, *tasks), spaceText = searchSpaceYaml(request.space), baseText = config::configToYaml(request.base);
    // The base must read back as it is (a value outside the registry's range would leave a plan no task can load).
    if (auto check = config::loadConfigText(baseText, "the base config"); !check.config) return Status::error("sweep plan: " + check.report());
    const fs::path dir(withoutTrailingSlashes(dirIn));
    std::error_code ec;
    if (fs::exists(dir / "plan.yaml", ec)) {
        // Planning again is allowed only when it plans the very same thing: results already there stay valid.
        if (readText(dir / "plan.yaml") == planText && readText(dir / "space.yaml") == spaceText && readText(dir / "base.yaml") == baseText)
            return loadSweepPlan(dirIn);
        return Status::error(dirIn + ": holds another sweep plan (other clips, space, design, objective or base); choose another --out");
    }
    if (fs::exists(dir, ec) && (!fs::is_directory(dir, ec) || !fs::is_empty(dir, ec)))
        return Status::error(dirIn + ": exists and is not a sweep plan; choose another --out (nothing there was changed)");
    // Assembled in a hidden sibling and renamed into place: a plan folder is whole or absent, never half-written.
    if (!dir.parent_path().empty()) fs::create_directories(dir.parent_path(), ec);
    auto staging = makeTemporaryFolderBeside(dir.string());
    if (!staging) return staging.status();
    const fs::path tmp(*staging);
    Status written = Status::ok();
    fs::create_directories(tmp / "results", ec);
    if (ec) written = Status::error(dirIn + ": cannot create: " + ec.message());
    if (written) written = writeFileAtomically((tmp / "space.yaml").string(), spaceText);
    if (written) written = writeFileAtomically((tmp / "base.yaml").string(), baseText);
    if (written) written = writeFileAtomically((tmp / "plan.yaml").string(), planText);
    if (written) {
        fs::remove(dir, ec);  // an empty folder the user made for it
        fs::rename(tmp, dir, ec);
        if (ec) written = Status::error(dirIn + ": cannot move the plan into place: " + ec.message());
    }
    if (!written) {
        fs::remove_all(tmp, ec);
        return written;
    }
    return loadSweepPlan(dirIn);
}

Result<SweepPlan> loadSweepPlan(const std::string& dirIn) {
    const fs::path dir(dirIn);
    const std::string planFile = (dir / "plan.yaml").string();
    std::error_code ec;
    if (!fs::exists(planFile, ec)) return Status::error(dirIn + ": not a sweep plan (no plan.yaml; make one with `parallax-cli sweep plan`)");
    SweepPlan plan;
    plan.dir = dirIn;
    YAML::Node root;
    try {
        root = YAML::LoadFile(planFile);
    } catch (const YAML::Exception& e) {
        return Status::error(planFile + ": " + e.what());
    }
    if (!root.IsMap() || !root["format"] || root["format"].as<std::string>("") != kFormat) return Status::error(planFile + ": not a Parallax sweep plan");
    for (const char* field : {"version", "design", "seed", "objective", "min_fps", "clips", "keys", "tasks"})
        if (!root[field]) return Status::error(planFile + ": missing `" + std::string(field) + "`");
    std::vector<std::string> keys;
    try {
        keys = root["keys"].as<std::vector<std::string>>();
        if (root["version"].as<int>() != kVersion)
            return Status::error(planFile + ": plan version " + root["version"].as<std::string>() + ", this build reads " + std::to_string(kVersion));
        const std::string design = root["design"].as<std::string>();
        if (design != "grid" && design != "samples") return Status::error(planFile + ": design `" + design + "`: expected grid or samples");
        plan.design = design == "samples" ? SweepDesign::Samples : SweepDesign::Grid;
        plan.seed = root["seed"].as<std::uint32_t>();
        auto objective = parseObjective(root["objective"].as<std::string>());
        if (!objective) return Status::error(planFile + ": " + objective.error());
        plan.objective = *objective;
        plan.minFps = root["min_fps"].as<double>();
        for (const auto& t : root["tasks"]) plan.tasks.push_back(t.as<std::vector<std::string>>());
    } catch (const YAML::Exception& e) {
        return Status::error(planFile + ": " + e.what());
    }
    auto clips = pipeline::loadClipManifest(planFile);
    if (!clips) return clips.status();
    plan.clips = std::move(*clips);
    auto space = loadSearchSpace((dir / "space.yaml").string());
    if (!space) return space.status();
    plan.space = std::move(*space);
    std::vector<std::string> spaceKeys;
    for (const auto& d : plan.space.dimensions) spaceKeys.push_back(d.key());
    if (keys != spaceKeys)
        return Status::error(planFile + ": its keys do not match space.yaml's [" + plan.space.keyList() + "]");
    auto base = config::loadConfigFile((dir / "base.yaml").string());
    if (!base.config) return Status::error(base.report());
    plan.base = *base.config;
    if (plan.tasks.empty()) return Status::error(planFile + ": no tasks");
    for (std::size_t i = 0; i < plan.tasks.size(); ++i) {
        if (plan.tasks[i].size() != plan.space.dimensions.size())
            return Status::error(planFile + ": task " + std::to_string(i) + " has " + std::to_string(plan.tasks[i].size()) + " values for " +
                                 std::to_string(plan.space.dimensions.size()) + " keys");
        for (std::size_t k = 0; k < plan.tasks[i].size(); ++k)
            if (auto v = param::parseText(plan.space.dimensions[k].entry->info, plan.tasks[i][k]); !v)
                return Status::error(planFile + ": task " + std::to_string(i) + ": " + plan.space.dimensions[k].key() + ": " + v.error());
    }
    plan.id = planId(readText(planFile), readText(dir / "space.yaml"), readText(dir / "base.yaml"));
    return plan;
}

std::optional<Trial> readSweepResult(const SweepPlan& plan, int index) {
    const auto lines = firstLines(readText(resultPath(plan, index)), 3);  // signature, header, the trial
    if (lines.size() < 3 || lines[0] != resultSignature(plan, index) || lines[1] != trialsHeader(plan.space)) return std::nullopt;
    auto trial = parseTrialRow(lines[2], plan.space.dimensions.size());
    if (!trial || trial->index != index || trial->values != plan.tasks[static_cast<std::size_t>(index)]) return std::nullopt;
    return *trial;
}

Result<TaskReport> runSweepTask(const SweepPlan& plan, int index, const Evaluate& evaluate) {
    if (Status s = taskExists(plan, index); !s) return s;
    if (auto done = readSweepResult(plan, index)) return TaskReport{TaskOutcome::AlreadyDone, *done};
    const auto& text = plan.tasks[static_cast<std::size_t>(index)];
    std::vector<param::Value> values;
    for (std::size_t k = 0; k < text.size(); ++k) values.push_back(*param::parseText(plan.space.dimensions[k].entry->info, text[k]));
    const TuneSettings settings = plan.settings(plan.dir);
    const TrialPhase phase = index == 0 ? TrialPhase::Base : plan.design == SweepDesign::Samples ? TrialPhase::Sample : TrialPhase::Grid;
    Trial trial = evaluateTrial(settings, index, phase, values, evaluate);
    trial.values = text;  // exactly the plan's text, which readSweepResult compares
    const fs::path file = resultPath(plan, index);
    std::error_code ec;
    fs::create_directories(file.parent_path(), ec);
    if (Status s = writeFileAtomically(file.string(), trialsTable(resultSignature(plan, index), plan.space, {trial})); !s) return s;
    return TaskReport{TaskOutcome::Evaluated, std::move(trial)};
}

std::vector<int> unfinishedTasks(const SweepPlan& plan) {
    std::vector<int> missing;
    for (int i = 0; i < static_cast<int>(plan.tasks.size()); ++i)
        if (!readSweepResult(plan, i)) missing.push_back(i);
    return missing;
}

std::string taskList(const std::vector<int>& tasks) {
    std::string list;
    for (std::size_t i = 0; i < std::min<std::size_t>(10, tasks.size()); ++i) list += (i ? ", " : "") + std::to_string(tasks[i]);
    return list + (tasks.size() > 10 ? ", ..." : "");
}

Status taskExists(const SweepPlan& plan, long long index) {
    const long long count = static_cast<long long>(plan.tasks.size());
    if (index >= 0 && index < count) return Status::ok();
    return Status::error(plan.dir + ": task " + std::to_string(index) + " does not exist (the plan has tasks 0.." + std::to_string(count - 1) + ")");
}

Result<MergeReport> mergeSweep(const SweepPlan& plan, const std::string& outDirIn, bool partial) {
    const std::string outDir = outDirIn.empty() ? plan.dir : outDirIn;
    MergeReport report;
    for (int i = 0; i < static_cast<int>(plan.tasks.size()); ++i) {
        if (auto t = readSweepResult(plan, i)) report.result.trials.push_back(std::move(*t));
        else report.missing.push_back(i);
    }
    auto listed = [&] { return taskList(report.missing); };
    if (!report.missing.empty() && report.missing.front() == 0)
        return Status::error(plan.dir + ": the base config's task 0 has no result yet (missing: " + listed() + ")");
    if (!report.missing.empty() && !partial)
        return Status::error(plan.dir + ": " + std::to_string(report.missing.size()) + " of " + std::to_string(plan.tasks.size()) +
                             " tasks have no result yet: " + listed() + " (run them, or merge --partial)");
    auto& trials = report.result.trials;
    report.result.best = bestTrial(trials);
    std::error_code ec;
    const fs::path tableFile = fs::path(outDir) / "trials.csv";
    if (fs::exists(tableFile, ec)) {
        const auto lines = firstLines(readText(tableFile), 1);
        const std::string first = lines.empty() ? std::string() : lines[0];
        if (first != tableSignature(plan))
            return Status::error(tableFile.string() + ": holds another tune or sweep (" + first + "); merge into another --out");
    }
    fs::create_directories(outDir, ec);
    if (ec) return Status::error(outDir + ": cannot create: " + ec.message());
    if (Status s = writeFileAtomically(tableFile.string(), trialsTable(tableSignature(plan), plan.space, trials)); !s) return s;
    TuneSettings settings = plan.settings(outDir);
    if (!report.missing.empty())
        settings.reportHeading += ", partial: " + std::to_string(trials.size()) + " of " + std::to_string(plan.tasks.size()) + " tasks";
    if (Status s = writeTuneReport(settings, report.result); !s) return s;
    return report;
}

}  // namespace parallax::tune
