// parallax-cli calibrate: stereo calibration from chessboard pairs.
#include <cmath>
#include <cstdio>
#include <iostream>

#include "calib/calibrate.hpp"
#include "capture/image_sources.hpp"
#include "base/strings.hpp"
#include "commands.hpp"

namespace parallax::cli {
namespace {

struct CalibrateOptions {
    std::string list, left, right, out, board = "9x6";
    double square = 1.0;
};

int calibrateCommand(const CalibrateOptions& o) {
    calib::ChessboardSpec board;
    if (!text::parseSize(o.board, board.innerCorners.width, board.innerCorners.height) || board.innerCorners.width < 2 ||
        board.innerCorners.height < 2 || board.innerCorners.width > 100 || board.innerCorners.height > 100)
        return failUsage("--board '" + o.board + "' is not COLSxROWS of inner corners (2..100 each), e.g. 9x6");
    if (!(std::isfinite(o.square) && o.square >= 1e-4 && o.square <= 10))
        return failUsage("--square " + text::formatDouble(o.square) + ": must be the square side in metres (1e-4 .. 10; 25 mm is 0.025)");
    board.squareSizeM = o.square;
    std::vector<std::pair<std::string, std::string>> pairs;
    if (!o.list.empty()) {
        auto p = calib::readImageList(o.list);
        if (!p) return fail(p.error());
        pairs = std::move(*p);
    } else if (!o.left.empty() && !o.right.empty()) {
        auto l = capture::listImages(o.left);
        if (!l) return fail(l.error());
        auto r = capture::listImages(o.right);
        if (!r) return fail(r.error());
        if (l->size() != r->size())
            return fail(std::to_string(l->size()) + " left images but " + std::to_string(r->size()) + " right images");
        for (std::size_t i = 0; i < l->size(); ++i) pairs.emplace_back((*l)[i], (*r)[i]);
    } else {
        return failUsage("give --list FILE (OpenCV image list) or both --left and --right (folders or globs)");
    }
    auto report = calib::calibrateStereo(pairs, board);
    if (!report) return fail(report.error());
    for (const auto& s : report->skipped) std::cerr << "skipped: " << s << "\n";
    if (Status s = calib::saveCalibration(report->calibration, o.out); !s) return fail(s.message());
    const auto& c = report->calibration;
    std::printf("pairs used: %d of %zu\n", report->pairsUsed, pairs.size());
    std::printf("RMS reprojection error: stereo %.4f px (left %.4f, right %.4f)\n", report->rmsStereo, report->rmsLeft, report->rmsRight);
    std::printf("fx left %.2f px, baseline %.4f (square units) , T = [%.4f %.4f %.4f]\n", c.K1.at<double>(0, 0), c.baselineM(),
                c.T.at<double>(0), c.T.at<double>(1), c.T.at<double>(2));
    std::printf("wrote %s\n", o.out.c_str());
    return kExitOk;
}

}  // namespace

Handler addCalibrateCommand(CLI::App& app) {
    auto o = std::make_shared<CalibrateOptions>();
    CLI::App* cmd = app.add_subcommand("calibrate", "Stereo calibration from chessboard image pairs (prints the RMS error)");
    cmd->add_option("--list", o->list, "OpenCV image list (e.g. stereo_calib.xml: left, right, left, right, ...)");
    cmd->add_option("--left", o->left, "Left images: folder or glob");
    cmd->add_option("--right", o->right, "Right images: folder or glob");
    cmd->add_option("--board", o->board, "Inner corners COLSxROWS")->capture_default_str();
    cmd->add_option("--square", o->square, "Square side in metres (sets the unit of the baseline)")->capture_default_str();
    cmd->add_option("--out", o->out, "Calibration file to write (.yaml or .xml)")->required();
    return [o] { return calibrateCommand(*o); };
}

}  // namespace parallax::cli
