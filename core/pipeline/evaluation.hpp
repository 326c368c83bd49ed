#pragma once
/// Running matchers on stereo pairs with ground truth: the engine side of `parallax-cli eval`.
#include <string>
#include <vector>

#include "config/pipeline_config.hpp"
#include "eval/dataset.hpp"
#include "eval/derived_truth.hpp"
#include "eval/metrics.hpp"

namespace parallax::pipeline {

/// The whole pipeline's classes and sectors against the truth derived from the ground-truth disparity.
struct TruthScores {
    eval::ClassScores classes;
    eval::SectorError sectors;
    double cameraHeightM = 0;  ///< the fitted ground plane's distance below the camera
    int planeInliers = 0;
};

struct EvalRow {
    std::string scene;
    std::string group;
    std::string matcher;
    int minDisparity = 0, numDisparities = 0;
    double ms = 0;  ///< matching time of this pair, median of the runs
    eval::Metrics metrics;
    std::optional<TruthScores> truth;  ///< for scenes with a calibration (the manifest's `calibration:`)
};

struct EvalPair {
    std::string name, group, left, right, groundTruth, mask;
    double scale = 0;
    std::string calibration;  ///< given: the whole pipeline is scored against the derived truth too
    std::string classes;      ///< given (with a calibration): the truth's classes come from this file, not the plane
};

/// Matches one rectified pair with `config` (images read as grey) and scores it. `runs` > 1 repeats
/// the matching for a steadier time. With a calibration, the pair also runs through the whole pipeline (as the
/// rectified pair it is) and its classes and sectors are scored against the truth derived from the ground truth.
/// A non-empty `imagesDir` (an existing folder) receives SCENE_MATCHER_disparity.png and SCENE_MATCHER_error.png
/// (eval::disparityErrorImage), and with a calibration SCENE_MATCHER_classes.png (eval::classErrorImage), to see where a matcher fails.
/// `warnAboutTruth`: warn (log) when the ground truth reaches beyond the search or the image's width; a caller
/// scoring one scene with several matchers asks once.
Result<EvalRow> evaluatePair(const EvalPair& pair, const config::PipelineConfig& config, int runs = 1,
                             const std::string& imagesDir = {}, bool warnAboutTruth = true);

/// Every scene of a dataset with every matcher in `matchers` ("sad", "census", "sgm", "bm", "sgbm"); each
/// scene's disparity range replaces stereo.min_disparity / stereo.num_disparities.
Result<std::vector<EvalRow>> evaluateDataset(const eval::Dataset& dataset, const config::PipelineConfig& config,
                                             const std::vector<std::string>& matchers, int runs = 1,
                                             const std::string& imagesDir = {});

}  // namespace parallax::pipeline
