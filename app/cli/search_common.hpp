#pragma once
/// What `tune` and `sweep` share on the command line (defined in cmd_tune.cpp).
#include <string>
#include <vector>

#include "base/status.hpp"
#include "pipeline/clip_score.hpp"
#include "tune/tuner.hpp"

namespace parallax::cli {

/// What tune and sweep plan read: the space file and the clips manifest (errors name the file).
struct SearchInputs {
    tune::SearchSpace space;
    std::vector<pipeline::ClipEntry> clips;
};
Result<SearchInputs> loadSearchInputs(const std::string& spacePath, const std::string& clipsPath);
/// "objective NAME: base B, best X (trial K), P % lower" and each key's base -> best value, on stdout.
void printSearchSummary(const tune::SearchSpace& space, tune::Objective objective, const tune::TuneResult& result);

}  // namespace parallax::cli
