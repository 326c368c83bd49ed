#pragma once
/// Writing a synthetic clip to disk in the layout `sample:DIR` reads:
///   left/NNNNNN.png right/NNNNNN.png      rectified views (8-bit BGR)
///   disparity/NNNNNN.pfm                   exact left-view disparity (px; 0 for sky)
///   classes/NNNNNN.png                     per-pixel truth classes of the left view: 0 sky, 1 ground, 2 obstacle
///   calibration.yaml                       OpenCV-style calibration (already rectified)
///   ground_truth.jsonl                     {"frame": i, "time_s", "pitch_deg", "roll_deg",
///                                          "obstacles": [{"id", "center_m", "radius_m", "kind", "role", "pixels",
///                                          and when seen: "bbox", "truncated", "nearest_m", "farthest_m"}]}
///   telemetry.csv                          time_s,speed_mps
///   range.csv                              time_s,sensor_id,distance_m (ultrasonic 15 deg, tof 25 deg)
///   clip.json                              spec, sensors, generator version
#include <functional>
#include <string>

#include "base/status.hpp"
#include "sim/scene.hpp"

namespace parallax::sim {

/// Bumped whenever the renderer's output changes, so cached clips are regenerated.
inline constexpr int kGeneratorVersion = 4;

struct RangeSensorSpec {
    std::string id;
    double coneDeg;
    double maxRangeM;
    double rateHz;
};
/// The forward sensors the sample carries (ultrasonic 15 deg cone, ToF laser 25 deg cone).
const std::vector<RangeSensorSpec>& sampleRangeSensors();

using Progress = std::function<void(int done, int total)>;

/// Renders and writes the whole clip into `dir` (created; existing files are overwritten).
Status writeClip(const SceneSpec& spec, const std::string& dir, const Progress& progress = {});

/// True when `dir` holds a complete clip written by this generator version with this spec.
bool clipIsCurrent(const SceneSpec& spec, const std::string& dir);

/// The default clip: $PARALLAX_SAMPLE_DIR, else $XDG_CACHE_HOME/parallax/sample, else ~/.cache/parallax/sample.
std::string defaultSampleDir();
/// PREFIX/share/parallax/sample beside the running executable (PREFIX/bin): where the packages install the clip.
std::string installedSampleDir();
/// The installed clip when present and current; else generates the default clip into defaultSampleDir()
/// unless it is already current. Returns the folder.
Result<std::string> ensureDefaultSample(const Progress& progress = {});

}  // namespace parallax::sim
