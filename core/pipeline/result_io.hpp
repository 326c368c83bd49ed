#pragma once
/// A frame's results on disk: the JSON line of obstacles.jsonl (run, fly --json, the GUI's frame export)
/// and the per-frame files NNNNNN_<stage>.png / .pfm.
#include <functional>
#include <string>
#include <vector>

#include "base/status.hpp"
#include "config/pipeline_config.hpp"
#include "pipeline/frame_result.hpp"

namespace parallax::pipeline {

std::string obstaclesJson(const FrameResult& r);

/// NNNNNN_left/right.png (rectified), NNNNNN_disparity.pfm (px, inf = invalid) and .png (16-bit, px * 16);
/// with saveImages also the intermediates the GUI shows (raw/filtered disparity, depth in mm, threshold,
/// labels, classes).
/// `written`, when given, receives the path of every file written.
Status writeFrameOutputs(const FrameResult& r, const std::string& dir, bool saveImages, std::vector<std::string>* written = nullptr);
/// The endings of the per-frame files after the frame's stem (NNNNNN), for tools that must recognise them.
const std::vector<std::string>& frameOutputSuffixes();

/// Processes frames [first, last] of a source with `config` and writes what `parallax-cli run --save-images`
/// writes for them (obstacles.jsonl and the per-frame files) into `dir`. The GUI's "Export processed frames".
struct FrameRangeExport {
    std::string sourceUri;
    config::PipelineConfig config;
    std::int64_t first = 0, last = 0;
    std::string dir;
    bool saveImages = true;
};
/// progress(done, total) is called after each frame; returning false cancels (what was written stays).
Status exportFrameRange(const FrameRangeExport& request, const std::function<bool(std::int64_t, std::int64_t)>& progress = {});

}  // namespace parallax::pipeline
