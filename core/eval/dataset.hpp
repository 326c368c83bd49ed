#pragma once
/// A dataset manifest: scenes with left/right images, ground truth, encoding scale and disparity
/// range. YAML; paths are relative to `root`, which is relative to the manifest file.
#include <string>
#include <vector>

#include "base/status.hpp"

namespace parallax::eval {

struct Scene {
    std::string name;
    std::string group;  ///< e.g. "middlebury", "kitti": quality targets are stated per group
    std::string left, right, groundTruth, mask;  ///< absolute paths after loading
    std::string calibration;  ///< optional: with it `eval` also scores the pipeline's classes and sectors (derived truth)
    std::string classes;      ///< optional, with a calibration: per-pixel truth classes (a rendered clip's classes/NNNNNN.png)
    double scale = 0;                            ///< ground-truth encoding, see readGroundTruth
    int minDisparity = 0;
    int numDisparities = 64;
};

struct Dataset {
    std::string root;
    std::vector<Scene> scenes;
};

/// rootOverride, when not empty, replaces the manifest's `root` (the same scenes in another folder).
Result<Dataset> loadDataset(const std::string& manifestPath, const std::string& rootOverride = {});

}  // namespace parallax::eval
