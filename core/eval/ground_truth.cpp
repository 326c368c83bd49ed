#include "eval/ground_truth.hpp"

#include <cmath>
#include <filesystem>
#include <limits>
#include <opencv2/imgcodecs.hpp>

#include "base/image_header.hpp"
#include "base/pfm.hpp"
#include "base/strings.hpp"

namespace parallax::eval {

Result<cv::Mat> readGroundTruth(const std::string& path, double scale) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) return Status::error(path + ": no such ground-truth file");
    if (!std::isfinite(scale) || scale < 0)
        return Status::error(path + ": ground-truth scale " + text::formatDouble(scale) + " is not a positive number");
    std::string ext = std::filesystem::path(path).extension().string();
    for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    constexpr float kUnknown = std::numeric_limits<float>::infinity();
    if (ext == ".pfm") {
        auto m = readPfm(path);
        if (!m) return m;
        cv::Mat d = *m;
        for (int y = 0; y < d.rows; ++y) {
            float* p = d.ptr<float>(y);
            for (int x = 0; x < d.cols; ++x)
                if (!std::isfinite(p[x])) p[x] = kUnknown;
        }
        return d;
    }
    auto decoded = decodeImageFile(path, cv::IMREAD_UNCHANGED, "ground truth");
    if (!decoded) return decoded.status();
    const cv::Mat raw = std::move(*decoded);
    if (raw.channels() != 1) return Status::error(path + ": ground truth must be a single-channel image");
    if (raw.depth() != CV_8U && raw.depth() != CV_16U) return Status::error(path + ": ground truth must be 8-bit or 16-bit");
    if (scale == 0)
        return Status::error(path + ": a PNG/PGM ground truth needs its scale (disparity = value / scale; e.g. KITTI 256, "
                             "Tsukuba 16, Venus 8, Middlebury 2003 quarter size 4): give --scale, or scale: in the manifest");
    cv::Mat d(raw.size(), CV_32FC1);
    for (int y = 0; y < raw.rows; ++y) {
        float* out = d.ptr<float>(y);
        for (int x = 0; x < raw.cols; ++x) {
            const double v = raw.depth() == CV_8U ? raw.at<std::uint8_t>(y, x) : raw.at<std::uint16_t>(y, x);
            out[x] = v == 0 ? kUnknown : static_cast<float>(v / scale);
        }
    }
    return d;
}

Result<cv::Mat> readMask(const std::string& path) { return decodeImageFile(path, cv::IMREAD_GRAYSCALE, "mask"); }

}  // namespace parallax::eval
