#include "pipeline/result_io.hpp"

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "base/pfm.hpp"
#include "base/strings.hpp"
#include "pipeline/engine.hpp"
#include "pipeline/sources.hpp"
#include "stereo/disparity_colormap.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace parallax::pipeline {

std::string obstaclesJson(const pipeline::FrameResult& r) {
    nlohmann::json obs = nlohmann::json::array();
    for (const auto& o : r.obstacles) {
        obs.push_back({{"id", o.id},
                       {"center_m", {o.centerM[0], o.centerM[1], o.centerM[2]}},
                       {"radius_m", o.radiusM},
                       {"nearest_m", o.nearestM},
                       {"ttc_s", std::isfinite(o.ttcS) ? nlohmann::json(o.ttcS) : nlohmann::json(nullptr)},
                       {"pixels", o.pixels},
                       {"bbox", {o.bbox.x, o.bbox.y, o.bbox.width, o.bbox.height}},
                       {"center_px", {o.center2d.x, o.center2d.y}},
                       {"radius_px", o.radius2d}});
    }
    nlohmann::json regions = nlohmann::json::array(), sectors = nullptr, waypoint = nullptr, flightLevel = nullptr;
    if (r.regions) {
        if (r.regions->flightLevel)
            flightLevel = {{"horizon_row", r.regions->flightLevel->horizonRow}, {"horizon_slope", r.regions->flightLevel->horizonSlope},
                           {"above_px", r.regions->aboveFlightLevelPx}};
        auto corners = [](const ground::Trapezoid& t) {
            return nlohmann::json::array({{t.frontLeft.x, t.frontLeft.y}, {t.frontRight.x, t.frontRight.y}, {t.rearRight.x, t.rearRight.y},
                                          {t.rearLeft.x, t.rearLeft.y}});
        };
        for (const auto& g : r.regions->grids)
            regions.push_back({{"u1", g.u1}, {"u2", g.u2}, {"z_m", g.zM}, {"blocked", g.blocked}, {"seen", g.seen}, {"ground_hidden", g.groundHidden}, {"trapezoid", corners(g.area)},
                               {"margin", corners(g.margin)}});
        sectors = r.regions->sectorsCm;
        const auto& w = r.regions->waypoint;
        waypoint = w.rotate ? nlohmann::json("rotate") : nlohmann::json{{"x_m", w.xM}, {"z_m", w.zM}, {"side", w.side}};
    }
    nlohmann::json culling = nlohmann::json::array();
    for (const auto& c : r.culling) culling.push_back({{"sensor", c.sensor}, {"distance_m", c.distanceM}, {"status", name(c.status)}, {"culled", c.culled}});
    return nlohmann::json{{"frame", r.index},
                          {"time_s", r.timestampS},
                          {"lookahead_m", r.lookaheadM},
                          {"speed_mps", r.speedMps},
                          {"matcher_mode", name(r.matcherMode)},
                          {"culling", culling},
                          {"input_rejections", r.inputRejections},
                          {"road_profile", r.roadProfile ? nlohmann::json{{"s1", r.roadProfile->s1}, {"s0", r.roadProfile->s0}, {"s2", r.roadProfile->s2}, {"x0", r.roadProfile->x0}}
                                                         : nlohmann::json(nullptr)},
                          {"ground_rematch", r.roadProfile ? nlohmann::json{{"tested", r.groundRematch.tested}, {"accepted", r.groundRematch.accepted}}
                                                           : nlohmann::json(nullptr)},
                          {"regions", regions},
                          {"flight_level", flightLevel},
                          {"sectors_cm", sectors},
                          {"waypoint", waypoint},
                          {"obstacles", obs}}
        .dump();
}

const std::vector<std::string>& frameOutputSuffixes() {
    static const std::vector<std::string> suffixes = {"_left.png",          "_right.png",     "_disparity.pfm", "_disparity.png",
                                                      "_raw_disparity.png", "_filtered_disparity.png", "_depth_mm.png",
                                                      "_threshold.png",     "_labels.png",    "_classes.png"};
    return suffixes;
}

Status writeFrameOutputs(const pipeline::FrameResult& r, const std::string& dir, bool saveImages, std::vector<std::string>* written) {
    const std::string base = (std::filesystem::path(dir) / text::frameStem(r.index)).string();
    auto wrote = [&](const std::string& path) {
        if (written) written->push_back(path);
    };
    if (!cv::imwrite(base + "_left.png", r.rectifiedLeft) || !cv::imwrite(base + "_right.png", r.rectifiedRight))
        return Status::error(base + "_left.png: cannot write");
    wrote(base + "_left.png");
    wrote(base + "_right.png");
    if (Status s = writePfm(base + "_disparity.pfm", r.disparity.toFloat()); !s) return s;
    wrote(base + "_disparity.pfm");
    if (!cv::imwrite(base + "_disparity.png", r.disparity.toPng16())) return Status::error(base + "_disparity.png: cannot write");
    wrote(base + "_disparity.png");
    if (saveImages) {
        // The intermediates the GUI shows, as pictures.
        cv::Mat labels8;
        r.labels.convertTo(labels8, CV_8U, 40.0);
        cv::Mat depthMm;
        r.depth.convertTo(depthMm, CV_16U, 1000.0);  // mm; invalid (inf) saturates to 65535
        const std::pair<const char*, cv::Mat> images[] = {{"raw_disparity", stereo::colorizeDisparity(r.rawDisparity)},
                                                          {"filtered_disparity", stereo::colorizeDisparity(r.disparity)},
                                                          {"depth_mm", depthMm},
                                                          {"threshold", r.obstacleMask},
                                                          {"labels", labels8},
                                                          {"classes", r.classes}};
        for (const auto& [name, img] : images) {
            if (img.empty()) continue;
            if (!cv::imwrite(base + "_" + name + ".png", img)) return Status::error(base + "_" + name + ".png: cannot write");
            wrote(base + "_" + name + ".png");
        }
    }
    return Status::ok();
}

Status exportFrameRange(const FrameRangeExport& req, const std::function<bool(std::int64_t, std::int64_t)>& progress) {
    if (req.last < req.first || req.first < 0)
        return Status::error("export: frame range " + std::to_string(req.first) + ".." + std::to_string(req.last) + " is empty");
    auto opened = openAnySource(req.sourceUri);
    if (!opened) return opened.status();
    if (!opened->source->info().seekable) return Status::error(req.sourceUri + ": a live source has no frame range to export (record it first)");
    auto tracks = opened->clipDir.empty() ? Result<capture::SensorTracks>(capture::SensorTracks{}) : capture::SensorTracks::fromClip(opened->clipDir);
    if (!tracks) return tracks.status();
    Pipeline pipe;
    if (Status s = pipe.configure(req.config, opened->calibration); !s) return s;
    if (Status s = opened->source->seek(req.first); !s) return s;
    std::error_code ec;
    std::filesystem::create_directories(req.dir, ec);
    if (ec) return Status::error(req.dir + ": cannot create: " + ec.message());
    const std::string jsonPath = (std::filesystem::path(req.dir) / "obstacles.jsonl").string();
    std::ofstream json(jsonPath, std::ios::trunc);
    if (!json) return Status::error(jsonPath + ": cannot write");
    const std::int64_t total = req.last - req.first + 1;
    std::int64_t done = 0;
    Status writeError = Status::ok();
    Engine* running = nullptr;
    Engine engine(pipe, *opened->source, *tracks, [&](FrameResult&& r) {
        if (!writeError) return;
        if (Status s = writeFrameOutputs(r, req.dir, req.saveImages); !s) {
            writeError = s;
            running->stop();
            return;
        }
        json << obstaclesJson(r) << "\n";
        ++done;
        if (progress && !progress(done, total)) running->stop();
    }, {total, true});
    running = &engine;
    if (Status s = engine.run(); !s) return s;
    if (!json.flush()) return Status::error(jsonPath + ": write failed");
    return writeError;
}

}  // namespace parallax::pipeline
