#pragma once
/// The sphere tests' scene: a sphere and a box floating at 7 and 9 m against the sky, no ground. Header-only: the
/// test executables that use it link the simulator already.
#include "sim/scene.hpp"

namespace parallax::test {

inline sim::Scene groundlessScene() {
    sim::Scene scene;
    scene.spec.ground = false;
    scene.spec.frames = 30;
    auto add = [&](sim::ObstacleKind kind, cv::Vec3d centre, cv::Vec3d half) {
        sim::Obstacle o;
        o.id = static_cast<int>(scene.obstacles.size()) + 1;
        o.kind = kind;
        o.center = centre;
        o.halfSize = half;
        scene.obstacles.push_back(o);
    };
    add(sim::ObstacleKind::Sphere, {0.3, -0.2, 7.0}, {0.5, 0.5, 0.5});
    add(sim::ObstacleKind::Box, {-1.6, 0.3, 9.0}, {0.4, 0.5, 0.4});
    return scene;
}

}  // namespace parallax::test
