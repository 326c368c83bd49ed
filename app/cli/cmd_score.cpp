// parallax-cli score: how well a configuration detects obstacles on a set of clips (pipeline/clip_score.hpp): one
// row per clip and their weighted mean, as text, JSON and Markdown.
#include <cmath>
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "pipeline/clip_score.hpp"
#include "progress.hpp"

namespace parallax::cli {
namespace {

struct ScoreOptions {
    std::string clips, config, json, markdown;
    std::vector<std::string> sets;
};

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json toJson(const pipeline::ClipScore& s) {
    return {{"source", s.source},
            {"weight", s.weight},
            {"frames", s.frames},
            {"ground_truth", s.hasTruth},
            {"obstacles", {{"to_find", s.toFind}, {"found", s.found}, {"detections", s.detections}, {"false", s.falseDetections},
                           {"recall", number(s.recall)}, {"precision", number(s.precision)},
                           {"centre_error_share", number(s.centreErrorMedian)}, {"radius_error_share", number(s.radiusErrorMedian)},
                           {"first_detection_median_s", number(s.firstDetectionMedianS)}, {"first_detection_max_s", number(s.firstDetectionMaxS)},
                           {"never_found", s.neverFound}}},
            {"sectors", {{"error_median_m", number(s.sectorErrorMedianM)}, {"error_p95_m", number(s.sectorErrorP95M)},
                         {"missed_share", number(s.sectorMissedShare)}, {"unknown_share", number(s.sectorUnknownShare)}}},
            {"unsupervised", {{"density", number(s.density)}, {"left_right_consistency", number(s.leftRightConsistency)}, {"sector_change_m", number(s.sectorChangeM)},
                              {"sector_flip_share", number(s.sectorFlipShare)}, {"obstacle_count_change", number(s.obstacleCountChange)},
                              {"road_residual_px", number(s.roadResidualPx)}, {"road_found_share", number(s.roadFoundShare)}}},
            {"frames_per_second", number(s.framesPerSecond)},
            {"match_ms", number(s.matchMs)}};
}

std::string cell(double v, int decimals = 3) {
    if (!std::isfinite(v)) return "-";
    char b[32];
    std::snprintf(b, sizeof b, "%.*f", decimals, v);
    return b;
}

/// Markdown table (also printed, as it reads well in a terminal).
std::string markdownTable(const std::vector<pipeline::ClipScore>& rows) {
    std::string out = "| clip | frames | recall | precision | centre err | radius err | first det. s (median / max) | never found | "
                      "sector err m (median / p95) | sectors missed | sectors unknown | density | left-right consistency | sector change m | flips | "
                      "obstacle count change | road residual px | road found | frames/s | match ms |\n"
                      "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const auto& s : rows)
        out += "| " + s.source + " | " + std::to_string(s.frames) + " | " + cell(s.recall) + " | " + cell(s.precision) + " | " +
               cell(s.centreErrorMedian) + " | " + cell(s.radiusErrorMedian) + " | " + cell(s.firstDetectionMedianS, 2) + " / " +
               cell(s.firstDetectionMaxS, 2) + " | " + (s.hasTruth ? std::to_string(s.neverFound) : "-") + " | " +
               cell(s.sectorErrorMedianM, 2) + " / " + cell(s.sectorErrorP95M, 2) + " | " + cell(s.sectorMissedShare) + " | " +
               cell(s.sectorUnknownShare) + " | " + cell(s.density) + " | " + cell(s.leftRightConsistency) + " | " + cell(s.sectorChangeM, 2) + " | " + cell(s.sectorFlipShare) +
               " | " + cell(s.obstacleCountChange, 2) + " | " + cell(s.roadResidualPx, 2) + " | " + cell(s.roadFoundShare, 2) + " | " +
               cell(s.framesPerSecond, 1) + " | " + cell(s.matchMs, 2) + " |\n";
    return out;
}

int scoreCommand(const ScoreOptions& o) {
    config::PipelineConfig cfg;
    if (int rc = loadSettings(o.config, o.sets, cfg); rc != kExitOk) return rc;
    if (int rc = checkReportDestination("--json", o.json); rc != kExitOk) return rc;
    if (int rc = checkReportDestination("--markdown", o.markdown); rc != kExitOk) return rc;
    auto clips = pipeline::loadClipManifest(o.clips);
    if (!clips) return fail(clips.error());
    std::vector<pipeline::ClipScore> rows;
    for (const auto& clip : *clips) {
        ProgressBar bar("score " + clip.source, -1);
        auto s = pipeline::scoreClip(clip, cfg, [&](int done, int) { bar.update(done); });
        bar.finish();
        if (!s) return fail(s.error());
        rows.push_back(*s);
    }
    const pipeline::ClipScore mean = pipeline::meanScore(rows);
    std::vector<pipeline::ClipScore> table = rows;
    if (rows.size() > 1) table.push_back(mean);
    const std::string md = markdownTable(table);
    std::printf("%s", md.c_str());
    if (!o.json.empty()) {
        nlohmann::json j = {{"clips", nlohmann::json::array()}, {"mean", toJson(mean)}};
        for (const auto& r : rows) j["clips"].push_back(toJson(r));
        if (int rc = writeReport(o.json, j.dump(2) + "\n"); rc != kExitOk) return rc;
    }
    if (!o.markdown.empty())
        if (int rc = writeReport(o.markdown, md); rc != kExitOk) return rc;
    return kExitOk;
}

}  // namespace

Handler addScoreCommand(CLI::App& app) {
    auto o = std::make_shared<ScoreOptions>();
    CLI::App* cmd = app.add_subcommand("score", "Score a configuration on clips: obstacle recall/precision, sector misses against ground "
                                                "truth, stability and density without it (docs/tuning.md)");
    cmd->add_option("--clips", o->clips, "Clips manifest (YAML: clips: [{source, weight, calibration, self_mask}])")->required();
    cmd->add_option("--config", o->config, "YAML config to score (default: the defaults)");
    cmd->add_option("--set", o->sets, "Override a parameter, key=value (repeatable)");
    cmd->add_option("--json", o->json, "Write the scores as JSON to FILE");
    cmd->add_option("--markdown", o->markdown, "Write the table as Markdown to FILE");
    return [o] { return scoreCommand(*o); };
}

}  // namespace parallax::cli
