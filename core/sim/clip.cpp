#include "sim/clip.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "base/pfm.hpp"
#include "base/strings.hpp"
#include "calib/calibration.hpp"

namespace parallax::sim {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string frameName(int i, const char* ext) { return text::frameStem(i) + "." + ext; }

json specJson(const SceneSpec& s) {
    const CameraEffects& c = s.camera;
    return {{"width", s.width},         {"height", s.height},       {"focal_px", s.focalPx},
            {"baseline_m", s.baselineM}, {"camera_height_m", s.cameraHeightM}, {"speed_mps", s.speedMps},
            {"fps", s.fps},             {"frames", s.frames},       {"seed", s.seed},
            {"ground", s.ground},       {"scene", sceneKindName(s.scene)},
            {"camera", {{"noise_sigma", c.noiseSigma}, {"right_gain", c.rightGain}, {"right_offset", c.rightOffset},
                        {"vignetting", c.vignetting}, {"exposure_s", c.exposureS}, {"pitch_deg", c.pitchDeg}, {"roll_deg", c.rollDeg}}}};
}

}  // namespace

const std::vector<RangeSensorSpec>& sampleRangeSensors() {
    static const std::vector<RangeSensorSpec> sensors = {{"ultrasonic", 15.0, 7.0, 20.0}, {"tof", 25.0, 12.0, 50.0}};
    return sensors;
}

Status writeClip(const SceneSpec& spec, const std::string& dir, const Progress& progress) {
    if (spec.width < 16 || spec.height < 16 || spec.width > 4096 || spec.height > 4096)
        return Status::error("sample: image size must be between 16x16 and 4096x4096");
    if (spec.frames < 1 || spec.frames > 100000) return Status::error("sample: frames must be 1..100000");
    if (!(spec.fps > 0) || !(spec.speedMps >= 0) || !(spec.speedMps <= 50)) return Status::error("sample: fps must be > 0 and speed 0..50 m/s");
    const CameraEffects& fx = spec.camera;
    if (!(fx.noiseSigma >= 0 && fx.noiseSigma <= 50) || !(fx.rightGain >= 0.25 && fx.rightGain <= 4) || !(std::abs(fx.rightOffset) <= 100) ||
        !(fx.vignetting >= 0 && fx.vignetting <= 0.9) || !(fx.exposureS >= 0 && fx.exposureS <= 0.5) || !(std::abs(fx.pitchDeg) <= 45) ||
        !(std::abs(fx.rollDeg) <= 45))
        return Status::error("sample: camera effects out of range (noise 0..50 grey levels, right gain 0.25..4, offset -100..100, "
                             "vignetting 0..0.9, exposure 0..0.5 s, pitch and roll -45..45 deg)");
    if (dir.empty()) return Status::error("sample: --out is empty (give the folder to write the clip into)");
    std::error_code ec;
    // A folder that holds anything but an earlier sample clip is the user's: refused, untouched.
    if (fs::exists(dir, ec)) {
        if (!fs::is_directory(dir, ec)) return Status::error(dir + ": exists and is not a folder; nothing was written");
        static const std::set<std::string> kClipEntries = {"left", "right", "disparity", "classes", "calibration.yaml", "clip.json",
                                                           "ground_truth.jsonl", "telemetry.csv", "range.csv"};
        bool any = false, isClip = fs::exists(fs::path(dir) / "clip.json") || fs::is_directory(fs::path(dir) / "disparity");
        for (const auto& e : fs::directory_iterator(dir, ec)) {
            any = true;
            const std::string name = e.path().filename().string();
            if (!kClipEntries.count(name))
                return Status::error(dir + ": holds '" + name + "', which a sample clip does not; choose a new folder (nothing was written)");
        }
        if (any && !isClip) return Status::error(dir + ": not empty and not a sample clip; choose a new folder (nothing was written)");
    }
    for (const char* sub : {"left", "right", "disparity", "classes"}) {
        fs::create_directories(fs::path(dir) / sub, ec);
        if (ec) return Status::error(dir + ": cannot create folder: " + ec.message());
    }
    fs::remove(fs::path(dir) / "clip.json", ec);  // marks the clip incomplete until the end

    const Scene scene = makeScene(spec);
    const auto calib = calibrationOf(spec);
    if (Status s = calib::saveCalibration(calib, (fs::path(dir) / "calibration.yaml").string()); !s) return s;

    std::ofstream gt(fs::path(dir) / "ground_truth.jsonl");
    if (!gt) return Status::error(dir + ": cannot write ground_truth.jsonl");
    for (int i = 0; i < spec.frames; ++i) {
        const RenderedPair r = renderFrame(scene, i);
        const std::string name = frameName(i, "png");
        if (!cv::imwrite((fs::path(dir) / "left" / name).string(), r.left) || !cv::imwrite((fs::path(dir) / "right" / name).string(), r.right))
            return Status::error(dir + ": cannot write frame " + name);
        if (Status s = writePfm((fs::path(dir) / "disparity" / frameName(i, "pfm")).string(), r.disparity); !s) return s;
        if (!cv::imwrite((fs::path(dir) / "classes" / name).string(), r.truthClass)) return Status::error(dir + ": cannot write classes/" + name);
        const CameraPose pose = cameraPose(spec, i / spec.fps);
        json obstacles = json::array();
        for (const auto& o : scene.obstacles) {
            const cv::Vec3d c = pose.toCamera(o.center);  // left rectified camera frame
            json entry{{"id", o.id},          {"kind", kindName(o.kind)},       {"role", roleName(o.role)},
                       {"center_m", {c[0], c[1], c[2]}}, {"radius_m", o.boundingRadius()}};
            const Silhouette seen = silhouetteOf(r, o.id, spec);
            entry["pixels"] = seen.pixels;
            if (seen.pixels > 0) {
                entry["bbox"] = {seen.bbox.x, seen.bbox.y, seen.bbox.width, seen.bbox.height};
                entry["truncated"] = seen.truncated;
                entry["nearest_m"] = seen.nearestM;
                entry["farthest_m"] = seen.farthestM;
            }
            obstacles.push_back(std::move(entry));
        }
        gt << json{{"frame", i}, {"time_s", i / spec.fps}, {"pitch_deg", pose.pitchDeg}, {"roll_deg", pose.rollDeg}, {"obstacles", obstacles}}.dump()
           << "\n";
        if (progress) progress(i + 1, spec.frames);
    }

    const double duration = spec.frames / spec.fps;
    {
        std::ofstream tel(fs::path(dir) / "telemetry.csv");
        tel << "time_s,speed_mps\n" << std::fixed << std::setprecision(3);
        for (double t = 0; t <= duration + 1e-9; t += 0.02) tel << t << "," << spec.speedMps << "\n";
        if (!tel) return Status::error(dir + ": cannot write telemetry.csv");
    }
    {
        std::ofstream rng(fs::path(dir) / "range.csv");
        rng << "time_s,sensor_id,distance_m\n" << std::fixed << std::setprecision(3);
        struct Sample {
            double t;
            const RangeSensorSpec* sensor;
        };
        std::vector<Sample> samples;
        for (const auto& s : sampleRangeSensors())
            for (double t = 0; t <= duration + 1e-9; t += 1.0 / s.rateHz) samples.push_back({t, &s});
        std::stable_sort(samples.begin(), samples.end(), [](const Sample& a, const Sample& b) { return a.t < b.t; });
        for (const auto& s : samples)
            rng << s.t << "," << s.sensor->id << ","
                << coneRange(scene, cameraPose(spec, s.t), s.sensor->coneDeg, s.sensor->maxRangeM) << "\n";
        if (!rng) return Status::error(dir + ": cannot write range.csv");
    }
    json sensors = json::array();
    for (const auto& s : sampleRangeSensors())
        sensors.push_back({{"id", s.id}, {"cone_deg", s.coneDeg}, {"max_range_m", s.maxRangeM}, {"rate_hz", s.rateHz},
                           {"direction", {0, 0, 1}}, {"note", "reports max_range_m when nothing is nearer"}});
    json meta = {{"generator", "parallax-sim"}, {"generator_version", kGeneratorVersion}, {"spec", specJson(spec)},
                 {"classes", {{"0", "sky"}, {"1", "ground"}, {"2", "obstacle"}}},
                 {"range_sensors", sensors}, {"obstacle_count", scene.obstacles.size()}};
    std::ofstream(fs::path(dir) / "clip.json") << meta.dump(2) << "\n";
    return Status::ok();
}

bool clipIsCurrent(const SceneSpec& spec, const std::string& dir) {
    std::ifstream in(fs::path(dir) / "clip.json");
    if (!in) return false;
    try {
        const json meta = json::parse(in);
        return meta.at("generator_version") == kGeneratorVersion && meta.at("spec") == specJson(spec);
    } catch (const json::exception&) {
        return false;
    }
}

std::string defaultSampleDir() {
    if (const char* d = std::getenv("PARALLAX_SAMPLE_DIR"); d && *d) return d;
    if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return (fs::path(x) / "parallax" / "sample").string();
    if (const char* h = std::getenv("HOME"); h && *h) return (fs::path(h) / ".cache" / "parallax" / "sample").string();
    return (fs::temp_directory_path() / "parallax-sample").string();
}

std::string installedSampleDir() {
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (ec) return {};
    return (exe.parent_path().parent_path() / "share" / "parallax" / "sample").string();  // PREFIX/bin/.. /share/...
}

Result<std::string> ensureDefaultSample(const Progress& progress) {
    const SceneSpec spec;
    // An installed package carries the clip (read-only): used as it is unless PARALLAX_SAMPLE_DIR says otherwise.
    if (const char* d = std::getenv("PARALLAX_SAMPLE_DIR"); !(d && *d))
        if (const std::string installed = installedSampleDir(); !installed.empty() && clipIsCurrent(spec, installed)) return installed;
    const std::string dir = defaultSampleDir();
    if (clipIsCurrent(spec, dir)) return dir;
    // Several processes (parallel tests, GUI and CLI) may ask at once: one generates, the others wait.
    std::error_code ec;
    fs::create_directories(fs::path(dir).parent_path(), ec);
    const std::string lockPath = dir + ".lock";
    const int lockFd = ::open(lockPath.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (lockFd < 0) return Status::error(lockPath + ": cannot create lock file for the sample clip");
    ::flock(lockFd, LOCK_EX);
    Status s = clipIsCurrent(spec, dir) ? Status::ok() : writeClip(spec, dir, progress);
    ::flock(lockFd, LOCK_UN);
    ::close(lockFd);
    if (!s) return s;
    return dir;
}

}  // namespace parallax::sim
