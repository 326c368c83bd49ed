#pragma once
/// Running matchers on stereo pairs with ground truth: the engine side of `parallax-cli eval`.
#include <string>
#include <vector>

#include "config/pipeline_config.hpp"
#include "eval/dataset.hpp"
#include "eval/metrics.hpp"

namespace parallax::pipeline {

struct EvalRow {
    std::string scene;
    std::string group;
    std::string matcher;
    int minDisparity = 0, numDisparities = 0;
    double ms = 0;  ///< matching time of this pair, median of the runs
    eval::Metrics metrics;
};

struct EvalPair {
    std::string name, group, left, right, groundTruth, mask;
    double scale = 0;
};

/// Matches one rectified pair with `config` (images read as grey) and scores it. `runs` > 1 repeats
/// the matching for a steadier time.
Result<EvalRow> evaluatePair(const EvalPair& pair, const config::PipelineConfig& config, int runs = 1);

/// Every scene of a dataset with every matcher in `matchers` ("sad", "census", "bm", "sgbm"); each
/// scene's disparity range replaces stereo.min_disparity / stereo.num_disparities.
Result<std::vector<EvalRow>> evaluateDataset(const eval::Dataset& dataset, const config::PipelineConfig& config,
                                             const std::vector<std::string>& matchers, int runs = 1);

}  // namespace parallax::pipeline
