#include "tune/tuner.hpp"

#include <algorithm>
#include <chrono>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "base/atomic_file.hpp"
#include "config/config_io.hpp"

namespace parallax::tune {
namespace {

namespace fs = std::filesystem;

constexpr double kExploreShare = 0.6;
constexpr int kPrimes[] = {2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53, 59, 61, 67, 71, 73, 79, 83, 89, 97};

double halton(int index, int base) {
    double f = 1, r = 0;
    for (int i = index; i > 0; i /= base) {
        f /= base;
        r += f * (i % base);
    }
    return r;
}

double parseNumber(const std::string& text) {
    double v = NAN;
    std::from_chars(text.data(), text.data() + text.size(), v);
    return v;
}

std::string number(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.17g", v);
    return b;
}

std::vector<std::string> splitCsv(const std::string& line) {
    std::vector<std::string> out;
    std::string cell;
    std::istringstream in(line);
    while (std::getline(in, cell, ',')) out.push_back(cell);
    if (!line.empty() && line.back() == ',') out.emplace_back();
    return out;
}

/// FNV-1a, 64 bit: a fingerprint that is the same on every machine and build.
std::uint64_t fnv1a(const std::string& text) {
    std::uint64_t h = 14695981039346656037ull;
    for (unsigned char c : text) {
        h ^= c;
        h *= 1099511628211ull;
    }
    return h;
}

std::string signature(const TuneSettings& s) {
    const std::string keys = s.space.keyList();
    return "# parallax tune: objective=" + std::string(objectiveName(s.objective)) + " method=" + methodName(s.method) +
           " seed=" + std::to_string(s.seed) + " keys=" + keys + " clips-base-ranges=" + settingsFingerprint(s);
}

Result<std::vector<Trial>> readTrials(const std::string& path, const TuneSettings& s) {
    std::vector<Trial> trials;
    std::ifstream in(path);
    if (!in) return trials;  // a new tune
    std::string line;
    if (!std::getline(in, line) || line != signature(s))
        return Status::error(path + ": holds a tune of another space, objective, seed, clips or base config (" + line +
                             "); choose another --out");
    if (!std::getline(in, line) || line != trialsHeader(s.space)) return Status::error(path + ": unexpected header: " + line);
    for (int number = 3; std::getline(in, line); ++number) {
        auto t = parseTrialRow(line, s.space.dimensions.size());
        if (!t) return Status::error(path + ":" + std::to_string(number) + ": " + t.error());
        if (t->index != static_cast<int>(trials.size())) return Status::error(path + ":" + std::to_string(number) + ": trials out of order");
        trials.push_back(std::move(*t));
    }
    return trials;
}

Status writeTrials(const std::string& path, const TuneSettings& s, const std::vector<Trial>& trials) {
    return writeFileAtomically(path, trialsTable(signature(s), s.space, trials));
}

/// The values of trial k, from the settings and the trials before it alone (so a resumed run makes the same ones).
std::vector<param::Value> candidate(const TuneSettings& s, int k, const std::vector<Trial>& before, int exploreCount) {
    const auto& dims = s.space.dimensions;
    std::vector<param::Value> values;
    if (k == 0) return s.space.valuesOf(s.base);
    if (s.method == Method::Random) {
        std::mt19937 rng(s.seed * 7919u + static_cast<std::uint32_t>(k));
        std::uniform_real_distribution<double> uniform(0.0, 1.0);
        for (const auto& d : dims) values.push_back(d.valueAt(uniform(rng)));
        return values;
    }
    if (k <= exploreCount) return quasiRandomValues(s.space, s.seed, k);
    // Refinement around the best: the step shrinks by 0.7 for each refinement since the last improvement.
    const int best = bestTrial(before);
    int sinceImprovement = 0;
    double bestSoFar = INFINITY;
    for (const auto& t : before) {
        if (t.phase == TrialPhase::Refine) ++sinceImprovement;
        if (t.objective < bestSoFar) {
            bestSoFar = t.objective;
            sinceImprovement = 0;
        }
    }
    const double sigma = 0.2 * std::pow(0.7, std::min(sinceImprovement, 8));
    std::mt19937 rng(s.seed * 1000003u + static_cast<std::uint32_t>(k));
    std::normal_distribution<double> gauss(0.0, sigma);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    const Trial& centre = before[static_cast<std::size_t>(best)];
    for (int attempt = 0; attempt < 8; ++attempt) {
        values.clear();
        for (std::size_t i = 0; i < dims.size(); ++i) {
            auto current = param::parseText(dims[i].entry->info, centre.values[i]);
            const param::Value v = current ? *current : dims[i].valueAt(0.5);
            if (!dims[i].choices.empty()) values.push_back(uniform(rng) < 0.25 ? dims[i].valueAt(uniform(rng)) : v);
            else values.push_back(dims[i].valueAt(dims[i].unitOf(v) + gauss(rng)));
        }
        // A candidate already tried is drawn again (up to 8 times): the budget goes to new configurations.
        const bool seen = std::any_of(before.begin(), before.end(), [&](const Trial& t) {
            for (std::size_t i = 0; i < values.size(); ++i)
                if (param::toText(values[i]) != t.values[i]) return false;
            return true;
        });
        if (!seen) break;
    }
    return values;
}

}  // namespace

std::vector<param::Value> quasiRandomValues(const SearchSpace& space, std::uint32_t seed, int k) {
    std::mt19937 shiftRng(seed);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    std::vector<param::Value> values;
    for (std::size_t i = 0; i < space.dimensions.size(); ++i) {
        const double shift = uniform(shiftRng);  // Cranley-Patterson rotation: the seed moves the whole sequence
        const double u = std::fmod(halton(k, kPrimes[i % std::size(kPrimes)]) + shift, 1.0);
        values.push_back(space.dimensions[i].valueAt(u));
    }
    return values;
}

Trial evaluateTrial(const TuneSettings& s, int index, TrialPhase phase, const std::vector<param::Value>& values, const Evaluate& evaluate) {
    Trial t;
    t.index = index;
    t.phase = phase;
    for (const auto& v : values) t.values.push_back(param::toText(v));
    const auto started = std::chrono::steady_clock::now();
    auto config = s.space.apply(s.base, values);
    if (!config) {
        t.status = TrialStatus::Failed;
        t.failure = config.error();
    } else if (auto score = evaluate(*config); !score) {
        t.status = TrialStatus::Failed;
        t.failure = score.error();
    } else {
        t.objective = objectiveValue(s.objective, *score);
        t.recall = score->recall;
        t.precision = score->precision;
        t.sectorsMissed = score->sectorMissedShare;
        t.sectorP95M = score->sectorErrorP95M;
        t.density = score->density;
        t.flips = score->sectorFlipShare;
        t.fps = score->framesPerSecond;
        if (s.minFps > 0 && !(score->framesPerSecond >= s.minFps)) {
            t.status = TrialStatus::Slow;
            t.objective = INFINITY;
        }
    }
    t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return t;
}

const char* name(TrialPhase phase) {
    switch (phase) {
        case TrialPhase::Base: return "base";
        case TrialPhase::Explore: return "explore";
        case TrialPhase::Refine: return "refine";
        case TrialPhase::Random: return "random";
        case TrialPhase::Grid: return "grid";
        case TrialPhase::Sample: return "sample";
    }
    return "?";
}

Result<TrialPhase> parseTrialPhase(const std::string& text) {
    for (const TrialPhase p : {TrialPhase::Base, TrialPhase::Explore, TrialPhase::Refine, TrialPhase::Random, TrialPhase::Grid, TrialPhase::Sample})
        if (text == name(p)) return p;
    return Status::error("phase '" + text + "' is none of base, explore, refine, random, grid, sample");
}

std::string Trial::statusText() const {
    switch (status) {
        case TrialStatus::Ok: return "ok";
        case TrialStatus::Slow: return "slow";
        case TrialStatus::Failed: return "failed: " + failure;
    }
    return "?";
}

std::string trialsHeader(const SearchSpace& space) {
    std::string h = "trial,phase";
    for (const auto& d : space.dimensions) h += "," + d.key();
    return h + ",objective,status,recall,precision,sectors_missed,sector_p95_m,density,flips,frames_per_second,seconds";
}

std::string trialRow(const Trial& t) {
    std::string r = std::to_string(t.index) + "," + name(t.phase);
    for (const auto& v : t.values) r += "," + v;
    std::string status = t.statusText();
    std::replace(status.begin(), status.end(), ',', ';');
    return r + "," + number(t.objective) + "," + status + "," + number(t.recall) + "," + number(t.precision) + "," + number(t.sectorsMissed) +
           "," + number(t.sectorP95M) + "," + number(t.density) + "," + number(t.flips) + "," + number(t.fps) + "," + number(t.seconds);
}

std::string trialsTable(const std::string& signatureLine, const SearchSpace& space, const std::vector<Trial>& trials) {
    std::string text = signatureLine + "\n" + trialsHeader(space) + "\n";
    for (const auto& t : trials) text += trialRow(t) + "\n";
    return text;
}

std::string clipsContext(const std::vector<pipeline::ClipEntry>& clips) {
    std::string context;
    for (const auto& clip : clips)
        context += clip.source + " " + std::to_string(clip.weight) + " " + clip.calibration + (clip.selfMask.empty() ? "" : " " + clip.selfMask) + "\n";
    return context;
}

Result<Trial> parseTrialRow(const std::string& line, std::size_t dims) {
    const auto cells = splitCsv(line);
    if (cells.size() != 2 + dims + 10) return Status::error("expected " + std::to_string(12 + dims) + " fields");
    Trial t;
    t.index = static_cast<int>(parseNumber(cells[0]));
    auto phase = parseTrialPhase(cells[1]);
    if (!phase) return phase.status();
    t.phase = *phase;
    t.values.assign(cells.begin() + 2, cells.begin() + 2 + static_cast<std::ptrdiff_t>(dims));
    const std::size_t at = 2 + dims;
    t.objective = parseNumber(cells[at]);
    const std::string& status = cells[at + 1];
    if (status == "ok") t.status = TrialStatus::Ok;
    else if (status == "slow") t.status = TrialStatus::Slow;
    else if (status.rfind("failed: ", 0) == 0) t.status = TrialStatus::Failed, t.failure = status.substr(8);
    else return Status::error("status '" + status + "' is none of ok, slow, failed: <why>");
    t.recall = parseNumber(cells[at + 2]);
    t.precision = parseNumber(cells[at + 3]);
    t.sectorsMissed = parseNumber(cells[at + 4]);
    t.sectorP95M = parseNumber(cells[at + 5]);
    t.density = parseNumber(cells[at + 6]);
    t.flips = parseNumber(cells[at + 7]);
    t.fps = parseNumber(cells[at + 8]);
    t.seconds = parseNumber(cells[at + 9]);
    return t;
}

Evaluate clipsEvaluator(std::vector<pipeline::ClipEntry> clips, config::PipelineConfig truthBase, Objective objective,
                        std::function<bool()> cancelled) {
    const bool withLeftRight = objective == Objective::Unsupervised;
    return [clips = std::move(clips), truthBase = std::move(truthBase), cancelled = std::move(cancelled), withLeftRight](
               const config::PipelineConfig& cfg) -> Result<pipeline::ClipScore> {
        std::vector<pipeline::ClipScore> scores;
        for (const auto& clip : clips) {
            auto s = pipeline::scoreClip(clip, cfg, {}, &truthBase, withLeftRight, cancelled);  // the truth's sectors: the base's
            if (!s) return s.status();
            scores.push_back(*s);
        }
        return pipeline::meanScore(scores);
    };
}

std::string settingsFingerprint(const TuneSettings& s) {
    std::string fingerprint = s.context + "\nmin_fps=" + number(s.minFps) + "\n";
    for (const auto& d : s.space.dimensions) {
        fingerprint += d.key() + " " + number(d.lo) + " " + number(d.hi) + (d.logScale ? " log" : "");
        for (const auto& c : d.choices) fingerprint += " " + param::toText(c);
        fingerprint += "\n";
    }
    const config::Registry& registry = config::Registry::instance();
    for (const auto& key : registry.differences(config::PipelineConfig{}, s.base))
        fingerprint += key + "=" + param::toText(registry.find(key)->get(s.base)) + "\n";
    return fingerprintHex(fingerprint);
}

int bestTrial(const std::vector<Trial>& trials) {
    int best = 0;
    for (int i = 1; i < static_cast<int>(trials.size()); ++i)
        if (trials[static_cast<std::size_t>(i)].objective < trials[static_cast<std::size_t>(best)].objective) best = i;
    return best;
}

std::string fingerprintHex(const std::string& text) {
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a(text)));
    return hex;
}

Result<Method> parseMethod(const std::string& name) {
    if (name == "explore-refine") return Method::ExploreRefine;
    if (name == "random") return Method::Random;
    return Status::error("method '" + name + "': expected explore-refine or random");
}

const char* methodName(Method m) { return m == Method::Random ? "random" : "explore-refine"; }

Result<Objective> parseObjective(const std::string& name) {
    if (name == "obstacles") return Objective::Obstacles;
    if (name == "sectors") return Objective::Sectors;
    if (name == "unsupervised") return Objective::Unsupervised;
    return Status::error("objective '" + name + "': expected obstacles, sectors or unsupervised");
}

const char* objectiveName(Objective o) {
    switch (o) {
        case Objective::Obstacles: return "obstacles";
        case Objective::Sectors: return "sectors";
        case Objective::Unsupervised: return "unsupervised";
    }
    return "?";
}

double objectiveValue(Objective o, const pipeline::ClipScore& m) {
    auto or0 = [](double v) { return std::isfinite(v) ? v : 0.0; };
    switch (o) {
        case Objective::Obstacles:
            // Lexicographic in effect: a sector miss outweighs any recall, a missed obstacle any centre error.
            if (!m.hasTruth || !std::isfinite(m.sectorMissedShare)) return INFINITY;
            return 100.0 * m.sectorMissedShare + 10.0 * (1.0 - (std::isfinite(m.recall) ? m.recall : 0.0)) + std::min(1.0, or0(m.centreErrorMedian));
        case Objective::Sectors:
            if (!m.hasTruth || !std::isfinite(m.sectorMissedShare)) return INFINITY;
            return 100.0 * m.sectorMissedShare + std::min(10.0, or0(m.sectorErrorP95M));
        case Objective::Unsupervised: {
            if (!std::isfinite(m.density)) return INFINITY;
            // Density counts only what both views agree on: raw density alone prefers a matcher without its
            // left-right check (measured on Karlsruhe: density 0.73 -> 0.95 with the check off, agreement 0.99 -> 0.77).
            const double agreed = m.density * (std::isfinite(m.leftRightConsistency) ? m.leftRightConsistency : 1.0);
            return 10.0 * or0(m.sectorFlipShare) + or0(m.sectorChangeM) + (1.0 - agreed);
        }
    }
    return INFINITY;
}

Result<TuneResult> runTune(const TuneSettings& s, const Evaluate& evaluate, const TrialProgress& progress,
                           const std::function<bool()>& stopRequested) {
    if (s.space.dimensions.empty()) return Status::error("tune: the space names no keys");
    if (s.budget < 1) return Status::error("tune: the budget must be at least 1 trial");
    std::error_code ec;
    fs::create_directories(s.outDir, ec);
    if (ec) return Status::error(s.outDir + ": cannot create: " + ec.message());
    const std::string csv = (fs::path(s.outDir) / "trials.csv").string();
    auto earlier = readTrials(csv, s);
    if (!earlier) return earlier.status();
    const int exploreCount = std::max(1, static_cast<int>(std::lround(kExploreShare * s.budget)));
    TuneResult result;
    for (int k = 0; k <= s.budget; ++k) {
        // Through text, as trials.csv keeps them: what is evaluated is exactly what is recorded (and resumed).
        std::vector<param::Value> values = candidate(s, k, result.trials, exploreCount);
        for (std::size_t i = 0; i < values.size(); ++i)
            if (auto exact = param::parseText(s.space.dimensions[i].entry->info, param::toText(values[i]))) values[i] = *exact;
        Trial t;
        t.index = k;
        t.phase = k == 0 ? TrialPhase::Base : s.method == Method::Random ? TrialPhase::Random : k <= exploreCount ? TrialPhase::Explore : TrialPhase::Refine;
        for (const auto& v : values) t.values.push_back(param::toText(v));
        if (static_cast<std::size_t>(k) < earlier->size() && (*earlier)[static_cast<std::size_t>(k)].values == t.values) {
            result.trials.push_back((*earlier)[static_cast<std::size_t>(k)]);  // done in an earlier run
            ++result.reused;
            if (progress) progress(result.trials.back(), k + 1, s.budget + 1);
            continue;
        }
        if (stopRequested && stopRequested()) {
            result.stopped = true;
            break;
        }
        t = evaluateTrial(s, t.index, t.phase, values, evaluate);
        if (t.status != TrialStatus::Ok && stopRequested && stopRequested()) {  // cut short by the stop: not a result
            result.stopped = true;
            break;
        }
        result.trials.push_back(std::move(t));
        if (Status w = writeTrials(csv, s, result.trials); !w) return w;
        if (progress) progress(result.trials.back(), k + 1, s.budget + 1);
    }
    result.best = bestTrial(result.trials);
    return result;
}

namespace {

/// A scatter of (x, objective) with an optional best-so-far line, as a PNG.
Status plot(const std::string& path, const std::string& title, const std::vector<double>& x, const std::vector<double>& yIn, bool bestLine,
            const std::vector<std::string>& xLabels = {}) {
    // Objectives span decades (a sector miss weighs 100): a log axis then, so the good trials are told apart.
    double lo = INFINITY, hi = -INFINITY;
    for (double v : yIn)
        if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    const bool logAxis = lo > 0 && hi > 100 * lo;
    std::vector<double> y = yIn;
    if (logAxis)
        for (double& v : y) v = std::log10(v);
    auto shown = [&](double v) { return logAxis ? std::pow(10.0, v) : v; };
    const int w = 640, h = 360, left = 60, right = 20, top = 30, bottom = 40;
    cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
    double xMin = INFINITY, xMax = -INFINITY, yMin = INFINITY, yMax = -INFINITY;
    for (std::size_t i = 0; i < x.size(); ++i)
        if (std::isfinite(y[i]) && std::isfinite(x[i])) {
            xMin = std::min(xMin, x[i]), xMax = std::max(xMax, x[i]);
            yMin = std::min(yMin, y[i]), yMax = std::max(yMax, y[i]);
        }
    cv::putText(img, title, {left, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::rectangle(img, {left, top}, {w - right, h - bottom}, cv::Scalar(120, 120, 120));
    if (std::isfinite(xMin)) {
        if (xMax == xMin) xMax = xMin + 1;
        if (yMax == yMin) yMax = yMin + 1;
        auto px = [&](double v) { return left + static_cast<int>((v - xMin) / (xMax - xMin) * (w - left - right)); };
        auto py = [&](double v) { return h - bottom - static_cast<int>((v - yMin) / (yMax - yMin) * (h - top - bottom)); };
        for (std::size_t i = 0; i < x.size(); ++i)
            if (std::isfinite(y[i])) cv::circle(img, {px(x[i]), py(y[i])}, 4, cv::Scalar(200, 90, 30), cv::FILLED, cv::LINE_AA);
        if (bestLine) {
            double best = INFINITY;
            cv::Point last(-1, -1);
            for (std::size_t i = 0; i < x.size(); ++i) {
                if (std::isfinite(y[i])) best = std::min(best, y[i]);
                if (!std::isfinite(best)) continue;
                const cv::Point p(px(x[i]), py(best));
                if (last.x >= 0) {  // a staircase: the best so far holds until a trial beats it
                    cv::line(img, last, {p.x, last.y}, cv::Scalar(30, 30, 200), 2);
                    cv::line(img, {p.x, last.y}, p, cv::Scalar(30, 30, 200), 2);
                }
                last = p;
            }
        }
        char b[64];
        std::snprintf(b, sizeof b, "%.3g", shown(yMax));
        cv::putText(img, b, {4, top + 10}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
        std::snprintf(b, sizeof b, "%.3g", shown(yMin));
        cv::putText(img, b, {4, h - bottom}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
        if (xLabels.empty()) {
            std::snprintf(b, sizeof b, "%.3g", xMin);
            cv::putText(img, b, {left, h - bottom + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
            std::snprintf(b, sizeof b, "%.3g", xMax);
            cv::putText(img, b, {w - right - 40, h - bottom + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
        } else {
            for (std::size_t i = 0; i < xLabels.size(); ++i)
                cv::putText(img, xLabels[i], {px(static_cast<double>(i)), h - bottom + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1,
                            cv::LINE_AA);
        }
    }
    cv::putText(img, logAxis ? "objective (lower is better), log scale" : "objective (lower is better)", {left + 4, top + 14}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(90, 90, 90), 1, cv::LINE_AA);
    std::vector<uchar> png;
    if (!cv::imencode(".png", img, png)) return Status::error(path + ": cannot encode the plot");
    return writeFileAtomically(path, std::string(png.begin(), png.end()));
}

}  // namespace

Status writeTuneReport(const TuneSettings& s, const TuneResult& r) {
    const fs::path dir(s.outDir);
    const Trial& best = r.trials.at(static_cast<std::size_t>(r.best));
    const Trial& base = r.trials.front();
    std::vector<param::Value> values;
    for (std::size_t i = 0; i < s.space.dimensions.size(); ++i) {
        auto v = param::parseText(s.space.dimensions[i].entry->info, best.values[i]);
        if (!v) return Status::error("tune: best trial: " + v.error());
        values.push_back(*v);
    }
    auto bestConfig = s.space.apply(s.base, values);
    if (!bestConfig) return bestConfig.status();
    if (Status st = config::saveConfigFile(*bestConfig, (dir / "best.yaml").string()); !st) return st;

    std::vector<double> index, objective;
    for (const auto& t : r.trials) {
        index.push_back(t.index);
        objective.push_back(t.objective);
    }
    if (Status st = plot((dir / "score_by_trial.png").string(), std::string("objective ") + objectiveName(s.objective) + " by trial, best so far",
                         index, objective, true);
        !st)
        return st;
    std::ostringstream md;
    if (s.reportHeading.empty())
        md << "# Tune: objective `" << objectiveName(s.objective) << "`, seed " << s.seed << ", " << r.trials.size() - 1 << " trials after the base\n\n";
    else
        md << "# " << s.reportHeading << "\n\n";
    auto fmt = [](double v) { return std::isfinite(v) ? number(std::round(v * 10000) / 10000) : std::string("-"); };
    md << "Base objective " << fmt(base.objective) << ", best " << fmt(best.objective) << " (trial " << best.index << ", " << name(best.phase) << ")";
    if (std::isfinite(base.objective) && base.objective > 0 && std::isfinite(best.objective))
        md << ": " << fmt(100.0 * (base.objective - best.objective) / base.objective) << " % lower";
    md << ".\n\n![objective by trial](score_by_trial.png)\n\n| key | base | best |\n|---|---|---|\n";
    for (std::size_t i = 0; i < s.space.dimensions.size(); ++i)
        md << "| `" << s.space.dimensions[i].key() << "` | " << base.values[i] << " | " << best.values[i] << " |\n";
    md << "\n| trial | phase | objective | status | recall | precision | sectors missed | sector p95 m | density | frames/s |\n"
          "|---:|---|---:|---|---:|---:|---:|---:|---:|---:|\n";
    std::vector<const Trial*> sorted;
    for (const auto& t : r.trials) sorted.push_back(&t);
    std::stable_sort(sorted.begin(), sorted.end(), [](const Trial* a, const Trial* b) { return a->objective < b->objective; });
    for (std::size_t i = 0; i < std::min<std::size_t>(10, sorted.size()); ++i) {
        const Trial& t = *sorted[i];
        md << "| " << t.index << " | " << name(t.phase) << " | " << fmt(t.objective) << " | " << t.statusText() << " | " << fmt(t.recall) << " | "
           << fmt(t.precision) << " | " << fmt(t.sectorsMissed) << " | " << fmt(t.sectorP95M) << " | " << fmt(t.density) << " | " << fmt(t.fps) << " |\n";
    }
    md << "\n## Each key's effect\n\n";
    for (std::size_t i = 0; i < s.space.dimensions.size(); ++i) {
        const Dimension& d = s.space.dimensions[i];
        std::vector<double> x;
        std::vector<std::string> labels;
        for (const auto& t : r.trials) {
            if (!d.choices.empty()) {
                const auto it = std::find_if(d.choices.begin(), d.choices.end(), [&](const auto& c) { return param::toText(c) == t.values[i]; });
                x.push_back(it == d.choices.end() ? NAN : static_cast<double>(it - d.choices.begin()));
            } else {
                x.push_back(parseNumber(t.values[i]));
            }
        }
        for (const auto& c : d.choices) labels.push_back(param::toText(c));
        std::string name = d.key();
        std::replace(name.begin(), name.end(), '.', '_');
        const std::string file = "effect_" + name + ".png";
        if (Status st = plot((dir / file).string(), d.key(), x, objective, false, labels); !st) return st;
        md << "![" << d.key() << "](" << file << ")\n";
    }
    return writeFileAtomically((dir / "report.md").string(), md.str());
}

}  // namespace parallax::tune
