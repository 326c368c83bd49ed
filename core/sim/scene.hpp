#pragma once
/// Synthetic stereo flight: a textured ground plane, sky and obstacles (spheres, boxes, poles, wires, branches) at
/// known positions, approached by a forward-flying rectified stereo camera, in one of four scenes (an open
/// field, a street, a room, a forest trail). Everything is ray cast, so the ground-truth disparity is exact: d = f * B / Z for
/// every pixel that hits a surface. What a real camera adds (noise, gain mismatch, vignetting, motion blur, a
/// swaying attitude) is opt-in through CameraEffects; the defaults render the ideal camera.
/// World frame = camera frame at t = 0 with a level camera: x right, y down, z forward, metres; ground at y = +height.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>

#include "calib/calibration.hpp"

namespace parallax::sim {

/// Wire: a cylinder across the view (along x, or turned by its slopeDeg and yawDeg), e.g. a power line or a stay
/// cable; the thinnest obstacle there is. Branch: the same turned cylinder, a tree's branch (bark, not metal).
enum class ObstacleKind { Sphere, Box, Pole, Wire, Branch };
const char* kindName(ObstacleKind k);

/// What a surface is to the collision paths; the per-pixel truth classes derive from it.
enum class SurfaceRole {
    Object,     ///< a free-standing obstacle (ball, box, car, pole, wire): what the sphere model must report
    Structure,  ///< walls, facades, ceilings: obstacles, but not compact objects (no sphere fits them)
    Ground,     ///< pavements and kerb tops: walkable surfaces a little above the ground plane (class ground)
};
const char* roleName(SurfaceRole r);

struct Obstacle {
    int id = 0;
    ObstacleKind kind = ObstacleKind::Sphere;
    SurfaceRole role = SurfaceRole::Object;
    cv::Vec3d center;     ///< world frame, metres
    cv::Vec3d halfSize;   ///< box: half extents; pole: (radius, half height, radius); wire, branch: (half length, r, r); sphere: (r, r, r)
    /// Wire, branch: its slope, turned about the forward axis (z) from the horizontal, right (+x) end down for a
    /// positive angle; a stay cable runs steeply, a power line level (0, as the street has it).
    double slopeDeg = 0;
    /// Wire, branch: then turned about the vertical axis, the right end away from the camera for a positive angle:
    /// 0 runs across the view, 90 along the flight path (pointing at the camera).
    double yawDeg = 0;
    double albedo = 0.6;  ///< base brightness of its texture
    /// Brightness = albedo * (textureBase + textureAmplitude * noise): a low amplitude is a low-texture wall.
    double textureBase = 0.3;
    double textureAmplitude = 0.7;
    /// Radius of the bounding sphere, as reported in ground truth.
    double boundingRadius() const;
};

/// The scenes the generator builds. Field is the sample as it always was: obstacles on a flat, textured field.
enum class SceneKind {
    Field,
    Street,  ///< asphalt lane between kerbs and pavements, parked cars, lamp posts, facades, an overhead wire
    Room,    ///< floor, low-texture walls and ceiling, a mattress, a table, a ball, a thin floor lamp
    Forest,  ///< a trail between bare trees: trunks, branches at every angle, one branch across the trail at flight level
};
inline constexpr SceneKind kSceneKinds[] = {SceneKind::Field, SceneKind::Street, SceneKind::Room, SceneKind::Forest};
const char* sceneKindName(SceneKind k);
std::optional<SceneKind> sceneKindFromName(std::string_view name);

/// What a real camera adds to the ideal image. The defaults are the ideal camera (images exactly as without it).
struct CameraEffects {
    double noiseSigma = 0;     ///< Gaussian sensor noise, grey levels (8 bit), independent per view, pixel and channel
    double rightGain = 1.0;    ///< right view's exposure relative to the left's (a gain and exposure mismatch)
    double rightOffset = 0;    ///< ... and its black level offset, grey levels
    double vignetting = 0;     ///< share of brightness lost in the image corners (radial, quadratic), 0..0.9
    double exposureS = 0;      ///< shutter time: the image integrates the camera's motion (motion blur) over it
    double pitchDeg = 0;       ///< attitude sway: nose-down pitch oscillating with this amplitude (0.4 Hz) ...
    double rollDeg = 0;        ///< ... and roll with this one (0.27 Hz): the pair stays rectified, the world tilts
    bool operator==(const CameraEffects&) const = default;
    /// A small drone camera: noise 2 grey levels, right view 8 % brighter and 4 levels darker in black, 35 %
    /// vignetting, 8 ms exposure, pitch sway 4 deg and roll 3 deg.
    static CameraEffects realistic();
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
    SceneKind scene = SceneKind::Field;
    CameraEffects camera;
};

struct Scene {
    SceneSpec spec;
    std::vector<Obstacle> obstacles;
};

/// Places obstacles deterministically from spec.seed (same seed, same scene on every machine).
Scene makeScene(const SceneSpec& spec);

/// Camera centre of the left view at time t (world frame).
cv::Vec3d cameraPosition(const SceneSpec& spec, double t);

/// The left camera's pose at time t: its centre and the rotation from camera to world (identity when level).
struct CameraPose {
    cv::Vec3d position;
    cv::Matx33d rotation = cv::Matx33d::eye();
    double pitchDeg = 0, rollDeg = 0;  ///< the attitude the rotation is made of (nose down, right side down positive)
    /// A world point in the left rectified camera frame, as ground truth reports positions.
    cv::Vec3d toCamera(const cv::Vec3d& world) const;
};
CameraPose cameraPose(const SceneSpec& spec, double t);

/// Where the optical axis meets the image: its centre, ((w - 1) / 2, (h - 1) / 2).
cv::Point2d principalPoint(const SceneSpec& spec);
/// The rendered pair's calibration: already rectified, focalPx, baselineM, principalPoint.
calib::StereoCalibration calibrationOf(const SceneSpec& spec);

/// Per-pixel truth classes (the values of ground::Class, written to a clip's classes/*.png).
enum TruthClass : std::uint8_t { kTruthSky = 0, kTruthGround = 1, kTruthObstacle = 2 };

struct RenderedPair {
    cv::Mat left, right;  ///< CV_8UC3 BGR
    cv::Mat disparity;    ///< CV_32FC1, left view; 0 for sky (infinitely far)
    cv::Mat depth;        ///< CV_32FC1, Z in metres; +inf for sky
    cv::Mat objectId;     ///< CV_32SC1: obstacle id, 0 ground, -1 sky
    cv::Mat truthClass;   ///< CV_8UC1 TruthClass: ground plane and SurfaceRole::Ground ground, other surfaces obstacle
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
/// The same for a camera with an attitude: the cone follows the camera's optical axis.
double coneRange(const Scene& scene, const CameraPose& pose, double coneDeg, double maxRange);

}  // namespace parallax::sim
