#include "pipeline/evaluation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <opencv2/imgcodecs.hpp>

#include "base/image_header.hpp"
#include "base/log.hpp"
#include "config/registry.hpp"
#include "eval/ground_truth.hpp"
#include "eval/score_images.hpp"
#include "pipeline/clip_score.hpp"
#include "stereo/disparity_colormap.hpp"
#include "stereo/matcher.hpp"

namespace parallax::pipeline {
namespace {

Result<cv::Mat> readGrey(const std::string& path) { return decodeImageFile(path, cv::IMREAD_GRAYSCALE); }

/// `imageBase` non-empty: also writes imageBase + "_classes.png" (eval::classErrorImage).
Result<TruthScores> scoreAgainstDerivedTruth(const EvalPair& pair, const cv::Mat& groundTruth, config::PipelineConfig config,
                                             const std::string& imageBase) {
    config.rectify.enabled = false;    // the pair is rectified: the truth's pixels are the images' own
    config.stereo.minRangeM = 0;       // the scene's disparity range, as the disparity scores use
    const ClipEntry clip{"pair:" + pair.left + "," + pair.right, 1.0, pair.calibration};
    auto r = processClipFrame(clip, 0, config);
    if (!r) return Status::error(pair.name + ": the pipeline on the pair: " + r.error());
    if (!r->regions || r->classes.empty()) return Status::error(pair.name + ": the ground path is off (ground.enabled): nothing to score");
    const ground::ViewGeometry view{groundTruth.cols, r->focalPx, r->baselineM, r->principalPx.x, config.ground.farthestM};
    eval::TruthParams params;
    params.roadBandM = config.ground.roadHeightM;
    params.farthestM = config.ground.farthestM;
    cv::Mat knownClasses;
    if (!pair.classes.empty()) {
        auto c = decodeImageFile(pair.classes, cv::IMREAD_UNCHANGED);
        if (!c) return c.status();
        if (c->type() != CV_8UC1 || c->size() != groundTruth.size())
            return Status::error(pair.classes + ": truth classes must be an 8-bit grey image the size of the ground truth");
        knownClasses = *c;
    }
    auto truth = eval::deriveTruth(groundTruth, view, r->principalPx.y, params, config.regions, knownClasses);
    if (!truth) return Status::error(pair.name + ": " + truth.error());
    TruthScores s;
    s.classes = eval::scoreClasses(r->classes, truth->classes);
    if (!imageBase.empty() && !cv::imwrite(imageBase + "_classes.png", eval::classErrorImage(r->classes, truth->classes, r->leftGray)))
        return Status::error(imageBase + "_classes.png: cannot write");
    s.sectors = eval::sectorError(r->regions->sectorsCm, truth->regions.sectorsCm, truth->regions.maxDistanceCm);
    s.cameraHeightM = truth->plane.offset;
    s.planeInliers = truth->planeInliers;
    return s;
}

}  // namespace

Result<EvalRow> evaluatePair(const EvalPair& pair, const config::PipelineConfig& config, int runs, const std::string& imagesDir,
                             bool warnAboutTruth) {
    auto left = readGrey(pair.left);
    if (!left) return left.status();
    auto right = readGrey(pair.right);
    if (!right) return right.status();
    if (left->size() != right->size()) return Status::error(pair.right + ": size differs from " + pair.left);
    auto gt = eval::readGroundTruth(pair.groundTruth, pair.scale);
    if (!gt) return gt.status();
    if (gt->size() != left->size())
        return Status::error(pair.groundTruth + ": ground truth is " + std::to_string(gt->cols) + "x" + std::to_string(gt->rows) +
                             ", the images " + std::to_string(left->cols) + "x" + std::to_string(left->rows));
    cv::Mat mask;
    if (!pair.mask.empty()) {
        auto m = eval::readMask(pair.mask);
        if (!m) return m.status();
        if (m->size() != gt->size())
            return Status::error(pair.mask + ": mask is " + std::to_string(m->cols) + "x" + std::to_string(m->rows) + ", the ground truth " +
                                 std::to_string(gt->cols) + "x" + std::to_string(gt->rows) + " (they must match)");
        mask = *m;
    }
    // Ground truth the search cannot reach counts as bad: say so, and say when the scale looks wrong. Once per scene,
    // not once per matcher; a truth within a pixel of the search's end is a subpixel matter (venus's 19.75 px against
    // 0-19) and no warning.
    if (warnAboutTruth) {
        double truthMax = 0;
        cv::minMaxLoc(*gt, nullptr, &truthMax, nullptr, nullptr, (*gt > 0) & (*gt < std::numeric_limits<float>::infinity()));
        const int searchedMax = config.stereo.minDisparity + config.stereo.numDisparities - 1;
        const auto wholePx = [](double v) { return std::to_string(static_cast<long long>(std::min(v, 1e15))); };  // no overflow
        if (truthMax >= left->cols)
            log::warning(pair.groundTruth + ": the ground truth reaches " + wholePx(std::round(truthMax)) +
                         " px, more than the image is wide: is its scale right (KITTI's 16-bit PNGs: 256)?");
        else if (truthMax > searchedMax + 1.0)
            log::warning(pair.groundTruth + ": the ground truth reaches " + wholePx(std::ceil(truthMax)) + " px, the search only " +
                         std::to_string(searchedMax) + " (pixels beyond count as bad; stereo.num_disparities)");
    }
    auto matcher = stereo::createMatcher(config.matcher());
    if (!matcher) return matcher.status();
    stereo::DisparityMap out;
    std::vector<double> times;
    for (int i = 0; i < std::max(1, runs); ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        if (Status s = (*matcher)->compute(*left, *right, out); !s) return Status::error(pair.name + ": " + s.message());
        times.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(times.begin(), times.end());
    EvalRow row;
    row.scene = pair.name;
    row.group = pair.group;
    row.matcher = (*matcher)->name();
    row.minDisparity = config.stereo.minDisparity;
    row.numDisparities = config.stereo.numDisparities;
    row.ms = times[times.size() / 2];
    const cv::Mat disparityPx = out.toFloat();
    row.metrics = eval::evaluate(disparityPx, *gt, mask);
    const std::string base = imagesDir.empty() ? std::string{} : imagesDir + "/" + pair.name + "_" + row.matcher;
    if (!base.empty()) {
        if (!cv::imwrite(base + "_disparity.png", stereo::colorizeDisparity(out))) return Status::error(base + "_disparity.png: cannot write");
        if (!cv::imwrite(base + "_error.png", eval::disparityErrorImage(disparityPx, *gt, *left))) return Status::error(base + "_error.png: cannot write");
    }
    if (!pair.calibration.empty()) {
        auto truth = scoreAgainstDerivedTruth(pair, *gt, config, base);
        if (!truth) return truth.status();
        row.truth = *truth;
    }
    return row;
}

Result<std::vector<EvalRow>> evaluateDataset(const eval::Dataset& dataset, const config::PipelineConfig& config,
                                             const std::vector<std::string>& matchers, int runs, const std::string& imagesDir) {
    std::vector<EvalRow> rows;
    for (const auto& scene : dataset.scenes) {
        for (const auto& name : matchers) {
            config::PipelineConfig c = config;
            const auto& reg = config::Registry::instance();
            if (Status s = reg.set(c, "stereo.algorithm", param::Value{name}); !s) return s;
            c.stereo.minDisparity = scene.minDisparity;
            c.stereo.numDisparities = scene.numDisparities;
            auto row = evaluatePair({scene.name, scene.group, scene.left, scene.right, scene.groundTruth, scene.mask, scene.scale, scene.calibration, scene.classes}, c, runs, imagesDir,
                                    &name == &matchers.front());
            if (!row) return row.status();
            rows.push_back(std::move(*row));
        }
    }
    return rows;
}

}  // namespace parallax::pipeline
