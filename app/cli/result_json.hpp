#pragma once
/// One frame's obstacles as the JSON line of obstacles.jsonl (run) and of fly's --json output.
#include <string>

#include "pipeline/frame_result.hpp"

namespace parallax::cli {

std::string obstaclesJson(const pipeline::FrameResult& r);

}  // namespace parallax::cli
