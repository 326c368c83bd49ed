#pragma once
/// The drone bundle: what the desktop exports and `parallax-cli fly` runs. A folder with
///   manifest.json     format, versions, image size, SHA-256 of every file
///   config.yaml       every registry parameter (config_io's strict format)
///   calibration.yaml  the stereo calibration (OpenCV FileStorage)
///   summary.txt       for people: camera, matcher, ground path, MAVLink ids, every parameter changed from its default
/// Writing is atomic (a temporary folder with a unique hidden name, fsync, rename) and replaces only a
/// Parallax bundle (recognised by its manifest, holding nothing but a bundle's files): a user's folder or file
/// at the path is refused and left as it was. Reading validates everything and refuses with the reason:
/// wrong format or version, a missing or altered file, a bad config, a calibration with errors or warnings.
#include <string>

#include "base/status.hpp"
#include "calib/calibration.hpp"
#include "config/pipeline_config.hpp"

namespace parallax::deploy {

inline constexpr int kBundleVersion = 1;
inline constexpr const char* kBundleFormat = "parallax-bundle";

struct Bundle {
    config::PipelineConfig config;
    calib::StereoCalibration calibration;
    std::string createdBy;
};

/// The config is cross-checked and the calibration validated before anything is written.
Status writeBundle(const std::string& dir, const config::PipelineConfig& config, const calib::StereoCalibration& calibration,
                   const std::string& createdBy);
Result<Bundle> readBundle(const std::string& dir);
/// What a drone flies on: a calibration that passes check() and has no warnings() (named in the error), and
/// settings that give the flight controller sectors: the ground path on, an image the matcher fits, a disparity
/// range that searches in front of the camera and sees nearer than ground.farthest_m.
Status checkFlightSettings(const config::PipelineConfig& config, const calib::StereoCalibration& calibration);

/// The text of summary.txt.
std::string bundleSummary(const config::PipelineConfig& config, const calib::StereoCalibration& calibration, const std::string& createdBy);

/// Lower-case hex SHA-256 of a file's bytes.
Result<std::string> sha256File(const std::string& path);

}  // namespace parallax::deploy
