#pragma once
// The sample scene's frames in memory and its calibration, for the engine and pipeline tests.
#include <vector>

#include "base/frame.hpp"
#include "calib/calibration.hpp"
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

inline calib::StereoCalibration sampleCalibration() { return sim::calibrationOf(sim::SceneSpec{}); }

}  // namespace parallax::test
