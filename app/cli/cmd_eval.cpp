// parallax-cli eval: disparity accuracy against ground truth, one pair or a dataset manifest.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "base/strings.hpp"
#include "commands.hpp"
#include "config/config_io.hpp"
#include "config/registry.hpp"
#include "pipeline/evaluation.hpp"

namespace parallax::cli {
namespace {

struct EvalOptions {
    std::string left, right, gt, mask, config, dataset, root, json, markdown, images;
    double scale = 0;
    bool scaleGiven = false;
    std::vector<std::string> sets;
    std::string matchers;
    int runs = 1;
};

std::string percent(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f", 100 * v);
    return b;
}
std::string fixed(double v, int digits) {
    char b[32];
    std::snprintf(b, sizeof b, "%.*f", digits, v);
    return b;
}

struct Table {
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;

    std::string text() const {
        std::vector<std::size_t> width(header.size());
        for (std::size_t c = 0; c < header.size(); ++c) width[c] = header[c].size();
        for (const auto& r : rows)
            for (std::size_t c = 0; c < r.size(); ++c) width[c] = std::max(width[c], r[c].size());
        std::ostringstream o;
        auto line = [&](const std::vector<std::string>& r) {
            for (std::size_t c = 0; c < r.size(); ++c) {
                o << (c ? "  " : "");
                if (c == 0 || c == 1) o << r[c] << std::string(width[c] - r[c].size(), ' ');
                else o << std::string(width[c] - r[c].size(), ' ') << r[c];
            }
            o << "\n";
        };
        line(header);
        for (const auto& r : rows) line(r);
        return o.str();
    }
    std::string markdown() const {
        std::ostringstream o;
        auto line = [&](const std::vector<std::string>& r) {
            o << "|";
            for (const auto& c : r) o << " " << c << " |";
            o << "\n";
        };
        line(header);
        o << "|";
        for (std::size_t c = 0; c < header.size(); ++c) o << (c < 2 ? "---|" : "---:|");
        o << "\n";
        for (const auto& r : rows) line(r);
        return o.str();
    }
};

std::vector<std::string> metricCells(const eval::Metrics& m) {
    return {percent(m.bad[0]), percent(m.bad[1]), percent(m.bad[2]), percent(m.bad[3]), percent(m.invalid),
            fixed(m.bmprePerPixel, 4), fixed(m.mae, 3), fixed(m.rmse, 3), fixed(m.absRel, 4), percent(m.delta1)};
}

const std::vector<std::string> kHeader = {"scene", "matcher", "range", "bad0.5 %", "bad1 %", "bad2 %", "bad4 %", "invalid %",
                                          "BMPRE/px", "MAE px", "RMSE px", "AbsRel", "d<1.25 %", "ms"};

Table buildTable(const std::vector<pipeline::EvalRow>& rows) {
    Table t;
    t.header = kHeader;
    for (const auto& r : rows) {
        std::vector<std::string> cells = {r.scene, r.matcher, std::to_string(r.minDisparity) + "+" + std::to_string(r.numDisparities)};
        for (auto& c : metricCells(r.metrics)) cells.push_back(c);
        cells.push_back(fixed(r.ms, 1));
        t.rows.push_back(cells);
    }
    // Mean over the scenes of each group, per matcher.
    std::map<std::pair<std::string, std::string>, std::vector<const pipeline::EvalRow*>> groups;
    std::vector<std::pair<std::string, std::string>> order;
    for (const auto& r : rows) {
        auto key = std::make_pair(r.group, r.matcher);
        if (!groups.count(key)) order.push_back(key);
        groups[key].push_back(&r);
    }
    for (const auto& key : order) {
        const auto& g = groups[key];
        if (g.size() < 2) continue;
        eval::Metrics mean;
        double ms = 0;
        for (const auto* r : g) {
            for (std::size_t i = 0; i < 4; ++i) mean.bad[i] += r->metrics.bad[i] / g.size();
            mean.invalid += r->metrics.invalid / g.size();
            mean.bmprePerPixel += r->metrics.bmprePerPixel / g.size();
            mean.mae += r->metrics.mae / g.size();
            mean.rmse += r->metrics.rmse / g.size();
            mean.absRel += r->metrics.absRel / g.size();
            mean.delta1 += r->metrics.delta1 / g.size();
            ms += r->ms / g.size();
        }
        std::vector<std::string> cells = {"mean " + key.first, key.second, std::to_string(g.size()) + " scenes"};
        for (auto& c : metricCells(mean)) cells.push_back(c);
        cells.push_back(fixed(ms, 1));
        t.rows.push_back(cells);
    }
    return t;
}

/// The scenes with a calibration: the whole pipeline's classes and sectors against the truth derived from the
/// ground truth (core/eval/derived_truth.hpp).
Table buildTruthTable(const std::vector<pipeline::EvalRow>& rows) {
    Table t;
    t.header = {"scene", "matcher", "ground recall %", "ground precision %", "obstacle recall %", "obstacle precision %",
                "sector median % z_f", "sector p95 % z_f", "free where blocked %", "sectors (sent unknown)", "camera height m"};
    for (const auto& r : rows) {
        if (!r.truth) continue;
        const auto& c = r.truth->classes;
        const auto& e = r.truth->sectors;
        t.rows.push_back({r.scene, r.matcher, percent(c.groundRecall), percent(c.groundPrecision), percent(c.obstacleRecall),
                          percent(c.obstaclePrecision), fixed(e.medianPct, 1), fixed(e.p95Pct, 1), percent(e.freeWhereBlocked),
                          std::to_string(e.compared) + " (" + std::to_string(e.sentUnknown) + ")", fixed(r.truth->cameraHeightM, 2)});
    }
    return t;
}

std::string rowsJson(const std::vector<pipeline::EvalRow>& rows) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& r : rows) {
        nlohmann::json row = {{"scene", r.scene}, {"group", r.group}, {"matcher", r.matcher}, {"min_disparity", r.minDisparity},
                              {"num_disparities", r.numDisparities}, {"ms", r.ms}, {"metrics", nlohmann::json::parse(eval::toJson(r.metrics))}};
        if (r.truth) {
            const auto& c = r.truth->classes;
            const auto& e = r.truth->sectors;
            row["derived_truth"] = {{"ground_recall", c.groundRecall}, {"ground_precision", c.groundPrecision},
                                    {"obstacle_recall", c.obstacleRecall}, {"obstacle_precision", c.obstaclePrecision},
                                    {"truth_road_px", c.truthRoad}, {"truth_obstacle_px", c.truthObstacle},
                                    {"sector_error_median_pct", e.medianPct}, {"sector_error_p95_pct", e.p95Pct},
                                    {"free_where_blocked", e.freeWhereBlocked}, {"sectors_compared", e.compared},
                                    {"sectors_truth_blocked", e.truthBlocked}, {"sectors_sent_unknown", e.sentUnknown},
                                    {"camera_height_m", r.truth->cameraHeightM}, {"plane_inliers", r.truth->planeInliers}};
        }
        a.push_back(std::move(row));
    }
    return a.dump(2);
}

constexpr const char* kTruthExplanation =
    "Scenes with a calibration also run through the whole pipeline (as the rectified pair they are, the scene's disparity\n"
    "range) and are scored against truth derived from their ground-truth disparity: the ground plane fitted robustly\n"
    "(RANSAC, then least squares) to the truth's points below the horizon, truth pixels up to ground.road_height_m above it\n"
    "(or anywhere below it) road and higher ones obstacle (nearer than ground.farthest_m), the 72 sectors from those\n"
    "classes by the pipeline's own region code (a scene with 'classes', a rendered clip, gives its classes per pixel\n"
    "instead of the height test).\n"
    "Recall and precision are over the pixels the truth classes; sector errors are |sent - truth| in % of\n"
    "z_f over the sectors the truth knows (a sector sent unknown is counted, not scored); free where blocked: of the\n"
    "truth's blocked sectors, the share sent free.\n\n";

int evalCommand(const EvalOptions& o) {
    config::PipelineConfig cfg;
    if (int rc = loadSettings(o.config, o.sets, cfg); rc != kExitOk) return rc;
    if (o.scaleGiven && !(std::isfinite(o.scale) && o.scale >= 1e-6 && o.scale <= 1e6))
        return failUsage("--scale " + text::formatDouble(o.scale) + ": must be a positive number (disparity = value / scale)");

    if (o.dataset.empty() && (o.left.empty() || o.right.empty() || o.gt.empty())) return failUsage("give --left, --right and --gt, or --dataset MANIFEST");
    if (int rc = checkReportDestination("--json", o.json); rc != kExitOk) return rc;
    if (int rc = checkReportDestination("--markdown", o.markdown); rc != kExitOk) return rc;
    if (!o.images.empty()) {
        // Made and tried before any matching, so that a folder it cannot write fails at once, not after the first scene.
        std::error_code ec;
        std::filesystem::create_directories(o.images, ec);
        if (ec || !std::filesystem::is_directory(o.images)) return fail("--images " + o.images + ": cannot create the folder (" + ec.message() + ")");
        const std::string probe = o.images + "/.parallax-eval-probe";
        if (!std::ofstream(probe)) return fail("--images " + o.images + ": cannot write into the folder");
        std::filesystem::remove(probe, ec);
    }
    std::vector<pipeline::EvalRow> rows;
    if (!o.dataset.empty()) {
        auto ds = eval::loadDataset(o.dataset, o.root);
        if (!ds) return fail(ds.error());
        const std::string list = o.matchers.empty() ? "sad,census,sgm,bm,sgbm" : o.matchers;
        auto r = pipeline::evaluateDataset(*ds, cfg, text::split(list, ','), o.runs, o.images);
        if (!r) return fail(r.error());
        rows = std::move(*r);
    } else {
        const auto names = o.matchers.empty() ? std::vector<std::string>{} : text::split(o.matchers, ',');
        auto runOne = [&](const config::PipelineConfig& c) -> int {
            auto r = pipeline::evaluatePair({"pair", "pair", o.left, o.right, o.gt, o.mask, o.scaleGiven ? o.scale : 0.0}, c, o.runs, o.images,
                                            rows.empty());  // the truth's range is warned about once
            if (!r) return fail(r.error());
            rows.push_back(std::move(*r));
            return kExitOk;
        };
        if (names.empty()) {
            if (int code = runOne(cfg); code != kExitOk) return code;
        }
        for (const auto& n : names) {
            config::PipelineConfig c = cfg;
            if (Status s = config::Registry::instance().set(c, "stereo.algorithm", param::Value{n}); !s) return failUsage("--matchers: " + s.message());
            if (int code = runOne(c); code != kExitOk) return code;
        }
    }
    const Table table = buildTable(rows);
    std::cout << table.text();
    const Table truthTable = buildTruthTable(rows);
    if (!truthTable.rows.empty()) std::cout << "\nobstacle classes and sectors against the truth derived from the ground truth:\n" << truthTable.text();
    if (!o.json.empty())
        if (int rc = writeReport(o.json, rowsJson(rows) + "\n"); rc != kExitOk) return rc;
    if (!o.markdown.empty()) {
        std::ostringstream md;
        md << "# Disparity quality\n\nGenerated by `parallax-cli eval --dataset " << o.dataset
           << " --markdown` with the default configuration (each scene's disparity range from the manifest); do not edit by hand.\n"
           << "bad*N*: pixels with ground truth whose disparity is missing or wrong by more than *N* px. invalid: pixels with\n"
           << "ground truth but no output disparity. BMPRE/px: the design's BMPRE (delta 2 px) divided by the valid pixels.\n"
           << "AbsRel and d<1.25 on depth 1/d. ms: matching time of one pair on this machine (median of " << o.runs << ").\n\n"
           << table.markdown();
        if (!truthTable.rows.empty()) md << "\n## Obstacle classes and sectors against derived truth\n\n" << kTruthExplanation << truthTable.markdown();
        if (int rc = writeReport(o.markdown, md.str()); rc != kExitOk) return rc;
    }
    return kExitOk;
}

}  // namespace

Handler addEvalCommand(CLI::App& app) {
    auto o = std::make_shared<EvalOptions>();
    CLI::App* cmd = app.add_subcommand("eval", "Disparity accuracy against ground truth (one pair, or a dataset manifest)");
    cmd->add_option("--left", o->left, "Left rectified image");
    cmd->add_option("--right", o->right, "Right rectified image");
    cmd->add_option("--gt", o->gt, "Ground-truth disparity (PFM, or PNG/PGM with --scale)");
    cmd->add_option("--scale", o->scale, "Ground-truth encoding: disparity = value / scale (Tsukuba 16, KITTI 256; needed for PNG/PGM, PFM ignores it)")
        ->each([o](const std::string&) { o->scaleGiven = true; });
    cmd->add_option("--mask", o->mask, "Non-occlusion mask (non-zero = evaluated)");
    cmd->add_option("--dataset", o->dataset, "Dataset manifest (YAML), e.g. samples/datasets/shared.yaml");
    cmd->add_option("--root", o->root, "Folder the manifest's paths are relative to, instead of its 'root' (e.g. where "
                                       "the clips of samples/datasets/sim.yaml were generated)");
    cmd->add_option("--matchers", o->matchers, "Comma-separated matchers (default for --dataset: sad,census,sgm,bm,sgbm)");
    cmd->add_option("--config", o->config, "YAML config");
    cmd->add_option("--set", o->sets, "Override a parameter, key=value (repeatable)");
    cmd->add_option("--runs", o->runs, "Repeat matching for a steadier time")->check(CLI::Range(1, 100));
    cmd->add_option("--json", o->json, "Write every row as JSON to this file");
    cmd->add_option("--markdown", o->markdown, "Write the table as markdown (docs/quality.md)");
    cmd->add_option("--images", o->images, "Write SCENE_MATCHER_disparity.png (false colour, black = none) and SCENE_MATCHER_error.png "
                                           "(green within 2 px, red wrong, blue none, grey no truth) into this folder; with a calibration also "
                                           "SCENE_MATCHER_classes.png (truth road: green road, yellow obstacle, blue unclassed; truth "
                                           "obstacle: teal obstacle, red road, magenta unclassed)");
    return [o] { return evalCommand(*o); };
}

}  // namespace parallax::cli
