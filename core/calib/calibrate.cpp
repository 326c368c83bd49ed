#include "calib/calibrate.hpp"

#include "base/image_header.hpp"
#include "base/text_file.hpp"

#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace parallax::calib {

Result<std::vector<std::pair<std::string, std::string>>> readImageList(const std::string& path) {
    std::vector<std::string> names;
    try {
        if (Status s = checkReadableFile(path, "image list"); !s) return s;
        cv::FileStorage fs(path, cv::FileStorage::READ);
        if (!fs.isOpened()) return Status::error(path + ": cannot read image list");
        const cv::FileNode n = fs.getFirstTopLevelNode();
        if (n.type() != cv::FileNode::SEQ) return Status::error(path + ": the first node must be a list of image names");
        for (const auto& item : n) names.push_back(static_cast<std::string>(item));
    } catch (const cv::Exception& e) {
        return Status::error(path + ": cannot parse image list: " + e.what());
    }
    if (names.size() % 2 != 0) return Status::error(path + ": odd number of images; expected left, right pairs");
    const auto dir = std::filesystem::path(path).parent_path();
    std::vector<std::pair<std::string, std::string>> pairs;
    for (std::size_t i = 0; i + 1 < names.size(); i += 2) {
        auto resolve = [&](const std::string& n) { return std::filesystem::path(n).is_absolute() ? n : (dir / n).string(); };
        pairs.emplace_back(resolve(names[i]), resolve(names[i + 1]));
    }
    return pairs;
}

Result<CalibrationReport> calibrateStereo(const std::vector<std::pair<std::string, std::string>>& pairs, const ChessboardSpec& board) {
    CalibrationReport report;
    std::vector<std::vector<cv::Point2f>> cornersL, cornersR;
    cv::Size size;
    auto find = [&](const std::string& path, std::vector<cv::Point2f>& corners, std::string& why) -> bool {
        auto decoded = decodeImageFile(path, cv::IMREAD_GRAYSCALE);
        if (!decoded) {
            why = decoded.error();
            return false;
        }
        const cv::Mat img = std::move(*decoded);
        if (size.empty()) size = img.size();
        if (img.size() != size) {
            why = path + ": size differs from the first image";
            return false;
        }
        if (!cv::findChessboardCorners(img, board.innerCorners, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
            why = path + ": chessboard " + std::to_string(board.innerCorners.width) + "x" + std::to_string(board.innerCorners.height) +
                  " not found";
            return false;
        }
        cv::cornerSubPix(img, corners, {11, 11}, {-1, -1}, {cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01});
        return true;
    };
    for (const auto& [l, r] : pairs) {
        std::vector<cv::Point2f> cl, cr;
        std::string why;
        if (find(l, cl, why) && find(r, cr, why)) {
            cornersL.push_back(std::move(cl));
            cornersR.push_back(std::move(cr));
        } else {
            report.skipped.push_back(why);
        }
    }
    if (cornersL.size() < 3)
        return Status::error("calibration needs the chessboard in at least 3 pairs, found it in " + std::to_string(cornersL.size()) +
                             (report.skipped.empty() ? "" : " (first problem: " + report.skipped.front() + ")"));
    std::vector<cv::Point3f> boardPoints;
    for (int y = 0; y < board.innerCorners.height; ++y)
        for (int x = 0; x < board.innerCorners.width; ++x)
            boardPoints.emplace_back(static_cast<float>(x * board.squareSizeM), static_cast<float>(y * board.squareSizeM), 0.f);
    std::vector<std::vector<cv::Point3f>> objectPoints(cornersL.size(), boardPoints);

    StereoCalibration& c = report.calibration;
    c.imageSize = size;
    c.origin = "chessboard calibration";
    std::vector<cv::Mat> rv, tv;
    try {
        report.rmsLeft = cv::calibrateCamera(objectPoints, cornersL, size, c.K1, c.D1, rv, tv);
        report.rmsRight = cv::calibrateCamera(objectPoints, cornersR, size, c.K2, c.D2, rv, tv);
        cv::Mat E, F;
        report.rmsStereo = cv::stereoCalibrate(objectPoints, cornersL, cornersR, c.K1, c.D1, c.K2, c.D2, size, c.R, c.T, E, F,
                                               cv::CALIB_FIX_INTRINSIC,
                                               {cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-6});
    } catch (const cv::Exception& e) {
        return Status::error(std::string("stereo calibration failed: ") + e.what());
    }
    c.T = c.T.reshape(1, 3);
    report.pairsUsed = static_cast<int>(cornersL.size());
    return report;
}

}  // namespace parallax::calib
