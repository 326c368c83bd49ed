#pragma once
/// Synthetic stereo flight: a textured ground plane, sky and obstacles (spheres, boxes, poles) at
/// known positions, approached by a forward-flying rectified stereo camera. Everything is ray cast,
/// so the ground-truth disparity is exact: d = f * B / Z for every pixel that hits a surface.
/// World frame = camera frame at t = 0: x right, y down, z forward, metres; ground at y = +height.
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "calib/calibration.hpp"

namespace parallax::sim {

enum class ObstacleKind { Sphere, Box, Pole };
const char* kindName(ObstacleKind k);

struct Obstacle {
    int id = 0;
    ObstacleKind kind = ObstacleKind::Sphere;
    cv::Vec3d center;     ///< world frame, metres
    cv::Vec3d halfSize;   ///< box: half extents; pole: (radius, half height, radius); sphere: (r, r, r)
    double albedo = 0.6;  ///< base brightness of its texture
    /// Radius of the bounding sphere, as reported in ground truth.
    double boundingRadius() const;
};

struct SceneSpec {
    int width = 320;
    int height = 240;
    double focalPx = 280.0;
    double baselineM = 0.12;
    double cameraHeightM = 1.5;  ///< above the ground
    double speedMps = 2.0;       ///< forward along +z
    double fps = 10.0;
    int frames = 40;
    std::uint32_t seed = 1;
    bool ground = true;  ///< false: obstacles float in front of the sky (for tests of the obstacle model)
};

struct Scene {
    SceneSpec spec;
    std::vector<Obstacle> obstacles;
};

/// Places obstacles deterministically from spec.seed (same seed, same scene on every machine).
Scene makeScene(const SceneSpec& spec);

/// Camera centre of the left view at time t (world frame).
cv::Vec3d cameraPosition(const SceneSpec& spec, double t);

/// Where the optical axis meets the image: its centre, ((w - 1) / 2, (h - 1) / 2).
cv::Point2d principalPoint(const SceneSpec& spec);
/// The rendered pair's calibration: already rectified, focalPx, baselineM, principalPoint.
calib::StereoCalibration calibrationOf(const SceneSpec& spec);

struct RenderedPair {
    cv::Mat left, right;  ///< CV_8UC3 BGR
    cv::Mat disparity;    ///< CV_32FC1, left view; 0 for sky (infinitely far)
    cv::Mat depth;        ///< CV_32FC1, Z in metres; +inf for sky
    cv::Mat objectId;     ///< CV_32SC1: obstacle id, 0 ground, -1 sky
};
RenderedPair renderFrame(const Scene& scene, int frameIndex);

/// What the left view of a rendered frame shows of one obstacle: the ground truth an evaluation needs to
/// judge only the obstacles a matcher could see whole (nearer obstacles occluding part of it are not flagged).
struct Silhouette {
    int pixels = 0;          ///< visible pixels; 0: out of view or hidden
    cv::Rect bbox;           ///< of the visible pixels
    bool truncated = false;  ///< touches the image border: part of it lies outside the view
    double nearestM = 0;     ///< Euclidean distance from the left camera centre of its nearest visible point
    double farthestM = 0;    ///< ... and of its farthest
    double maxDisparityPx = 0;
};
Silhouette silhouetteOf(const RenderedPair& frame, int obstacleId, const SceneSpec& spec);

/// Distance (m) along rays inside a cone around the forward axis to the nearest surface, as a range
/// sensor at the left camera centre would report; maxRange when nothing is nearer.
double coneRange(const Scene& scene, const cv::Vec3d& origin, double coneDeg, double maxRange);

}  // namespace parallax::sim
