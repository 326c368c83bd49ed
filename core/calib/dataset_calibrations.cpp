#include "calib/dataset_calibrations.hpp"

#include <cmath>
#include <charconv>
#include <map>
#include <sstream>
#include <vector>

#include "base/strings.hpp"

namespace parallax::calib {
namespace {

/// The whole token as a number, in any locale (strtod follows LC_NUMERIC, which the GUI's Qt sets from the
/// environment: "7.2e+02" would stop at the '.' under a German locale).
bool parseNumber(const std::string& token, double& out) {
    const char* begin = token.data();
    if (!token.empty() && token[0] == '+') ++begin;  // from_chars takes no leading '+'
    const auto [end, ec] = std::from_chars(begin, token.data() + token.size(), out);
    return ec == std::errc() && end == token.data() + token.size();
}

/// "KEY: n n n ..." files (KITTI, Karlsruhe): each key with the numbers that follow it, across line breaks
/// (the KITTI excerpts people pass around put a matrix on the lines under its key). A key whose value is
/// not numbers (calib_time: 09-Mar-2010 ...) maps to an empty list.
std::map<std::string, std::vector<double>> colonKeyedNumbers(const std::string& text) {
    std::map<std::string, std::vector<double>> out;
    std::istringstream in(text);
    std::string token, key;
    bool numeric = false;
    while (in >> token) {
        if (token.size() > 1 && token.back() == ':') {
            key = token.substr(0, token.size() - 1);
            out[key].clear();
            numeric = true;
            continue;
        }
        if (key.empty() || !numeric) continue;
        double v = 0;
        if (!parseNumber(token, v)) {  // not a number: this key holds text
            out[key].clear();
            numeric = false;
            continue;
        }
        out[key].push_back(v);
    }
    return out;
}

/// Middlebury 2014: "key=value" lines; matrices as "[a b c; d e f; g h i]".
std::map<std::string, std::vector<double>> equalsKeyedNumbers(const std::string& text) {
    std::map<std::string, std::vector<double>> out;
    std::istringstream lines(text);
    std::string line;
    while (std::getline(lines, line)) {
        const auto eq = line.find('=');
        if (eq == std::string::npos) continue;
        std::string value = line.substr(eq + 1);
        for (char& c : value)
            if (c == '[' || c == ']' || c == ';') c = ' ';
        std::istringstream in(value);
        std::vector<double> numbers;
        std::string token;
        bool numeric = true;
        while (in >> token) {
            double v = 0;
            if (!parseNumber(token, v)) numeric = false;
            numbers.push_back(v);
        }
        out[text::trim(line.substr(0, eq))] = numeric ? numbers : std::vector<double>{};
    }
    return out;
}

using Keyed = std::map<std::string, std::vector<double>>;

Result<std::vector<double>> field(const Keyed& keyed, const std::string& key, std::size_t count, const std::string& path) {
    const auto it = keyed.find(key);
    if (it == keyed.end()) return Status::error(path + ": missing " + key);
    if (it->second.size() != count)
        return Status::error(path + ": " + key + " must hold " + std::to_string(count) + " numbers, found " + std::to_string(it->second.size()));
    for (const double v : it->second)
        if (!std::isfinite(v)) return Status::error(path + ": " + key + " holds a non-finite value");
    return it->second;
}

Result<cv::Size> sizeFrom(double w, double h, const std::string& what) {
    for (const double v : {w, h})
        if (!(v >= 1 && v <= kMaxImageSide) || v != std::floor(v))
            return Status::error(what + ": " + text::formatDouble(v) + " is not an image side in pixels (1.." + std::to_string(kMaxImageSide) + ")");
    return cv::Size(static_cast<int>(w), static_cast<int>(h));
}

/// A rectified pair from its two 3x4 projection matrices (row-major): P = K [I | t] with P[0][3] = f tx, so the
/// baseline is (P_left[0][3] - P_right[0][3]) / f. Both must share f and the principal point.
Result<StereoCalibration> fromProjections(const std::vector<double>& left, const std::vector<double>& right, const std::string& leftKey,
                                          const std::string& rightKey, cv::Size size, const std::string& path) {
    const double f = left[0], cx = left[2], cy = left[6];
    if (!(f > 0)) return Status::error(path + ": " + leftKey + " has focal length " + text::formatDouble(f) + " px; it must be positive");
    const double tolerance = 1e-6 * f;
    if (std::abs(right[0] - f) > tolerance || std::abs(right[5] - left[5]) > tolerance || std::abs(right[2] - cx) > tolerance ||
        std::abs(right[6] - cy) > tolerance)
        return Status::error(path + ": " + leftKey + " and " + rightKey +
                             " differ in focal length or principal point: not a rectified pair (rectify first, or give both raw cameras)");
    const double baseline = (left[3] - right[3]) / f;
    if (!(baseline > 0))
        return Status::error(path + ": " + rightKey + " is not to the right of " + leftKey + " (baseline " + text::formatDouble(baseline) +
                             " m from their fourth columns): the cameras are swapped or not a stereo pair");
    if (size.empty())
        return Status::error(path + ": the file gives no image size; open it with the source it belongs to (run --source URI --calibration " +
                             path + "), or give the size (export --image-size WxH)");
    StereoCalibration c = rectifiedCalibration(size, f, baseline, cx, cy);
    c.origin = path;
    return c;
}

Result<StereoCalibration> readKittiCamToCam(const Keyed& keyed, const std::string& path, cv::Size size) {
    // The stereo benchmark's images are the colour pair image_2 / image_3: prefer it, else the grey pair 0 / 1.
    const bool colour = keyed.count("P_rect_02") && keyed.count("P_rect_03");
    const std::string a = colour ? "02" : "00", b = colour ? "03" : "01";
    auto left = field(keyed, "P_rect_" + a, 12, path);
    if (!left) return left.status();
    auto right = field(keyed, "P_rect_" + b, 12, path);
    if (!right) return right.status();
    if (keyed.count("S_rect_" + a)) {
        auto s = field(keyed, "S_rect_" + a, 2, path);
        if (!s) return s.status();
        auto fileSize = sizeFrom((*s)[0], (*s)[1], path + ": S_rect_" + a);
        if (!fileSize) return fileSize.status();
        size = *fileSize;
    }
    return fromProjections(*left, *right, "P_rect_" + a, "P_rect_" + b, size, path);
}

Result<StereoCalibration> readKittiOdometry(const Keyed& keyed, const std::string& path, cv::Size size) {
    // The odometry benchmark's main pair is the grey image_0 / image_1.
    auto left = field(keyed, "P0", 12, path);
    if (!left) return left.status();
    auto right = field(keyed, "P1", 12, path);
    if (!right) return right.status();
    return fromProjections(*left, *right, "P0", "P1", size, path);
}

Result<StereoCalibration> readKarlsruhe(const Keyed& keyed, const std::string& path) {
    // The published images are the roi crop of the rectified views, which P1_roi / P2_roi describe.
    auto left = field(keyed, "P1_roi", 12, path);
    if (!left) return left.status();
    auto right = field(keyed, "P2_roi", 12, path);
    if (!right) return right.status();
    auto roi = field(keyed, "roi", 4, path);  // x_first x_last y_first y_last, inclusive
    if (!roi) return roi.status();
    auto size = sizeFrom((*roi)[1] - (*roi)[0] + 1, (*roi)[3] - (*roi)[2] + 1, path + ": roi");
    if (!size) return size.status();
    return fromProjections(*left, *right, "P1_roi", "P2_roi", *size, path);
}

Result<StereoCalibration> readMiddlebury(const Keyed& keyed, const std::string& path) {
    auto cam0 = field(keyed, "cam0", 9, path);
    if (!cam0) return cam0.status();
    auto cam1 = field(keyed, "cam1", 9, path);
    if (!cam1) return cam1.status();
    auto baseline = field(keyed, "baseline", 1, path);
    if (!baseline) return baseline.status();
    auto width = field(keyed, "width", 1, path);
    if (!width) return width.status();
    auto height = field(keyed, "height", 1, path);
    if (!height) return height.status();
    auto size = sizeFrom((*width)[0], (*height)[0], path + ": width/height");
    if (!size) return size.status();
    if (!((*baseline)[0] > 0)) return Status::error(path + ": baseline " + text::formatDouble((*baseline)[0]) + " mm must be positive");
    // Rectified, but the right principal point sits doffs px to the right: the rectifier aligns the two, which
    // turns Middlebury's d + doffs into Parallax's disparity.
    StereoCalibration c;
    c.imageSize = *size;
    c.K1 = cv::Mat(3, 3, CV_64F, cam0->data()).clone();
    c.K2 = cv::Mat(3, 3, CV_64F, cam1->data()).clone();
    c.D1 = cv::Mat::zeros(1, 5, CV_64F);
    c.D2 = cv::Mat::zeros(1, 5, CV_64F);
    c.R = cv::Mat::eye(3, 3, CV_64F);
    c.T = (cv::Mat_<double>(3, 1) << -(*baseline)[0] / 1000.0, 0, 0);  // mm; the right camera at +B on x
    c.origin = path;
    if (keyed.count("doffs")) {
        auto doffs = field(keyed, "doffs", 1, path);
        if (!doffs) return doffs.status();
        if (std::abs(c.K2.at<double>(0, 2) - c.K1.at<double>(0, 2) - (*doffs)[0]) > 0.01)
            return Status::error(path + ": doffs " + text::formatDouble((*doffs)[0]) + " is not cam1's cx minus cam0's");
    }
    return c;
}

/// Whether a line of `text` starts (after blanks) with `key` followed by `separator`, blanks allowed between.
bool hasKey(const std::string& text, const std::string& key, char separator) {
    std::istringstream lines(text);
    std::string line;
    while (std::getline(lines, line)) {
        const std::string trimmed = text::trim(line);
        if (trimmed.compare(0, key.size(), key) != 0) continue;
        const std::string rest = text::trim(trimmed.substr(key.size()));
        if (!rest.empty() && rest[0] == separator) return true;
    }
    return false;
}

}  // namespace

std::optional<DatasetFormat> detectDatasetFormat(const std::string& text) {
    for (const char* key : {"P_rect_00", "P_rect_01", "P_rect_02", "P_rect_03"})
        if (hasKey(text, key, ':')) return DatasetFormat::KittiCamToCam;
    if (hasKey(text, "P1_roi", ':')) return DatasetFormat::Karlsruhe;
    if (hasKey(text, "P0", ':') && hasKey(text, "P1", ':')) return DatasetFormat::KittiOdometry;
    if (hasKey(text, "cam0", '=') && hasKey(text, "baseline", '=')) return DatasetFormat::Middlebury2014;
    return std::nullopt;
}

Result<StereoCalibration> readDatasetCalibration(DatasetFormat format, const std::string& text, const std::string& path, cv::Size size) {
    switch (format) {
        case DatasetFormat::KittiCamToCam: return readKittiCamToCam(colonKeyedNumbers(text), path + " (KITTI calib_cam_to_cam)", size);
        case DatasetFormat::KittiOdometry: return readKittiOdometry(colonKeyedNumbers(text), path + " (KITTI odometry calib)", size);
        case DatasetFormat::Karlsruhe: return readKarlsruhe(colonKeyedNumbers(text), path + " (Karlsruhe calib)");
        case DatasetFormat::Middlebury2014: return readMiddlebury(equalsKeyedNumbers(text), path + " (Middlebury 2014 calib)");
    }
    return Status::error(path + ": unknown calibration format");
}

}  // namespace parallax::calib
