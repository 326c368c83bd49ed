#pragma once
/// Opening any source URI, `sample:` included, together with the calibration that belongs to it.
#include <functional>
#include <memory>
#include <string>

#include "calib/calibration.hpp"
#include "capture/stereo_source.hpp"

namespace parallax::pipeline {

struct OpenedSource {
    std::unique_ptr<capture::StereoSource> source;
    calib::StereoCalibration calibration;
    bool calibrationIsNominal = false;  ///< no calibration was found: rectified input with a nominal f and B assumed
    std::string clipDir;                ///< for sample clips: the folder (ground truth, tracks)
};

/// `sample:` generates the bundled clip on first use; `sample:DIR` opens a generated clip.
/// `calibrationOverride` (the CLI's --calibration) wins over ?calibration= and the clip's own. `selfMaskPath` (the
/// CLI's --self-mask, calib/self_mask.hpp), else the URI's ?self_mask=, replaces the calibration's self mask.
Result<OpenedSource> openAnySource(const std::string& uri, const std::string& calibrationOverride = {},
                                   const std::function<void(int, int)>& sampleProgress = {}, const std::string& selfMaskPath = {});
/// The source alone, for a camera whose calibration comes from elsewhere (fly: the bundle's): the URI's, the clip's or
/// a nominal one is neither read nor assumed (nor warned about); the result carries `calibration`. It neither applies
/// a ?self_mask= nor checks the images' size against the calibration: the caller does what it needs (fly refuses both
/// a ?self_mask= and another size, and compares the source's own calibration, info().calibrationPath, with its own).
Result<OpenedSource> openSourceWith(const std::string& uri, const calib::StereoCalibration& calibration);
/// Replaces the calibration's self mask by the one in `path`, checked against the calibration's image size.
Status applySelfMaskFile(calib::StereoCalibration& calibration, const std::string& path);

}  // namespace parallax::pipeline
