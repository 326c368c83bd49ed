#include "sim/scene.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <vector>

namespace parallax::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Portable PRNG (the standard distributions differ between library implementations).
class Rng {
public:
    explicit Rng(std::uint32_t seed) : m_state(seed * 747796405u + 2891336453u) {}
    double uniform(double lo, double hi) { return lo + (hi - lo) * (next() >> 8) * (1.0 / 16777216.0); }
    std::uint32_t next() {
        m_state = m_state * 747796405u + 2891336453u;  // PCG-style LCG step + xorshift output
        std::uint32_t x = m_state;
        x ^= x >> 16;
        x *= 0x7feb352d;
        x ^= x >> 15;
        x *= 0x846ca68b;
        x ^= x >> 16;
        return x;
    }

private:
    std::uint32_t m_state;
};

std::uint32_t hash3(int x, int y, int z, std::uint32_t salt) {
    std::uint32_t h = static_cast<std::uint32_t>(x) * 0x8da6b343u ^ static_cast<std::uint32_t>(y) * 0xd8163841u ^
                      static_cast<std::uint32_t>(z) * 0xcb1ab31fu ^ salt * 0x9e3779b9u;
    h ^= h >> 13;
    h *= 0x5bd1e995u;
    h ^= h >> 15;
    return h;
}

double lattice(int x, int y, int z, std::uint32_t salt) { return (hash3(x, y, z, salt) & 0xFFFFFF) * (1.0 / 16777215.0); }

double smooth(double t) { return t * t * (3 - 2 * t); }

/// Trilinear value noise in [0, 1].
double valueNoise(const cv::Vec3d& p, std::uint32_t salt) {
    const double fx = std::floor(p[0]), fy = std::floor(p[1]), fz = std::floor(p[2]);
    const int x = static_cast<int>(fx), y = static_cast<int>(fy), z = static_cast<int>(fz);
    const double tx = smooth(p[0] - fx), ty = smooth(p[1] - fy), tz = smooth(p[2] - fz);
    double c[2][2][2];
    for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j)
            for (int k = 0; k < 2; ++k) c[i][j][k] = lattice(x + i, y + j, z + k, salt);
    auto lerp = [](double a, double b, double t) { return a + (b - a) * t; };
    const double x00 = lerp(c[0][0][0], c[1][0][0], tx), x10 = lerp(c[0][1][0], c[1][1][0], tx);
    const double x01 = lerp(c[0][0][1], c[1][0][1], tx), x11 = lerp(c[0][1][1], c[1][1][1], tx);
    return lerp(lerp(x00, x10, ty), lerp(x01, x11, ty), tz);
}

/// Fractal texture: octaves from `baseFreq` cycles per metre upward.
double texture(const cv::Vec3d& p, double baseFreq, std::uint32_t salt) {
    double sum = 0, amp = 0.5, norm = 0, f = baseFreq;
    for (int o = 0; o < 5; ++o) {
        sum += amp * valueNoise(p * f, salt + static_cast<std::uint32_t>(o));
        norm += amp;
        amp *= 0.55;
        f *= 2.1;
    }
    return sum / norm;
}

struct Hit {
    double t = kInf;
    int id = -1;  ///< -1 sky, 0 ground, >0 obstacle
    cv::Vec3d normal;
};

bool hitSphere(const Obstacle& o, const cv::Vec3d& orig, const cv::Vec3d& dir, Hit& best) {
    const cv::Vec3d oc = orig - o.center;
    const double r = o.halfSize[0];
    const double b = oc.dot(dir), c = oc.dot(oc) - r * r, a = dir.dot(dir);
    const double disc = b * b - a * c;
    if (disc < 0) return false;
    const double t = (-b - std::sqrt(disc)) / a;
    if (t <= 1e-6 || t >= best.t) return false;
    best.t = t;
    best.id = o.id;
    best.normal = cv::normalize(orig + t * dir - o.center);
    return true;
}

bool hitBox(const Obstacle& o, const cv::Vec3d& orig, const cv::Vec3d& dir, Hit& best) {
    double tmin = -kInf, tmax = kInf;
    int axis = 0;
    double sign = 1;
    for (int i = 0; i < 3; ++i) {
        const double lo = o.center[i] - o.halfSize[i], hi = o.center[i] + o.halfSize[i];
        if (std::abs(dir[i]) < 1e-12) {
            if (orig[i] < lo || orig[i] > hi) return false;
            continue;
        }
        double t1 = (lo - orig[i]) / dir[i], t2 = (hi - orig[i]) / dir[i];
        double s = -1;
        if (t1 > t2) {
            std::swap(t1, t2);
            s = 1;
        }
        if (t1 > tmin) {
            tmin = t1;
            axis = i;
            sign = s;
        }
        tmax = std::min(tmax, t2);
    }
    if (tmin > tmax || tmin <= 1e-6 || tmin >= best.t) return false;
    best.t = tmin;
    best.id = o.id;
    best.normal = cv::Vec3d(0, 0, 0);
    best.normal[axis] = sign;
    return true;
}

/// Cylinder along world axis `axis` (pole: y, wire: x), its radius the half size across it, its length the one along it.
bool hitCylinder(const Obstacle& o, int axis, const cv::Vec3d& orig, const cv::Vec3d& dir, Hit& best) {
    const int i = axis == 0 ? 1 : 0, k = 2;  // the two axes across the cylinder
    const double r = o.halfSize[i];
    const double di = orig[i] - o.center[i], dk = orig[k] - o.center[k];
    const double a = dir[i] * dir[i] + dir[k] * dir[k];
    if (a < 1e-12) return false;
    const double b = di * dir[i] + dk * dir[k], c = di * di + dk * dk - r * r;
    const double disc = b * b - a * c;
    if (disc < 0) return false;
    const double t = (-b - std::sqrt(disc)) / a;
    if (t <= 1e-6 || t >= best.t) return false;
    const double along = orig[axis] + t * dir[axis];
    if (std::abs(along - o.center[axis]) > o.halfSize[axis]) return false;
    best.t = t;
    best.id = o.id;
    cv::Vec3d n(0, 0, 0);
    n[i] = di + t * dir[i];
    n[k] = dk + t * dir[k];
    best.normal = cv::normalize(n);
    return true;
}

/// What a turned cylinder's ray test needs, worked out once a frame: the rotation from the world into the cylinder's
/// own frame (along x) and the square of its bounding radius.
struct Turn {
    bool level = true;  ///< a level wire (no slope, no yaw): its rays stay bit for bit as they were
    cv::Matx33d toCylinder = cv::Matx33d::eye();
    double bound2 = 0;
};

Turn turnOf(const Obstacle& o) {
    Turn turn;
    if (o.slopeDeg == 0 && o.yawDeg == 0) return turn;
    turn.level = false;
    const double a = o.slopeDeg * CV_PI / 180.0, c = std::cos(a), s = std::sin(a);
    const cv::Matx33d toSloped(c, s, 0, -s, c, 0, 0, 0, 1);  // rotation by -slope about z
    turn.toCylinder = toSloped;
    if (o.yawDeg != 0) {
        const double b = o.yawDeg * CV_PI / 180.0, cy = std::cos(b), sy = std::sin(b);
        const cv::Matx33d unyaw(cy, 0, sy, 0, 1, 0, -sy, 0, cy);  // rotation by -yaw about y (x towards -z)
        turn.toCylinder = toSloped * unyaw;
    }
    const double bound = o.boundingRadius();
    turn.bound2 = bound * bound;
    return turn;
}

/// A wire or branch: a cylinder along x, turned by its slope about z and then by its yaw about y; the ray is turned
/// into the cylinder's own frame.
bool hitTurnedCylinder(const Obstacle& o, const Turn& turn, const cv::Vec3d& orig, const cv::Vec3d& dir, Hit& best) {
    if (turn.level) return hitCylinder(o, 0, orig, dir, best);
    // Most rays pass far from a given branch: its bounding sphere turns them away first.
    const cv::Vec3d oc = orig - o.center;
    const double b0 = oc.dot(dir);
    if (b0 * b0 - dir.dot(dir) * (oc.dot(oc) - turn.bound2) < 0) return false;
    Obstacle level = o;
    level.center = {0, 0, 0};
    level.slopeDeg = level.yawDeg = 0;
    if (!hitCylinder(level, 0, turn.toCylinder * oc, turn.toCylinder * dir, best)) return false;
    best.normal = turn.toCylinder.t() * best.normal;
    return true;
}

/// Rays cast into one scene as it is now (a test may turn a wire between frames): the turned cylinders' rotations are
/// worked out once, not for every ray.
class Tracer {
public:
    explicit Tracer(const Scene& scene) : m_scene(scene) {
        for (const Obstacle& o : scene.obstacles) m_turns.push_back(o.kind == ObstacleKind::Wire || o.kind == ObstacleKind::Branch ? turnOf(o) : Turn{});
    }

    Hit trace(const cv::Vec3d& orig, const cv::Vec3d& dir) const {
        Hit best;
        const double groundY = m_scene.spec.cameraHeightM;
        if (m_scene.spec.ground && dir[1] > 1e-9) {
            const double t = (groundY - orig[1]) / dir[1];
            if (t > 0) {
                best.t = t;
                best.id = 0;
                best.normal = {0, -1, 0};
            }
        }
        for (std::size_t i = 0; i < m_scene.obstacles.size(); ++i) {
            const Obstacle& o = m_scene.obstacles[i];
            switch (o.kind) {
                case ObstacleKind::Sphere: hitSphere(o, orig, dir, best); break;
                case ObstacleKind::Box: hitBox(o, orig, dir, best); break;
                case ObstacleKind::Pole: hitCylinder(o, 1, orig, dir, best); break;
                case ObstacleKind::Wire:
                case ObstacleKind::Branch: hitTurnedCylinder(o, m_turns[i], orig, dir, best); break;
            }
        }
        return best;
    }

private:
    const Scene& m_scene;
    std::vector<Turn> m_turns;  ///< per obstacle
};

const cv::Vec3d kLight = cv::normalize(cv::Vec3d(-0.4, -1.0, -0.5));  // towards the sun: above, left, behind

/// Linear-light colour (BGR, 0..1) of what a ray sees. View independent (Lambertian), so both
/// cameras see the same surface point with the same colour.
cv::Vec3d shade(const Scene& scene, const Hit& h, const cv::Vec3d& orig, const cv::Vec3d& dir) {
    if (h.id < 0) {
        const double up = std::clamp(-dir[1] / cv::norm(dir), 0.0, 1.0);
        // Sky: smooth gradient with faint clouds, a function of direction only (at infinity).
        const double cloud = texture(cv::normalize(dir) * 3.0, 1.0, 977);
        const double v = 0.72 + 0.2 * up + 0.08 * cloud;
        return {v * 1.0, v * 0.85, v * 0.7};
    }
    const cv::Vec3d p = orig + h.t * dir;
    const double lambert = 0.35 + 0.65 * std::max(0.0, h.normal.dot(kLight));
    if (h.id == 0) {
        const double t = texture(cv::Vec3d(p[0], 0.0, p[2]), 1.3, 11);
        const double fine = texture(cv::Vec3d(p[0], 0.0, p[2]), 7.0, 23);
        switch (scene.spec.scene) {
            case SceneKind::Field: {
                const double v = (0.25 + 0.55 * t + 0.2 * fine) * lambert;
                return {v * 0.55, v * 0.75, v * 0.6};  // greenish grass/soil
            }
            case SceneKind::Street: {  // asphalt: dark, fine grain, little large-scale structure
                const double v = (0.18 + 0.12 * t + 0.22 * fine) * lambert;
                return {v * 1.0, v * 0.97, v * 0.95};
            }
            case SceneKind::Room: {  // wooden floor: planks along z
                const double plank = texture(cv::Vec3d(p[0] * 6.0, 0.0, p[2] * 0.4), 1.0, 31);
                const double v = (0.3 + 0.25 * plank + 0.15 * fine + 0.1 * t) * lambert;
                return {v * 0.45, v * 0.62, v * 0.85};
            }
            case SceneKind::Forest: {  // leaf litter: brown, coarse and fine structure
                const double leaves = texture(cv::Vec3d(p[0], 0.0, p[2]), 4.0, 37);
                const double v = (0.2 + 0.3 * t + 0.25 * fine + 0.2 * leaves) * lambert;
                return {v * 0.35, v * 0.55, v * 0.75};
            }
        }
    }
    const Obstacle& o = scene.obstacles[static_cast<std::size_t>(h.id - 1)];
    const double t = texture(p, 3.0, 100u + static_cast<std::uint32_t>(o.id) * 7u);
    const double v = (o.textureBase + o.textureAmplitude * t) * o.albedo * lambert;
    if (o.role != SurfaceRole::Object) return {v * 0.92, v * 0.95, v * 1.0};  // concrete, plaster, paving
    const cv::Vec3d bark(v * 0.45, v * 0.6, v * 0.75);  // the forest's trunks and branches
    switch (o.kind) {
        case ObstacleKind::Sphere: return {v * 0.6, v * 0.7, v * 1.1};
        case ObstacleKind::Box: return {v * 0.7, v * 0.9, v * 1.0};
        case ObstacleKind::Pole: return scene.spec.scene == SceneKind::Forest ? bark : cv::Vec3d(v * 0.9, v * 0.9, v * 0.9);  // a trunk
        case ObstacleKind::Wire: return {v * 0.35, v * 0.35, v * 0.4};
        case ObstacleKind::Branch: return bark;
    }
    return {v, v, v};
}

}  // namespace

const char* kindName(ObstacleKind k) {
    switch (k) {
        case ObstacleKind::Sphere: return "sphere";
        case ObstacleKind::Box: return "box";
        case ObstacleKind::Pole: return "pole";
        case ObstacleKind::Wire: return "wire";
        case ObstacleKind::Branch: return "branch";
    }
    return "?";
}

const char* roleName(SurfaceRole r) {
    switch (r) {
        case SurfaceRole::Object: return "object";
        case SurfaceRole::Structure: return "structure";
        case SurfaceRole::Ground: return "ground";
    }
    return "?";
}

const char* sceneKindName(SceneKind k) {
    switch (k) {
        case SceneKind::Field: return "field";
        case SceneKind::Street: return "street";
        case SceneKind::Room: return "room";
        case SceneKind::Forest: return "forest";
    }
    return "?";
}

std::optional<SceneKind> sceneKindFromName(std::string_view name) {
    for (SceneKind k : kSceneKinds)
        if (name == sceneKindName(k)) return k;
    return std::nullopt;
}

CameraEffects CameraEffects::realistic() {
    CameraEffects e;
    e.noiseSigma = 2.0;
    e.rightGain = 1.08;
    e.rightOffset = -4.0;
    e.vignetting = 0.35;
    e.exposureS = 0.008;
    e.pitchDeg = 4.0;
    e.rollDeg = 3.0;
    return e;
}

double Obstacle::boundingRadius() const { return kind == ObstacleKind::Sphere ? halfSize[0] : cv::norm(halfSize); }

namespace {

/// How far the camera flies in the clip, and where the nearest obstacle may stand: never reached within the clip.
double nearestObstacleZ(const SceneSpec& spec) { return spec.speedMps * spec.frames / std::max(spec.fps, 1e-6) + 1.5; }

void add(Scene& scene, ObstacleKind kind, SurfaceRole role, cv::Vec3d center, cv::Vec3d halfSize, double albedo) {
    Obstacle o;
    o.id = static_cast<int>(scene.obstacles.size()) + 1;
    o.kind = kind;
    o.role = role;
    o.center = center;
    o.halfSize = halfSize;
    o.albedo = albedo;
    scene.obstacles.push_back(o);
}

/// A low-texture surface (plaster, painted wall): brightness varies by +-6 %.
void makeLowTexture(Obstacle& o) {
    o.textureBase = 0.82;
    o.textureAmplitude = 0.12;
}

/// A lane 7 m wide between 12 cm kerbs and 3 m pavements, facades 6.5 m to each side, cars parked along both
/// kerbs with gaps, lamp posts on the pavements, a power line across at 3 m and a road-works fence panel on the
/// lane that the clip ends 2.4-3.2 m before.
void buildStreet(Scene& scene, Rng& rng) {
    const SceneSpec& spec = scene.spec;
    const double h = spec.cameraHeightM, zNear = nearestObstacleZ(spec);
    const double zEnd = zNear + 70.0, zStart = -5.0, half = (zEnd - zStart) / 2, mid = (zEnd + zStart) / 2;
    add(scene, ObstacleKind::Box, SurfaceRole::Object, {rng.uniform(-0.4, 0.4), h - 1.0, zNear + rng.uniform(0.8, 1.6)},
        {1.2, 1.0, 0.05}, 0.85);  // a road-works fence panel on the flight path
    for (double side : {-1.0, 1.0}) {
        add(scene, ObstacleKind::Box, SurfaceRole::Ground, {side * 5.0, h - 0.06, mid}, {1.5, 0.06, half}, 0.75);      // pavement
        add(scene, ObstacleKind::Box, SurfaceRole::Structure, {side * 7.0, h - 6.0, mid}, {0.5, 6.0, half}, 0.7);      // facade
        for (double z = zStart + rng.uniform(0.0, 4.0); z < zEnd; z += rng.uniform(14.0, 18.0))                      // lamp posts
            add(scene, ObstacleKind::Pole, SurfaceRole::Object, {side * 4.0, h - 2.5, z}, {0.07, 2.5, 0.07}, 0.6);
        for (double z = zStart + rng.uniform(0.0, 3.0); z < zEnd; z += 4.6 + rng.uniform(0.4, 5.0)) {              // parked cars
            if (rng.uniform(0.0, 1.0) < 0.5) continue;  // a free parking place
            const double carHalfHeight = rng.uniform(0.7, 0.8);
            add(scene, ObstacleKind::Box, SurfaceRole::Object, {side * 2.5, h - carHalfHeight, z + 2.2}, {0.9, carHalfHeight, 2.2},
                rng.uniform(0.4, 0.95));
        }
    }
    add(scene, ObstacleKind::Wire, SurfaceRole::Object, {0.0, h - 3.0, zNear + rng.uniform(4.0, 9.0)}, {7.0, 0.015, 0.015}, 0.5);
}

/// A room 6 m wide and 2.8 m high with plaster walls and ceiling, the far wall about 4 m beyond the last frame,
/// a mattress on the floor, a table, a ball, a thin floor lamp and a wardrobe on the flight path.
void buildRoom(Scene& scene, Rng& rng) {
    const SceneSpec& spec = scene.spec;
    const double h = spec.cameraHeightM, zNear = nearestObstacleZ(spec);
    const double zFar = zNear + 4.0, zBack = -2.0, halfLength = (zFar - zBack) / 2 + 0.2, mid = (zFar + zBack) / 2;
    constexpr double kHalfWidth = 3.0, kHeight = 2.8, kWall = 0.1;
    add(scene, ObstacleKind::Box, SurfaceRole::Object, {rng.uniform(-0.3, 0.3), h - 0.9, zNear + rng.uniform(0.8, 1.6)},
        {0.45, 0.9, 0.3}, 0.7);  // the wardrobe on the flight path
    add(scene, ObstacleKind::Box, SurfaceRole::Structure, {-kHalfWidth - kWall, h - kHeight / 2, mid}, {kWall, kHeight / 2, halfLength}, 0.9);
    add(scene, ObstacleKind::Box, SurfaceRole::Structure, {kHalfWidth + kWall, h - kHeight / 2, mid}, {kWall, kHeight / 2, halfLength}, 0.9);
    add(scene, ObstacleKind::Box, SurfaceRole::Structure, {0.0, h - kHeight / 2, zFar + kWall}, {kHalfWidth + 2 * kWall, kHeight / 2, kWall}, 0.85);
    add(scene, ObstacleKind::Box, SurfaceRole::Structure, {0.0, h - kHeight - kWall, mid}, {kHalfWidth + 2 * kWall, kWall, halfLength}, 0.95);
    for (std::size_t i = 1; i < scene.obstacles.size(); ++i) makeLowTexture(scene.obstacles[i]);
    const double span = zNear - 1.0;  // the objects stand between the start and the end of the flight, off the path
    add(scene, ObstacleKind::Box, SurfaceRole::Object, {-2.0, h - 0.12, rng.uniform(2.0, 2.0 + span)}, {0.75, 0.12, 1.0}, 0.8);  // mattress
    add(scene, ObstacleKind::Box, SurfaceRole::Object, {2.1, h - 0.38, rng.uniform(2.0, 2.0 + span)}, {0.5, 0.38, 0.7}, 0.6);   // table
    add(scene, ObstacleKind::Sphere, SurfaceRole::Object, {rng.uniform(-1.0, -0.7), h - 0.3, rng.uniform(3.0, 3.0 + span)}, {0.3, 0.3, 0.3},
        0.9);  // ball
    add(scene, ObstacleKind::Pole, SurfaceRole::Object, {rng.uniform(0.9, 1.2), h - 0.8, rng.uniform(3.0, 3.0 + span)}, {0.025, 0.8, 0.025},
        0.5);  // floor lamp
}

/// A branch from a trunk at `base` (its foot on the trunk's axis), reaching `reach` (+1: towards +x, -1: towards -x)
/// over `lengthM`, rising by `riseDeg` away from the trunk and turned by `yawDeg` about the vertical.
void addBranch(Scene& scene, const cv::Vec3d& base, double reach, double lengthM, double riseDeg, double yawDeg, double radiusM) {
    const double slope = -reach * riseDeg, a = slope * CV_PI / 180.0, b = yawDeg * CV_PI / 180.0;
    const cv::Vec3d axis(std::cos(a) * std::cos(b), std::sin(a), std::cos(a) * std::sin(b));  // the +x end's direction
    add(scene, ObstacleKind::Branch, SurfaceRole::Object, base + reach * 0.5 * lengthM * axis, {0.5 * lengthM, radiusM, radiusM},
        0.55);
    scene.obstacles.back().slopeDeg = slope;
    scene.obstacles.back().yawDeg = yawDeg;
}

/// A trail 2.4 m wide through bare trees 2-6.5 m to each side: trunks 8 m tall, each with two to four branches
/// at 1.2-5 m that rise at 10-45 deg in any direction, those over the trail ending 1.2 m from its middle; and one
/// branch reaching across the trail at flight level, rising 10-20 deg, that the clip ends 2.0-2.5 m before.
void buildForest(Scene& scene, Rng& rng) {
    const SceneSpec& spec = scene.spec;
    const double h = spec.cameraHeightM, zNear = nearestObstacleZ(spec);
    constexpr double kTrunkHalfHeight = 4.0, kTrailHalfWidth = 1.2;
    // The branch across the trail first (the hazard the clip ends before), from a trunk just left of it.
    {
        const double trunkX = -rng.uniform(2.0, 2.5), z = zNear + rng.uniform(0.5, 1.0);
        const double rise = rng.uniform(10.0, 20.0), yaw = rng.uniform(-25.0, 25.0);
        add(scene, ObstacleKind::Pole, SurfaceRole::Object, {trunkX, h - kTrunkHalfHeight, z}, {0.18, kTrunkHalfHeight, 0.18},
            0.5);
        const double a = rise * CV_PI / 180.0, b = yaw * CV_PI / 180.0;
        // Its tip 0.8 m right of the trail's middle; below flight level at the trunk, rising to it (y = 0) at x = 0.
        const double length = (0.8 - trunkX) / (std::cos(a) * std::cos(b));
        const double baseY = -trunkX * std::tan(a) / std::cos(b);
        addBranch(scene, {trunkX, baseY, z}, 1.0, length, rise, yaw, 0.04);
    }
    for (double side : {-1.0, 1.0}) {
        for (double z = -5.0 + rng.uniform(0.0, 3.0); z < zNear + 40.0; z += rng.uniform(4.0, 9.0)) {
            // One draw a statement: the order of a call's arguments is unspecified, and the scene must not depend on it.
            const double trunkX = side * rng.uniform(2.0, 6.5);
            const double albedo = rng.uniform(0.4, 0.7), radius = rng.uniform(0.1, 0.22);
            add(scene, ObstacleKind::Pole, SurfaceRole::Object, {trunkX, h - kTrunkHalfHeight, z}, {radius, kTrunkHalfHeight, radius}, albedo);
            const int branches = 2 + static_cast<int>(rng.next() % 3);
            for (int i = 0; i < branches; ++i) {
                const bool inward = rng.uniform(0.0, 1.0) < 0.6;
                const double reach = inward ? -side : side;
                const double rise = rng.uniform(10.0, 45.0), yaw = rng.uniform(-70.0, 70.0);
                double length = rng.uniform(1.0, 2.6);
                const double alongX = std::cos(rise * CV_PI / 180.0) * std::cos(yaw * CV_PI / 180.0);
                if (inward) length = std::min(length, (std::abs(trunkX) - kTrailHalfWidth) / alongX);  // not over the trail
                const double branchRadius = rng.uniform(0.02, 0.05), height = rng.uniform(1.2, 5.0);
                addBranch(scene, {trunkX, h - height, z}, reach, length, rise, yaw, branchRadius);
            }
        }
    }
}

void buildField(Scene& scene, Rng& rng) {
    const SceneSpec& spec = scene.spec;
    const double zNear = nearestObstacleZ(spec);
    const int count = 4 + static_cast<int>(rng.next() % 3);
    const double h = spec.cameraHeightM;
    for (int i = 0; i < count; ++i) {
        for (int attempt = 0; attempt < 50; ++attempt) {
            Obstacle o;
            o.id = static_cast<int>(scene.obstacles.size()) + 1;
            o.kind = static_cast<ObstacleKind>((i + spec.seed) % 3);
            o.albedo = rng.uniform(0.5, 0.95);
            // The first obstacle sits on the flight path, so every clip approaches something.
            const double x = i == 0 ? rng.uniform(-0.6, 0.6) : rng.uniform(-4.0, 4.0);
            // ... and ends the clip within about 2 m of it, inside the default look-ahead distance.
            const double z = zNear + (i == 0 ? rng.uniform(0.8, 1.6) : rng.uniform(2.0, 16.0));
            if (o.kind == ObstacleKind::Sphere) {
                const double r = rng.uniform(0.35, 0.9);
                o.halfSize = {r, r, r};
                o.center = {x, rng.uniform(-1.0, h - r - 0.2), z};
            } else if (o.kind == ObstacleKind::Box) {
                o.halfSize = {rng.uniform(0.3, 0.8), rng.uniform(0.3, 0.9), rng.uniform(0.3, 0.8)};
                o.center = {x, h - o.halfSize[1], z};
            } else {
                const double r = rng.uniform(0.08, 0.16), half = rng.uniform(1.2, 2.2);
                o.halfSize = {r, half, r};
                o.center = {x, h - half, z};
            }
            const bool clear = std::all_of(scene.obstacles.begin(), scene.obstacles.end(), [&](const Obstacle& q) {
                const cv::Vec3d d = o.center - q.center;
                return std::hypot(d[0], d[2]) > o.boundingRadius() + q.boundingRadius() + 0.5;
            });
            if (clear) {
                scene.obstacles.push_back(o);
                break;
            }
        }
    }
}

}  // namespace

Scene makeScene(const SceneSpec& spec) {
    Scene scene;
    scene.spec = spec;
    Rng rng(spec.seed);
    switch (spec.scene) {
        case SceneKind::Field: buildField(scene, rng); break;
        case SceneKind::Street: buildStreet(scene, rng); break;
        case SceneKind::Room: buildRoom(scene, rng); break;
        case SceneKind::Forest: buildForest(scene, rng); break;
    }
    return scene;
}

cv::Vec3d cameraPosition(const SceneSpec& spec, double t) { return {0.0, 0.0, spec.speedMps * t}; }

cv::Vec3d CameraPose::toCamera(const cv::Vec3d& world) const { return rotation.t() * (world - position); }

CameraPose cameraPose(const SceneSpec& spec, double t) {
    CameraPose pose;
    pose.position = cameraPosition(spec, t);
    // An amplitude of 0 gives exactly 0 (not -0 where the sine is negative: the ground truth would print "-0.0").
    pose.pitchDeg = spec.camera.pitchDeg == 0 ? 0.0 : spec.camera.pitchDeg * std::sin(2 * CV_PI * 0.4 * t);
    pose.rollDeg = spec.camera.rollDeg == 0 ? 0.0 : spec.camera.rollDeg * std::sin(2 * CV_PI * 0.27 * t + 1.0);
    if (pose.pitchDeg == 0 && pose.rollDeg == 0) return pose;  // exactly level: the ideal camera's rays stay bit for bit as they were
    // Pitch about x (nose down tips the optical axis towards +y, the ground), after roll about the optical axis.
    const double pitch = pose.pitchDeg * CV_PI / 180.0, roll = pose.rollDeg * CV_PI / 180.0;
    const double cp = std::cos(pitch), sp = std::sin(pitch), cr = std::cos(roll), sr = std::sin(roll);
    const cv::Matx33d rx(1, 0, 0, 0, cp, sp, 0, -sp, cp);
    const cv::Matx33d rz(cr, -sr, 0, sr, cr, 0, 0, 0, 1);
    pose.rotation = rx * rz;
    return pose;
}

namespace {

/// Standard normal deviate from a pixel's hash (Box-Muller): the same noise on every machine.
double gaussian(int x, int y, int z, std::uint32_t salt) {
    const double u1 = (hash3(x, y, z, salt) + 0.5) * (1.0 / 4294967296.0);
    const double u2 = (hash3(x, y, z, salt + 0x51ed27u) + 0.5) * (1.0 / 4294967296.0);
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * CV_PI * u2);
}

}  // namespace

RenderedPair renderFrame(const Scene& scene, int frameIndex) {
    const SceneSpec& s = scene.spec;
    const CameraEffects& fx = s.camera;
    const double t = frameIndex / s.fps;
    const auto principal = principalPoint(s);  // not a structured binding: clang 14 cannot capture those in lambdas
    const double cx = principal.x, cy = principal.y;
    // Motion blur: the shutter integrates poses across the exposure; ground truth is the pose at its middle.
    const int exposures = fx.exposureS > 0 ? 5 : 1;
    std::vector<CameraPose> poses;
    for (int k = 0; k < exposures; ++k)
        poses.push_back(cameraPose(s, exposures == 1 ? t : t + fx.exposureS * (k / (exposures - 1.0) - 0.5)));
    const CameraPose& truthPose = poses[exposures / 2];  // the middle of the exposure: exactly t
    const double cornerRadius2 = cx * cx + cy * cy;
    const Tracer tracer(scene);
    RenderedPair out;
    out.left.create(s.height, s.width, CV_8UC3);
    out.right.create(s.height, s.width, CV_8UC3);
    out.disparity.create(s.height, s.width, CV_32FC1);
    out.depth.create(s.height, s.width, CV_32FC1);
    out.objectId.create(s.height, s.width, CV_32SC1);
    out.truthClass.create(s.height, s.width, CV_8UC1);
    // 2x2 supersampling for the images (less aliasing on the distant ground); ground truth at the pixel centre.
    constexpr double kOffsets[4][2] = {{-0.25, -0.25}, {0.25, -0.25}, {-0.25, 0.25}, {0.25, 0.25}};
    cv::parallel_for_(cv::Range(0, s.height), [&](const cv::Range& rows) {
        for (int v = rows.start; v < rows.end; ++v) {
            for (int u = 0; u < s.width; ++u) {
                const double vignette = 1.0 - fx.vignetting * ((u - cx) * (u - cx) + (v - cy) * (v - cy)) / cornerRadius2;
                for (int view = 0; view < 2; ++view) {
                    cv::Vec3d colour(0, 0, 0);
                    for (const CameraPose& pose : poses) {
                        const cv::Vec3d orig = view == 0 ? pose.position : pose.position + pose.rotation * cv::Vec3d(s.baselineM, 0, 0);
                        for (const auto& o : kOffsets) {
                            const cv::Vec3d dir = pose.rotation * cv::Vec3d((u + o[0] - cx) / s.focalPx, (v + o[1] - cy) / s.focalPx, 1.0);
                            colour += shade(scene, tracer.trace(orig, dir), orig, dir) * (0.25 / exposures);
                        }
                    }
                    // Vignetting and the right view's gain act on light; noise and black level on the grey levels.
                    if (fx.vignetting != 0) colour *= vignette;
                    if (view == 1 && fx.rightGain != 1.0) colour *= fx.rightGain;
                    cv::Vec3b& px = (view == 0 ? out.left : out.right).at<cv::Vec3b>(v, u);
                    for (int c = 0; c < 3; ++c) {
                        double level = std::pow(std::clamp(colour[c], 0.0, 1.0), 1.0 / 2.2) * 255.0;
                        if (view == 1) level += fx.rightOffset;
                        if (fx.noiseSigma > 0) level += fx.noiseSigma * gaussian(u, v, frameIndex * 2 + view, 7919u + static_cast<std::uint32_t>(c));
                        px[c] = static_cast<std::uint8_t>(std::lround(std::clamp(level, 0.0, 255.0)));
                    }
                }
                const cv::Vec3d dirCamera((u - cx) / s.focalPx, (v - cy) / s.focalPx, 1.0);
                const Hit h = tracer.trace(truthPose.position, truthPose.rotation * dirCamera);
                const double z = h.t * dirCamera[2];  // the rotation keeps the length: t is in units of the camera-frame ray
                out.depth.at<float>(v, u) = h.id < 0 ? std::numeric_limits<float>::infinity() : static_cast<float>(z);
                out.disparity.at<float>(v, u) = h.id < 0 ? 0.f : static_cast<float>(s.focalPx * s.baselineM / z);
                out.objectId.at<int>(v, u) = h.id;
                const bool groundLike = h.id == 0 || (h.id > 0 && scene.obstacles[static_cast<std::size_t>(h.id - 1)].role == SurfaceRole::Ground);
                out.truthClass.at<std::uint8_t>(v, u) = h.id < 0 ? kTruthSky : groundLike ? kTruthGround : kTruthObstacle;
            }
        }
    });
    return out;
}

double coneRange(const Scene& scene, const CameraPose& pose, double coneDeg, double maxRange) {
    const double half = coneDeg * CV_PI / 360.0;
    double best = maxRange;
    const Tracer tracer(scene);
    constexpr int kRings = 8, kPerRing = 24;
    for (int ring = 0; ring <= kRings; ++ring) {
        const double theta = half * ring / kRings;
        const int n = ring == 0 ? 1 : kPerRing;
        for (int k = 0; k < n; ++k) {
            const double phi = 2 * CV_PI * k / n;
            const cv::Vec3d dir = pose.rotation * cv::Vec3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
            const Hit h = tracer.trace(pose.position, dir);
            if (h.id >= 0) best = std::min(best, h.t);  // dir is unit length: t is the distance
        }
    }
    return best;
}

double coneRange(const Scene& scene, const cv::Vec3d& origin, double coneDeg, double maxRange) {
    CameraPose level;
    level.position = origin;
    return coneRange(scene, level, coneDeg, maxRange);
}

cv::Point2d principalPoint(const SceneSpec& spec) { return {(spec.width - 1) / 2.0, (spec.height - 1) / 2.0}; }

calib::StereoCalibration calibrationOf(const SceneSpec& spec) {
    const cv::Point2d c = principalPoint(spec);
    return calib::rectifiedCalibration({spec.width, spec.height}, spec.focalPx, spec.baselineM, c.x, c.y);
}

Silhouette silhouetteOf(const RenderedPair& frame, int obstacleId, const SceneSpec& spec) {
    Silhouette s;
    const auto [cx, cy] = principalPoint(spec);
    int x0 = INT_MAX, y0 = INT_MAX, x1 = INT_MIN, y1 = INT_MIN;
    s.nearestM = HUGE_VAL;
    for (int y = 0; y < frame.objectId.rows; ++y) {
        const int* id = frame.objectId.ptr<int>(y);
        for (int x = 0; x < frame.objectId.cols; ++x) {
            if (id[x] != obstacleId) continue;
            ++s.pixels;
            x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
            const double z = frame.depth.at<float>(y, x);
            const double d = z * std::hypot((x - cx) / spec.focalPx, (y - cy) / spec.focalPx, 1.0);
            s.nearestM = std::min(s.nearestM, d);
            s.farthestM = std::max(s.farthestM, d);
            s.maxDisparityPx = std::max(s.maxDisparityPx, static_cast<double>(frame.disparity.at<float>(y, x)));
        }
    }
    if (s.pixels == 0) return Silhouette{};
    s.bbox = {x0, y0, x1 - x0 + 1, y1 - y0 + 1};
    s.truncated = x0 == 0 || y0 == 0 || x1 == frame.objectId.cols - 1 || y1 == frame.objectId.rows - 1;
    return s;
}

}  // namespace parallax::sim
