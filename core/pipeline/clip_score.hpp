#pragma once
/// Scoring a configuration on recorded clips (`parallax-cli score`, and the objective a tuner optimises): with
/// ground truth (a sim clip's ground_truth.jsonl and disparity/), obstacle recall and precision, centre and radius
/// error, time to first detection, and the sector error against the sectors the ground-truth disparity gives through
/// the same code path; on any clip, scores that need no truth: disparity density, temporal stability of the sectors
/// and of the obstacle set, and the road profile's residual. What each rewards and how it can be fooled: docs/tuning.md.
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "base/status.hpp"
#include "config/pipeline_config.hpp"
#include "pipeline/frame_result.hpp"

namespace parallax::pipeline {

/// One entry of a clips manifest (YAML: `clips: [{source, weight, calibration, self_mask}]`, paths relative to the
/// manifest).
struct ClipEntry {
    std::string source;       ///< any source URI; sample:REL is resolved against the manifest's folder
    double weight = 1.0;
    std::string calibration;  ///< as --calibration; empty: the source's own
    std::string selfMask;     ///< as --self-mask; empty: the calibration's own
};
Result<std::vector<ClipEntry>> loadClipManifest(const std::string& path);

struct ClipScore {
    std::string source;
    double weight = 1.0;
    int frames = 0;
    // With ground truth (hasTruth); NaN where a ratio has no denominator.
    bool hasTruth = false;
    int toFind = 0, found = 0, detections = 0, falseDetections = 0;
    double recall = NAN, precision = NAN;
    double centreErrorMedian = NAN, radiusErrorMedian = NAN;  ///< shares of the range
    double firstDetectionMedianS = NAN, firstDetectionMaxS = NAN;
    int neverFound = 0;
    double sectorErrorMedianM = NAN, sectorErrorP95M = NAN;
    double sectorMissedShare = NAN;   ///< of the truth's blocked sector readings, reported free: the crash-makers
    double sectorUnknownShare = NAN;  ///< of the truth's known sector readings, reported unknown
    // Without ground truth.
    double density = NAN;              ///< valid share of the filtered disparity
    double leftRightConsistency = NAN; ///< share of the matcher's left disparities the right view's (mirrored pair) agrees with, 1 px
    double sectorChangeM = NAN;        ///< mean |change| of a sector's distance between frames, after the camera's motion
    double sectorFlipShare = NAN;      ///< share of sector readings that flip between blocked and free from the frame before
    double obstacleCountChange = NAN;  ///< mean |change| of the number of sphere obstacles between frames
    double roadResidualPx = NAN;       ///< median |d - profile| over the pixels classed road
    double roadFoundShare = NAN;       ///< frames with a road profile
    // Cost.
    double framesPerSecond = NAN;  ///< of the processing alone (sum of the stage times), this machine
    double matchMs = NAN;          ///< mean matcher time per frame
};

/// Runs every frame of the clip through the pipeline with `config` and, with ground truth, a second pipeline on the
/// true disparity with `truthConfig` (default: `config`). A tuner passes its base config there, so that the keys it
/// varies cannot change the truth they are judged against (ground off, a shorter z_f, larger minimum sizes would
/// otherwise empty both). progress(done, total) after each frame.
/// withLeftRight: also the left-right consistency, which runs the matcher a second time per frame (the tuner asks for
/// it only for the unsupervised objective). cancelled, checked before each frame, ends the scoring with the error
/// kScoreCancelled (the desk stops a search or comparison this way within a frame).
inline constexpr const char* kScoreCancelled = "scoring cancelled";
Result<ClipScore> scoreClip(const ClipEntry& clip, const config::PipelineConfig& config,
                            const std::function<void(int, int)>& progress = {}, const config::PipelineConfig* truthConfig = nullptr,
                            bool withLeftRight = true, const std::function<bool()>& cancelled = {});

/// Frame `index` of a recorded clip through a fresh pipeline with `config`, on its own (no temporal confirmation:
/// what this one frame gives), with the clip's sensor inputs at its time. The desk's A/B comparison runs the same frame
/// this way under two configurations, so that neither carries history the other lacks.
Result<FrameResult> processClipFrame(const ClipEntry& clip, std::int64_t index, const config::PipelineConfig& config);

/// The weighted mean of each score over the clips (a score missing from a clip leaves it out of that mean).
ClipScore meanScore(const std::vector<ClipScore>& clips);

}  // namespace parallax::pipeline
