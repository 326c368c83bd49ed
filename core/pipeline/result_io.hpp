#pragma once
/// A frame's results on disk: the JSON line of obstacles.jsonl (run, fly --json, the GUI's frame export)
/// and the per-frame files NNNNNN_<stage>.png / .pfm.
#include <string>

#include "base/status.hpp"
#include "pipeline/frame_result.hpp"

namespace parallax::pipeline {

std::string obstaclesJson(const FrameResult& r);

/// NNNNNN_left/right.png (rectified), NNNNNN_disparity.pfm (px, inf = invalid) and .png (16-bit, px * 16);
/// with saveImages also the intermediates the GUI shows (raw/filtered disparity, depth in mm, threshold,
/// labels, classes).
Status writeFrameOutputs(const FrameResult& r, const std::string& dir, bool saveImages);

}  // namespace parallax::pipeline
