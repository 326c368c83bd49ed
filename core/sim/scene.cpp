#include "sim/scene.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>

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

bool hitPole(const Obstacle& o, const cv::Vec3d& orig, const cv::Vec3d& dir, Hit& best) {
    // Vertical cylinder (axis along y) between center.y -/+ half height.
    const double r = o.halfSize[0];
    const double dx = orig[0] - o.center[0], dz = orig[2] - o.center[2];
    const double a = dir[0] * dir[0] + dir[2] * dir[2];
    if (a < 1e-12) return false;
    const double b = dx * dir[0] + dz * dir[2], c = dx * dx + dz * dz - r * r;
    const double disc = b * b - a * c;
    if (disc < 0) return false;
    const double t = (-b - std::sqrt(disc)) / a;
    if (t <= 1e-6 || t >= best.t) return false;
    const double y = orig[1] + t * dir[1];
    if (std::abs(y - o.center[1]) > o.halfSize[1]) return false;
    best.t = t;
    best.id = o.id;
    best.normal = cv::normalize(cv::Vec3d(dx + t * dir[0], 0, dz + t * dir[2]));
    return true;
}

Hit trace(const Scene& scene, const cv::Vec3d& orig, const cv::Vec3d& dir) {
    Hit best;
    const double groundY = scene.spec.cameraHeightM;
    if (scene.spec.ground && dir[1] > 1e-9) {
        const double t = (groundY - orig[1]) / dir[1];
        if (t > 0) {
            best.t = t;
            best.id = 0;
            best.normal = {0, -1, 0};
        }
    }
    for (const auto& o : scene.obstacles) {
        switch (o.kind) {
            case ObstacleKind::Sphere: hitSphere(o, orig, dir, best); break;
            case ObstacleKind::Box: hitBox(o, orig, dir, best); break;
            case ObstacleKind::Pole: hitPole(o, orig, dir, best); break;
        }
    }
    return best;
}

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
        const double v = (0.25 + 0.55 * t + 0.2 * fine) * lambert;
        return {v * 0.55, v * 0.75, v * 0.6};  // greenish grass/soil
    }
    const Obstacle& o = scene.obstacles[static_cast<std::size_t>(h.id - 1)];
    const double t = texture(p, 3.0, 100u + static_cast<std::uint32_t>(o.id) * 7u);
    const double v = (0.3 + 0.7 * t) * o.albedo * lambert;
    switch (o.kind) {
        case ObstacleKind::Sphere: return {v * 0.6, v * 0.7, v * 1.1};
        case ObstacleKind::Box: return {v * 0.7, v * 0.9, v * 1.0};
        case ObstacleKind::Pole: return {v * 0.9, v * 0.9, v * 0.9};
    }
    return {v, v, v};
}

}  // namespace

const char* kindName(ObstacleKind k) {
    switch (k) {
        case ObstacleKind::Sphere: return "sphere";
        case ObstacleKind::Box: return "box";
        case ObstacleKind::Pole: return "pole";
    }
    return "?";
}

double Obstacle::boundingRadius() const { return kind == ObstacleKind::Box || kind == ObstacleKind::Pole ? cv::norm(halfSize) : halfSize[0]; }

Scene makeScene(const SceneSpec& spec) {
    Scene scene;
    scene.spec = spec;
    Rng rng(spec.seed);
    const double travel = spec.speedMps * spec.frames / std::max(spec.fps, 1e-6);
    const double zNear = travel + 1.5;  // the camera never reaches an obstacle within the clip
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
    return scene;
}

cv::Vec3d cameraPosition(const SceneSpec& spec, double t) { return {0.0, 0.0, spec.speedMps * t}; }

RenderedPair renderFrame(const Scene& scene, int frameIndex) {
    const SceneSpec& s = scene.spec;
    const double t = frameIndex / s.fps;
    const cv::Vec3d camLeft = cameraPosition(s, t);
    const cv::Vec3d camRight = camLeft + cv::Vec3d(s.baselineM, 0, 0);
    const auto principal = principalPoint(s);  // not a structured binding: clang 14 cannot capture those in lambdas
    const double cx = principal.x, cy = principal.y;
    RenderedPair out;
    out.left.create(s.height, s.width, CV_8UC3);
    out.right.create(s.height, s.width, CV_8UC3);
    out.disparity.create(s.height, s.width, CV_32FC1);
    out.depth.create(s.height, s.width, CV_32FC1);
    out.objectId.create(s.height, s.width, CV_32SC1);
    // 2x2 supersampling for the images (less aliasing on the distant ground); ground truth at the pixel centre.
    constexpr double kOffsets[4][2] = {{-0.25, -0.25}, {0.25, -0.25}, {-0.25, 0.25}, {0.25, 0.25}};
    auto toByte = [](double v) {
        const double srgb = std::pow(std::clamp(v, 0.0, 1.0), 1.0 / 2.2);
        return static_cast<std::uint8_t>(std::lround(srgb * 255.0));
    };
    cv::parallel_for_(cv::Range(0, s.height), [&](const cv::Range& rows) {
        for (int v = rows.start; v < rows.end; ++v) {
            for (int u = 0; u < s.width; ++u) {
                for (int view = 0; view < 2; ++view) {
                    const cv::Vec3d& orig = view == 0 ? camLeft : camRight;
                    cv::Vec3d colour(0, 0, 0);
                    for (const auto& o : kOffsets) {
                        const cv::Vec3d dir((u + o[0] - cx) / s.focalPx, (v + o[1] - cy) / s.focalPx, 1.0);
                        colour += shade(scene, trace(scene, orig, dir), orig, dir) * 0.25;
                    }
                    cv::Mat& img = view == 0 ? out.left : out.right;
                    img.at<cv::Vec3b>(v, u) = {toByte(colour[0]), toByte(colour[1]), toByte(colour[2])};
                }
                const cv::Vec3d dir((u - cx) / s.focalPx, (v - cy) / s.focalPx, 1.0);
                const Hit h = trace(scene, camLeft, dir);
                const double z = h.t * dir[2];
                out.depth.at<float>(v, u) = h.id < 0 ? std::numeric_limits<float>::infinity() : static_cast<float>(z);
                out.disparity.at<float>(v, u) = h.id < 0 ? 0.f : static_cast<float>(s.focalPx * s.baselineM / z);
                out.objectId.at<int>(v, u) = h.id;
            }
        }
    });
    return out;
}

double coneRange(const Scene& scene, const cv::Vec3d& origin, double coneDeg, double maxRange) {
    const double half = coneDeg * CV_PI / 360.0;
    double best = maxRange;
    constexpr int kRings = 8, kPerRing = 24;
    for (int ring = 0; ring <= kRings; ++ring) {
        const double theta = half * ring / kRings;
        const int n = ring == 0 ? 1 : kPerRing;
        for (int k = 0; k < n; ++k) {
            const double phi = 2 * CV_PI * k / n;
            const cv::Vec3d dir(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
            const Hit h = trace(scene, origin, dir);
            if (h.id >= 0) best = std::min(best, h.t);  // dir is unit length: t is the distance
        }
    }
    return best;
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
