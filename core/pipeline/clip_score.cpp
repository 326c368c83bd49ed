#include "pipeline/clip_score.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <yaml-cpp/yaml.h>

#include "base/percentiles.hpp"
#include "base/pfm.hpp"
#include "capture/sensor_tracks.hpp"
#include "capture/source_uri.hpp"
#include "config/yaml_strict.hpp"
#include "eval/metrics.hpp"
#include "eval/obstacle_score.hpp"
#include "param/value.hpp"
#include "pipeline/pipeline.hpp"
#include "pipeline/sources.hpp"

namespace parallax::pipeline {
namespace {

namespace fs = std::filesystem;

/// ground_truth.jsonl: one line per frame.
Result<std::vector<std::vector<eval::TrueObstacle>>> readTruth(const std::string& path) {
    std::ifstream in(path);
    if (!in) return Status::error(path + ": cannot read");
    std::vector<std::vector<eval::TrueObstacle>> frames;
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
        if (line.empty()) continue;
        try {
            const auto j = nlohmann::json::parse(line);
            const auto index = j.at("frame").get<std::size_t>();
            if (index >= frames.size()) frames.resize(index + 1);
            for (const auto& o : j.at("obstacles")) {
                // Walls, facades and pavements (generator version 4) are no spheres: only objects are scored.
                if (o.value("role", std::string("object")) != "object") continue;
                eval::TrueObstacle t;
                t.id = o.at("id").get<int>();
                const auto c = o.at("center_m");
                t.centerM = {c.at(0).get<double>(), c.at(1).get<double>(), c.at(2).get<double>()};
                t.radiusM = o.at("radius_m").get<double>();
                const int pixels = o.value("pixels", 0);
                if (pixels > 0) {
                    t.farthestM = o.at("farthest_m").get<double>();
                    t.seenWhole = !o.at("truncated").get<bool>() && o.at("bbox").at(2).get<int>() >= eval::kMinWidthPx;
                }
                frames[index].push_back(t);
            }
        } catch (const nlohmann::json::exception& e) {
            return Status::error(path + ":" + std::to_string(number) + ": " + e.what());
        }
    }
    return frames;
}

double ratio(int num, int den) { return den > 0 ? static_cast<double>(num) / den : NAN; }

}  // namespace

Result<std::vector<ClipEntry>> loadClipManifest(const std::string& path) {
    auto loaded = yaml::loadSingleDocumentFile(path, "clips manifest");
    if (!loaded) return loaded.status();
    const YAML::Node root = *loaded;
    const YAML::Node clips = root.IsMap() ? root["clips"] : YAML::Node();
    if (!clips || !clips.IsSequence() || clips.size() == 0) return Status::error(path + ": expected a non-empty list `clips:`");
    const fs::path base = fs::absolute(fs::path(path)).parent_path();
    auto resolve = [&](const std::string& p) { return fs::path(p).is_absolute() ? p : (base / p).lexically_normal().string(); };
    std::vector<ClipEntry> out;
    for (std::size_t i = 0; i < clips.size(); ++i) {
        const YAML::Node c = clips[i];
        const auto at = [&](const YAML::Mark& mark) { return yaml::placeIn(path, mark) + ": clips[" + std::to_string(i) + "]"; };
        const std::string where = at(c.Mark());
        if (!c.IsMap()) return Status::error(where + ": expected a mapping with `source:`");
        static const std::vector<std::string> kKeys = {"source", "weight", "calibration", "self_mask"};
        for (const auto& kv : c) {
            if (!kv.first.IsScalar()) return Status::error(at(kv.first.Mark()) + ": a key must be a name");
            const std::string key = kv.first.Scalar();
            if (std::find(kKeys.begin(), kKeys.end(), key) == kKeys.end()) {
                const std::string near = param::nearest(key, kKeys);
                return Status::error(at(kv.first.Mark()) + ": unknown key `" + key + "`" +
                                     (near.empty() ? "" : " (did you mean `" + near + "`?)"));
            }
        }
        if (!c["source"]) return Status::error(where + ": needs `source:`");
        ClipEntry e;
        try {
            e.source = c["source"].as<std::string>();
            if (c["weight"]) e.weight = c["weight"].as<double>();
            if (c["calibration"]) e.calibration = resolve(c["calibration"].as<std::string>());
            if (c["self_mask"]) e.selfMask = resolve(c["self_mask"].as<std::string>());
            if (!e.selfMask.empty() && !fs::exists(e.selfMask)) return Status::error(where + ": self_mask " + e.selfMask + " does not exist");
        } catch (const YAML::Exception& ex) {
            return Status::error(where + ": " + ex.what());
        }
        if (!(e.weight > 0) || !std::isfinite(e.weight)) return Status::error(where + ": weight must be a positive number");
        // Relative paths are the manifest's: sample:flights/a, seq:l,r, pair:l,r, video:, ?calibration=, ?timestamps=,
        // ?self_mask=.
        e.source = capture::withPathsFrom(e.source, base.string());
        out.push_back(std::move(e));
    }
    return out;
}

namespace {

/// The frame's matcher run once more on the mirrored pair gives the right view's disparity; the raw left disparity
/// checked against it (eval::leftRightConsistency, 1 px).
Status addLeftRightConsistency(const Snapshot& snapshot, const FrameResult& r, eval::LeftRightConsistency& total) {
    stereo::Matcher* matcher = r.matcherMode == MatcherMode::Fast && snapshot.fastMatcher ? snapshot.fastMatcher.get() : snapshot.matcher.get();
    if (!matcher || r.rawDisparity.disparity16.empty()) return Status::ok();
    cv::Mat mirroredLeft, mirroredRight;
    cv::flip(r.rightGray, mirroredLeft, 1);
    cv::flip(r.leftGray, mirroredRight, 1);
    stereo::DisparityMap mirrored;
    if (Status s = matcher->compute(mirroredLeft, mirroredRight, mirrored); !s) return s;
    const eval::LeftRightConsistency frame = eval::leftRightConsistency(r.rawDisparity.toFloat(), mirrored.toFloat());
    total.checked += frame.checked;
    total.consistent += frame.consistent;
    return Status::ok();
}

}  // namespace

Result<ClipScore> scoreClip(const ClipEntry& clip, const config::PipelineConfig& config, const std::function<void(int, int)>& progress,
                            const config::PipelineConfig* truthConfig, bool withLeftRight, const std::function<bool()>& cancelled) {
    auto opened = openAnySource(clip.source, clip.calibration, {}, clip.selfMask);
    if (!opened) return opened.status();
    auto tracks = !opened->clipDir.empty() ? capture::SensorTracks::fromClip(opened->clipDir) : Result<capture::SensorTracks>(capture::SensorTracks{});
    if (!tracks) return tracks.status();
    Pipeline pipe, truthPipe;
    if (Status s = pipe.configure(config, opened->calibration); !s) return Status::error(clip.source + ": " + s.message());
    ClipScore score;
    score.source = clip.source;
    score.weight = clip.weight;
    std::vector<std::vector<eval::TrueObstacle>> truth;
    const fs::path truthFile = opened->clipDir.empty() ? fs::path() : fs::path(opened->clipDir) / "ground_truth.jsonl";
    if (!truthFile.empty() && fs::exists(truthFile) && fs::is_directory(fs::path(opened->clipDir) / "disparity")) {
        auto t = readTruth(truthFile.string());
        if (!t) return t.status();
        truth = std::move(*t);
        score.hasTruth = true;
        if (Status s = truthPipe.configure(truthConfig ? *truthConfig : config, opened->calibration); !s)
            return Status::error(clip.source + ": " + s.message());
    }

    eval::FirstDetections first;
    eval::SectorComparison sectors;
    Percentiles centre, radius, density, sectorChange, countChange, roadResidual;
    eval::LeftRightConsistency leftRight;
    int flips = 0, flipCompared = 0, roadFound = 0;
    double processingMs = 0, matchMs = 0;
    std::optional<FrameResult> previous;
    const std::int64_t total = opened->source->info().frameCount;
    while (true) {
        if (cancelled && cancelled()) return Status::error(kScoreCancelled);
        auto f = opened->source->read();
        if (!f) return f.status();
        if (!f->has_value()) break;
        const StereoFrame& frame = **f;
        const SensorInputs inputs = sensorInputsAt(*tracks, frame.timestampS);
        auto r = pipe.process(frame, inputs);
        if (!r) return r.status();
        ++score.frames;
        processingMs += r->totalMs;
        for (const auto& st : r->stageTimes)
            if (st.stage == Stage::Match) matchMs += st.ms;
        density.add(static_cast<double>(cv::countNonZero(r->disparity.valid)) / static_cast<double>(r->disparity.valid.total()));
        if (withLeftRight)
            if (Status s = addLeftRightConsistency(*pipe.snapshot(), *r, leftRight); !s) return Status::error(clip.source + ": " + s.message());

        if (score.hasTruth && static_cast<std::size_t>(frame.index) < truth.size()) {
            std::vector<eval::Detection> found;
            for (const auto& o : r->obstacles) found.push_back({o.centerM, o.radiusM});
            const eval::FrameMatch m = eval::matchFrame(truth[static_cast<std::size_t>(frame.index)], found, r->lookaheadM);
            score.toFind += m.toFind;
            score.found += m.found;
            score.detections += m.detections;
            score.falseDetections += m.falseDetections;
            for (double v : m.centreErrorShare) centre.add(v);
            for (double v : m.radiusErrorShare) radius.add(v);
            first.add(m, frame.timestampS);
            // The truth's sectors: its disparity through the same path (filters, ground, regions, confirmation).
            char name[32];
            std::snprintf(name, sizeof name, "%06lld.pfm", static_cast<long long>(frame.index));
            auto gt = readPfm((fs::path(opened->clipDir) / "disparity" / name).string());
            if (!gt) return gt.status();
            auto matched = truthPipe.match(frame, inputs, &*gt);
            if (!matched) return matched.status();
            auto t = truthPipe.finish(std::move(*matched));
            if (!t) return t.status();
            if (t->regions) {  // a matcher config without the ground path tells the flight controller nothing: all unknown
                ground::SectorsCm none;
                none.fill(ground::kSectorUnknown);
                sectors.add(r->regions ? r->regions->sectorsCm : none, t->regions->sectorsCm, t->regions->maxDistanceCm);
            }
        }

        if (r->roadProfile) {
            ++roadFound;
            Percentiles residual;
            for (int y = 0; y < r->classes.rows; y += 2) {
                const auto* cls = r->classes.ptr<std::uint8_t>(y);
                const auto* d16 = r->disparity.disparity16.ptr<std::int16_t>(y);
                const auto* ok = r->disparity.valid.ptr<std::uint8_t>(y);
                for (int x = 0; x < r->classes.cols; x += 2)
                    if (cls[x] == 1 && ok[x]) residual.add(std::abs(d16[x] / 16.0 - r->roadProfile->at(y, x)));
            }
            if (residual.count() > 0) roadResidual.add(residual.median());
        }
        if (previous && r->regions && previous->regions) {
            const double dt = r->timestampS - previous->timestampS;
            if (dt > 0 && dt <= 1.0) {
                const auto& a = previous->regions->sectorsCm;
                const auto& b = r->regions->sectorsCm;
                const std::uint16_t maxCm = r->regions->maxDistanceCm;
                for (std::size_t s = 0; s < b.size(); ++s) {
                    if (a[s] == 0xFFFF || b[s] == 0xFFFF) continue;
                    ++flipCompared;
                    const bool wasBlocked = a[s] <= maxCm, isBlocked = b[s] <= maxCm;
                    flips += wasBlocked != isBlocked;
                    if (wasBlocked && isBlocked) {
                        // Flying forward at v, an obstacle at bearing th comes v * dt * cos(th) nearer.
                        const double bearing = static_cast<double>(s) * 5.0 * CV_PI / 180.0;
                        const double expectedM = a[s] / 100.0 - r->speedMps * dt * std::cos(bearing);
                        sectorChange.add(std::abs(b[s] / 100.0 - expectedM));
                    }
                }
                countChange.add(std::abs(static_cast<double>(r->obstacles.size()) - static_cast<double>(previous->obstacles.size())));
            }
        }
        previous = std::move(*r);
        if (progress) progress(score.frames, static_cast<int>(total));
    }
    if (score.frames == 0) return Status::error(clip.source + ": no frames");
    score.recall = ratio(score.found, score.toFind);
    score.precision = score.hasTruth ? ratio(score.detections - score.falseDetections, score.detections) : NAN;
    score.centreErrorMedian = centre.median();
    score.radiusErrorMedian = radius.median();
    const Percentiles delays = first.delaysS();
    score.firstDetectionMedianS = delays.median();
    score.firstDetectionMaxS = delays.percentile(100);
    score.neverFound = first.neverFound();
    if (score.hasTruth) {
        score.sectorErrorMedianM = sectors.errorM.median();
        score.sectorErrorP95M = sectors.errorM.percentile(95);
        score.sectorMissedShare = sectors.missedShare();
        score.sectorUnknownShare = ratio(sectors.unknown, sectors.covered);
    }
    score.density = density.mean();
    score.leftRightConsistency = leftRight.rate();
    score.sectorChangeM = sectorChange.mean();
    score.sectorFlipShare = ratio(flips, flipCompared);
    score.obstacleCountChange = countChange.mean();
    score.roadResidualPx = roadResidual.median();
    score.roadFoundShare = ratio(roadFound, score.frames);
    score.framesPerSecond = processingMs > 0 ? 1000.0 * score.frames / processingMs : NAN;
    score.matchMs = matchMs / score.frames;
    return score;
}

Result<FrameResult> processClipFrame(const ClipEntry& clip, std::int64_t index, const config::PipelineConfig& config) {
    auto opened = openAnySource(clip.source, clip.calibration, {}, clip.selfMask);
    if (!opened) return opened.status();
    if (index < 0 || (opened->source->info().frameCount > 0 && index >= opened->source->info().frameCount))
        return Status::error(clip.source + ": no frame " + std::to_string(index));
    if (index > 0)
        if (Status s = opened->source->seek(index); !s) return Status::error(clip.source + ": " + s.message());
    auto frame = opened->source->read();
    if (!frame) return frame.status();
    if (!frame->has_value()) return Status::error(clip.source + ": no frame " + std::to_string(index));
    auto tracks = !opened->clipDir.empty() ? capture::SensorTracks::fromClip(opened->clipDir) : Result<capture::SensorTracks>(capture::SensorTracks{});
    if (!tracks) return tracks.status();
    Pipeline pipe;
    pipe.setSingleFrameSource(true);
    if (Status s = pipe.configure(config, opened->calibration); !s) return Status::error(clip.source + ": " + s.message());
    return pipe.process(**frame, sensorInputsAt(*tracks, (*frame)->timestampS));
}

ClipScore meanScore(const std::vector<ClipScore>& clips) {
    ClipScore mean;
    mean.source = "mean";
    mean.weight = 0;
    auto average = [&](auto member) {
        double sum = 0, weights = 0;
        for (const auto& c : clips)
            if (std::isfinite(c.*member)) {
                sum += c.weight * (c.*member);
                weights += c.weight;
            }
        mean.*member = weights > 0 ? sum / weights : NAN;
    };
    for (auto m : {&ClipScore::recall, &ClipScore::precision, &ClipScore::centreErrorMedian, &ClipScore::radiusErrorMedian,
                   &ClipScore::firstDetectionMedianS, &ClipScore::firstDetectionMaxS, &ClipScore::sectorErrorMedianM,
                   &ClipScore::sectorErrorP95M, &ClipScore::sectorMissedShare, &ClipScore::sectorUnknownShare, &ClipScore::density, &ClipScore::leftRightConsistency,
                   &ClipScore::sectorChangeM, &ClipScore::sectorFlipShare, &ClipScore::obstacleCountChange, &ClipScore::roadResidualPx,
                   &ClipScore::roadFoundShare, &ClipScore::framesPerSecond, &ClipScore::matchMs})
        average(m);
    for (const auto& c : clips) {
        mean.weight += c.weight;
        mean.frames += c.frames;
        mean.hasTruth = mean.hasTruth || c.hasTruth;
        mean.toFind += c.toFind;
        mean.found += c.found;
        mean.detections += c.detections;
        mean.falseDetections += c.falseDetections;
        mean.neverFound += c.neverFound;
    }
    return mean;
}

}  // namespace parallax::pipeline
