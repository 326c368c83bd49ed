#pragma once
// The sample scene's frames in memory and its calibration, for the engine and pipeline tests; how a pipeline's
// classes compare with a rendered frame's truth classes.
#include <vector>

#include "base/frame.hpp"
#include "calib/calibration.hpp"
#include "ground/ground.hpp"
#include "pipeline/pipeline.hpp"
#include "sim/clip.hpp"
#include "sim/scene.hpp"

namespace parallax::test {

inline std::vector<StereoFrame> renderedFrames(int n) {
    sim::SceneSpec spec;
    spec.frames = n;
    const sim::Scene scene = sim::makeScene(spec);
    std::vector<StereoFrame> frames;
    for (int i = 0; i < n; ++i) {
        const sim::RenderedPair r = sim::renderFrame(scene, i);
        frames.push_back({r.left, r.right, 0.0, i});
    }
    return frames;
}

/// Of the true ground pixels with a valid disparity nearer than ground.farthest_m (disparity >= tOf), how many the
/// pipeline classed road; of the true obstacle pixels, how many obstacle; summed over the frames added. The shares
/// are over what the matcher matched, so a sparser matcher skips the harder pixels; the recalls are over every true
/// pixel (unmatched ones count as missed, as `eval`'s recall does), for comparing matchers.
struct ClassShares {
    double ground = 0, groundRoad = 0, obstacle = 0, obstacleObstacle = 0;
    double allGround = 0, allObstacle = 0;  ///< with or without a disparity
    void add(const sim::RenderedPair& truth, const pipeline::FrameResult& result, double tOf) {
        for (int y = 0; y < truth.disparity.rows; ++y)
            for (int x = 0; x < truth.disparity.cols; ++x) {
                if (!(truth.disparity.at<float>(y, x) >= tOf)) continue;
                const int kind = truth.truthClass.at<std::uint8_t>(y, x);
                allGround += kind == sim::kTruthGround;
                allObstacle += kind == sim::kTruthObstacle;
                if (!result.disparity.valid.at<std::uint8_t>(y, x)) continue;
                const int c = result.classes.at<std::uint8_t>(y, x);
                switch (kind) {
                    case sim::kTruthGround: ++ground, groundRoad += c == ground::kRoad; break;
                    case sim::kTruthObstacle: ++obstacle, obstacleObstacle += c == ground::kObstacle; break;
                    default: break;
                }
            }
    }
    double groundAsRoad() const { return ground > 0 ? groundRoad / ground : 0; }
    double obstacleAsObstacle() const { return obstacle > 0 ? obstacleObstacle / obstacle : 0; }
    double groundRecall() const { return allGround > 0 ? groundRoad / allGround : 0; }
    double obstacleRecall() const { return allObstacle > 0 ? obstacleObstacle / allObstacle : 0; }
};

inline calib::StereoCalibration sampleCalibration() { return sim::calibrationOf(sim::SceneSpec{}); }

}  // namespace parallax::test
