#include "calib/calibration.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/core/persistence.hpp>
#include <sstream>

#include "base/atomic_file.hpp"
#include "base/strings.hpp"
#include "base/text_file.hpp"
#include "calib/dataset_calibrations.hpp"
#include "config/yaml_strict.hpp"

namespace parallax::calib {
namespace {

std::string readText(const std::string& path) {
    auto text = readTextFile(path, "calibration");
    return text ? *text : std::string();  // callers checked the file with checkReadableFile first
}

/// yaml-cpp refuses OpenCV's "%YAML:1.0" directive; drop it, keep line numbers.
std::string withoutOpenCvDirective(std::string text) {
    if (text::startsWith(text, "%YAML:")) text.replace(0, text.find('\n'), "");
    return text;
}

cv::Mat camera(double fx, double fy, double cx, double cy) {
    return (cv::Mat_<double>(3, 3) << fx, 0, cx, 0, fy, cy, 0, 0, 1);
}

Result<std::vector<double>> numbers(const YAML::Node& n, std::size_t count, const std::string& what) {
    std::vector<double> v;
    try {
        if (n && n.IsSequence()) {
            for (const auto& item : n) {
                if (item.IsSequence())
                    for (const auto& inner : item) v.push_back(inner.as<double>());
                else
                    v.push_back(item.as<double>());
            }
        } else if (n && n.IsMap() && n["data"]) {
            for (const auto& item : n["data"]) v.push_back(item.as<double>());
        }
    } catch (const YAML::Exception& e) {
        return Status::error(what + ": not a list of numbers (line " + std::to_string(e.mark.line + 1) + ")");
    }
    if (count && v.size() != count)
        return Status::error(what + ": expected " + std::to_string(count) + " numbers, found " + std::to_string(v.size()));
    return v;
}

/// [width, height] read as numbers: whole, positive and at most kMaxImageSide (checked before any cast).
Result<cv::Size> imageSizeFrom(const std::vector<double>& wh, const std::string& what) {
    for (const double v : wh)
        if (!(v >= 1 && v <= kMaxImageSide) || v != std::floor(v))
            return Status::error(what + ": " + text::formatDouble(v) + " is not an image side in pixels (1.." + std::to_string(kMaxImageSide) + ")");
    return cv::Size(static_cast<int>(wh[0]), static_cast<int>(wh[1]));
}

Result<YAML::Node> loadYaml(const std::string& path) { return yaml::loadSingleDocument(withoutOpenCvDirective(readText(path)), path); }

/// Kalibr and EuRoC files hold no self mask: one written into them would be ignored, so it is refused.
Status refuseSelfMaskKeys(const YAML::Node& root, const std::string& path) {
    for (CameraView view : kCameraViews)
        if (root[selfMaskKey(view)])
            return Status::error(path + ": " + selfMaskKey(view) + " is read only from an OpenCV calibration file; give the polygons with "
                                 "--self-mask FILE (or ?self_mask=FILE)");
    return Status::ok();
}

Result<StereoCalibration> fromKalibr(const YAML::Node& root, const std::string& path) {
    StereoCalibration c;
    c.origin = path;
    if (Status s = refuseSelfMaskKeys(root, path); !s) return s;
    cv::Mat K[2], D[2];
    for (int i = 0; i < 2; ++i) {
        const std::string cam = "cam" + std::to_string(i);
        const YAML::Node n = root[cam];
        if (!n) return Status::error(path + ": Kalibr camchain lacks '" + cam + "'");
        const std::string model = n["camera_model"] ? n["camera_model"].as<std::string>() : "pinhole";
        const std::string dist = n["distortion_model"] ? n["distortion_model"].as<std::string>() : "radtan";
        if (model != "pinhole") return Status::error(path + ": " + cam + ".camera_model '" + model + "' is not supported (pinhole only)");
        if (dist != "radtan" && dist != "radial-tangential")
            return Status::error(path + ": " + cam + ".distortion_model '" + dist + "' is not supported (radtan only)");
        auto in = numbers(n["intrinsics"], 4, path + ": " + cam + ".intrinsics");
        if (!in) return in.status();
        auto dc = numbers(n["distortion_coeffs"], 4, path + ": " + cam + ".distortion_coeffs");
        if (!dc) return dc.status();
        auto res = numbers(n["resolution"], 2, path + ": " + cam + ".resolution");
        if (!res) return res.status();
        K[i] = camera((*in)[0], (*in)[1], (*in)[2], (*in)[3]);
        D[i] = cv::Mat(*dc, true).reshape(1, 1);
        auto size = imageSizeFrom(*res, path + ": " + cam + ".resolution");
        if (!size) return size.status();
        if (i == 0) c.imageSize = *size;
        else if (*size != c.imageSize) return Status::error(path + ": cam0 and cam1 resolutions differ");
    }
    auto t = numbers(root["cam1"]["T_cn_cnm1"], 16, path + ": cam1.T_cn_cnm1");
    if (!t) return t.status();
    cv::Mat T4(4, 4, CV_64F, t->data());
    c.K1 = K[0];
    c.D1 = D[0];
    c.K2 = K[1];
    c.D2 = D[1];
    c.R = T4(cv::Rect(0, 0, 3, 3)).clone();
    c.T = T4(cv::Rect(3, 0, 1, 3)).clone();
    return c;
}

/// self_mask_left / self_mask_right of a FileStorage calibration: sequences of flat x, y sequences.
Status readSelfMask(const cv::FileStorage& fs, const std::string& path, SelfMask& mask) {
    // Other keys of a calibration file are ignored, but a misspelt mask would fly without the mask.
    for (const std::string& key : fs.root().keys())
        if (key.rfind("self_mask", 0) == 0 && key != selfMaskKey(CameraView::Left) && key != selfMaskKey(CameraView::Right))
            return Status::error(path + ": unknown key '" + key + "' (a self mask is self_mask_left and self_mask_right)");
    for (CameraView view : kCameraViews) {
        const cv::FileNode n = fs[selfMaskKey(view)];
        if (n.empty()) continue;
        const std::string where = path + ": " + selfMaskKey(view);
        if (!n.isSeq()) return Status::error(where + ": expected a list of polygons, each a list of x, y numbers");
        std::vector<std::vector<double>> flat;
        for (const cv::FileNode& polygon : n) {
            if (!polygon.isSeq()) return Status::error(where + ": expected a list of polygons, each a list of x, y numbers");
            flat.emplace_back();
            for (const cv::FileNode& v : polygon) {
                if (!v.isReal() && !v.isInt())
                    return Status::error(where + " polygon " + std::to_string(flat.size()) + ": a coordinate is not a number");
                flat.back().push_back(static_cast<double>(v));
            }
        }
        auto polygons = polygonsFrom(flat, where);
        if (!polygons) return polygons.status();
        mask.of(view) = std::move(*polygons);
        mask.origin = path;
    }
    return Status::ok();
}

/// An OpenCV FileStorage calibration; `text`, when given, is the file's content to parse instead of the file (a plain
/// YAML file given the header OpenCV's parser insists on).
Result<StereoCalibration> fromFileStorage(const std::string& path, const std::string* text = nullptr) {
    cv::FileStorage fs;
    try {
        const bool opened = text ? fs.open(*text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML)
                                 : fs.open(path, cv::FileStorage::READ);
        if (!opened) return Status::error(path + (text ? ": cannot read calibration" : ": cannot read calibration (not OpenCV YAML/XML)"));
    } catch (const cv::Exception& e) {
        return Status::error(path + ": cannot parse calibration: " + e.what());
    }
    StereoCalibration c;
    c.origin = path;
    auto readSize = [&]() -> Status {
        int w = 0, h = 0;
        if (!fs["image_width"].empty()) fs["image_width"] >> w;
        if (!fs["image_height"].empty()) fs["image_height"] >> h;
        if ((w <= 0 || h <= 0) && !fs["image_size"].empty()) {
            cv::Size s;
            fs["image_size"] >> s;
            w = s.width;
            h = s.height;
        }
        if (w <= 0 || h <= 0) return Status::error(path + ": missing image_width/image_height (or image_size)");
        c.imageSize = {w, h};
        return Status::ok();
    };
    try {
        if (!fs["focal_px"].empty()) {
            if (Status s = readSize(); !s) return s;
            double f = 0, b = 0, cx = 0, cy = 0;
            fs["focal_px"] >> f;
            fs["baseline_m"] >> b;
            fs["cx"] >> cx;
            fs["cy"] >> cy;
            if (!(f > 0) || !(b > 0)) return Status::error(path + ": focal_px and baseline_m must be positive");
            StereoCalibration r = rectifiedCalibration(c.imageSize, f, b, cx, cy);
            r.origin = path;
            if (Status s = readSelfMask(fs, path, r.selfMask); !s) return s;
            return r;
        }
        auto mat = [&](const char* a, const char* b, cv::Mat& out) -> Status {
            const cv::FileNode n = !fs[a].empty() ? fs[a] : b ? fs[b] : cv::FileNode();
            // OpenCV allocates rows x cols before it reads the data: a calibration matrix is at most 3x3
            // (distortion: up to 1x14), so larger declared sizes are refused before they are attempted.
            if (!n.empty() && n.isMap()) {
                const int rows = static_cast<int>(n["rows"]), cols = static_cast<int>(n["cols"]);
                if (rows < 0 || cols < 0 || static_cast<long long>(rows) * cols > 64)
                    return Status::error(path + ": " + n.name() + " declares " + std::to_string(rows) + "x" + std::to_string(cols) +
                                         ", not a calibration matrix");
            }
            if (!n.empty()) n >> out;
            if (out.empty()) return Status::error(path + ": missing " + std::string(a) + (b ? std::string(" (or ") + b + ")" : ""));
            out.convertTo(out, CV_64F);
            return Status::ok();
        };
        for (auto [a, b, m] : {std::tuple{"K1", "M1", &c.K1}, std::tuple{"D1", (const char*)nullptr, &c.D1},
                               std::tuple{"K2", "M2", &c.K2}, std::tuple{"D2", (const char*)nullptr, &c.D2},
                               std::tuple{"R", (const char*)nullptr, &c.R}, std::tuple{"T", (const char*)nullptr, &c.T}})
            if (Status s = mat(a, b, *m); !s) return s;
        if (Status s = readSize(); !s) return s;
        if (Status s = readSelfMask(fs, path, c.selfMask); !s) return s;
    } catch (const cv::Exception& e) {
        return Status::error(path + ": bad calibration value: " + e.what());
    }
    c.T = c.T.reshape(1, 3);
    return c;
}

}  // namespace

bool StereoCalibration::isRectified() const {
    if (K1.empty()) return false;
    const bool noDistortion = cv::countNonZero(D1 != 0) == 0 && cv::countNonZero(D2 != 0) == 0;
    const bool identityR = cv::norm(R, cv::Mat::eye(3, 3, CV_64F), cv::NORM_INF) < 1e-12;
    const bool sameK = cv::norm(K1, K2, cv::NORM_INF) < 1e-9;
    const bool alongX = std::abs(T.at<double>(1)) < 1e-12 && std::abs(T.at<double>(2)) < 1e-12;
    return noDistortion && identityR && sameK && alongX;
}

double StereoCalibration::baselineM() const { return T.empty() ? 0.0 : cv::norm(T); }

Status StereoCalibration::check() const {
    auto bad = [&](const char* name, const cv::Mat& m, int rows, int cols) -> Status {
        if (m.empty() || m.rows * m.cols != rows * cols || (rows > 1 && (m.rows != rows || m.cols != cols)))
            return Status::error(origin + ": " + name + " must be " + std::to_string(rows) + "x" + std::to_string(cols));
        if (!cv::checkRange(m)) return Status::error(origin + ": " + name + " holds a non-finite value");
        return Status::ok();
    };
    if (imageSize.width <= 0 || imageSize.height <= 0) return Status::error(origin + ": image size is empty");
    // Rectification maps are allocated from this size: refuse what no stereo camera delivers instead of trying.
    if (imageSize.width > kMaxImageSide || imageSize.height > kMaxImageSide)
        return Status::error(origin + ": image size " + std::to_string(imageSize.width) + "x" + std::to_string(imageSize.height) +
                             " is not plausible (at most " + std::to_string(kMaxImageSide) + " px per side)");
    for (auto [n, m] : {std::pair{"K1", &K1}, std::pair{"K2", &K2}, std::pair{"R", &R}})
        if (Status s = bad(n, *m, 3, 3); !s) return s;
    if (Status s = bad("T", T, 3, 1); !s) return s;
    for (auto [n, m] : {std::pair{"D1", &D1}, std::pair{"D2", &D2}}) {
        const int count = m->rows * m->cols;
        if (count != 4 && count != 5 && count != 8 && count != 12 && count != 14)
            return Status::error(origin + ": " + n + " must hold 4, 5, 8, 12 or 14 distortion coefficients");
    }
    for (auto [n, m] : {std::pair{"D1", &D1}, std::pair{"D2", &D2}})
        if (!cv::checkRange(*m)) return Status::error(origin + ": " + n + " holds a non-finite value");
    if (!(K1.at<double>(0, 0) > 0) || !(K2.at<double>(0, 0) > 0)) return Status::error(origin + ": focal length must be positive");
    if (!(baselineM() > 0)) return Status::error(origin + ": baseline T is zero");
    for (const auto& f : plausibility(*this))
        if (f.severity == Plausibility::Error) return Status::error(origin + ": " + f.message);
    return checkSelfMask(selfMask, imageSize, origin);
}

std::vector<std::string> StereoCalibration::warnings() const {
    std::vector<std::string> out;
    if (!check()) return out;
    for (const auto& f : plausibility(*this))
        if (f.severity == Plausibility::Warning) out.push_back(origin + ": " + f.message);
    // A vehicle fills a corner or a band of a view; a mask over most of one blinds the camera there without a word.
    for (CameraView view : kCameraViews) {
        const double share = coveredShare(selfMask.of(view), imageSize);
        if (share > kSelfMaskWarningShare)
            out.push_back((selfMask.origin.empty() ? origin : selfMask.origin) + ": " + selfMaskKey(view) + " covers " +
                          std::to_string(static_cast<int>(std::lround(100 * share))) + " % of the view; nothing is matched there");
    }
    return out;
}

namespace {
/// Six significant digits: "3", "0.1", "1e+30" (messages, not storage).
std::string num(double v) {
    std::ostringstream o;
    o << v;
    return o.str();
}
}  // namespace

std::vector<CalibrationFinding> plausibility(const StereoCalibration& c) {
    std::vector<CalibrationFinding> out;
    auto error = [&](std::string m) { out.push_back({Plausibility::Error, std::move(m)}); };
    auto warning = [&](std::string m) { out.push_back({Plausibility::Warning, std::move(m)}); };
    const double w = c.imageSize.width, h = c.imageSize.height;
    // Baseline: X_right = R X_left + T with the right camera at +x of the left, so T_x = -baseline < 0. A positive
    // T_x makes every disparity a negative depth (which wrapped to ~650 m in the uint16 sectors).
    const double b = c.baselineM(), tx = c.T.at<double>(0);
    if (!(b >= 1e-3 && b <= 100))
        error("baseline |T| = " + num(b) + " m is not a stereo camera's (1 mm .. 100 m)");
    else if (!(tx < 0))
        error("T_x = " + num(tx) + " m: the right camera must sit at +x of the left (T_x = -baseline < 0, OpenCV's X_right = R X_left + T); "
              "are the views swapped?");
    else if (-tx < 0.5 * b)
        error("T = (" + num(tx) + ", " + num(c.T.at<double>(1)) + ", " + num(c.T.at<double>(2)) +
              ") m is not a horizontal stereo pair (the baseline must lie mostly along x)");
    else if (b < 0.01 || b > 2)
        warning("baseline " + num(b) + " m is unusual for a drone's stereo camera (0.01 .. 2 m)");
    // Intrinsics: focal length within a field of view from ~0.6 to ~170 degrees, square-ish pixels, a camera
    // matrix of the pinhole form, the principal point on or near the image.
    for (auto [name, K] : {std::pair{"K1", &c.K1}, std::pair{"K2", &c.K2}}) {
        const double fx = K->at<double>(0, 0), fy = K->at<double>(1, 1), cx = K->at<double>(0, 2), cy = K->at<double>(1, 2);
        const std::string n = name;
        if (!(fx >= 0.05 * w && fx <= 100 * w))
            error(n + ": focal length fx = " + num(fx) + " px is not a camera's for an image " + num(w) + " px wide (" + num(0.05 * w) + " .. " +
                  num(100 * w) + ")");
        else if (!(fy > 0 && fy / fx >= 0.5 && fy / fx <= 2))
            error(n + ": fy = " + num(fy) + " px is not within a factor 2 of fx = " + num(fx) + " px");
        else if (std::abs(fy / fx - 1) > 0.1)
            warning(n + ": fy/fx = " + num(fy / fx) + " (pixels far from square)");
        if (K->at<double>(1, 0) != 0 || K->at<double>(2, 0) != 0 || K->at<double>(2, 1) != 0 || K->at<double>(2, 2) != 1)
            error(n + " is not a camera matrix (expected [fx s cx; 0 fy cy; 0 0 1])");
        if (!(cx >= -w && cx <= 2 * w && cy >= -h && cy <= 2 * h))
            error(n + ": principal point (" + num(cx) + ", " + num(cy) + ") px is far outside the " + num(w) + "x" + num(h) + " image");
        else if (!(cx >= 0 && cx <= w && cy >= 0 && cy <= h))
            warning(n + ": principal point (" + num(cx) + ", " + num(cy) + ") px lies outside the " + num(w) + "x" + num(h) + " image");
    }
    // R must be a rotation: orthonormal with determinant +1 (a reflection or a scaled matrix is not a camera pose).
    const cv::Mat RtR = c.R.t() * c.R;
    const double orthonormality = cv::norm(RtR, cv::Mat::eye(3, 3, CV_64F), cv::NORM_INF);
    if (!(orthonormality < 1e-3) || !(cv::determinant(c.R) > 0)) {
        error("R is not a rotation (|R^T R - I| = " + num(orthonormality) + ", det " + num(cv::determinant(c.R)) + ")");
    } else {
        const double cosAngle = std::clamp((cv::trace(c.R)[0] - 1) / 2, -1.0, 1.0);
        const double deg = std::acos(cosAngle) * 180 / CV_PI;
        // Rectification turns both views to a common direction: beyond ~45 deg apart they share little of the
        // scene, and past 90 deg the rectified focal length comes out negative (found by the plausibility fuzzer).
        if (deg > 45) error("the cameras are rotated " + num(deg) + " deg against each other: not a stereo pair (at most 45 deg)");
        else if (deg > 15) warning("the cameras are rotated " + num(deg) + " deg against each other (rectification will crop much)");
    }
    return out;
}

StereoCalibration rectifiedCalibration(cv::Size size, double f, double b, double cx, double cy) {
    StereoCalibration c;
    c.imageSize = size;
    c.K1 = camera(f, f, cx, cy);
    c.K2 = c.K1.clone();
    c.D1 = cv::Mat::zeros(1, 5, CV_64F);
    c.D2 = cv::Mat::zeros(1, 5, CV_64F);
    c.R = cv::Mat::eye(3, 3, CV_64F);
    c.T = (cv::Mat_<double>(3, 1) << -b, 0, 0);  // right camera sits at +b on x: X_right = X_left - b
    c.origin = "rectified input";
    return c;
}

namespace {

/// yaml-cpp throws on structure it did not expect (a subscript on a scalar, a sequence where a string was
/// asked for): every reader runs behind this, so malformed files become errors that name the file.
template <class F>
Result<StereoCalibration> guarded(const std::string& what, F&& read) {
    try {
        return read();
    } catch (const YAML::Exception& e) {
        return Status::error(what + ": malformed calibration: " + e.what());
    } catch (const std::exception& e) {  // cv::Exception, and std::length_error and the like from inside OpenCV
        return Status::error(what + ": malformed calibration: " + e.what());
    }
}

Result<StereoCalibration> readEuroc(const std::string& cam0, const std::string& cam1) {
    StereoCalibration c;
    c.origin = cam0 + "," + cam1;
    cv::Mat K[2], D[2], TBS[2];
    const std::string paths[2] = {cam0, cam1};
    for (int i = 0; i < 2; ++i) {
        if (!std::filesystem::exists(paths[i])) return Status::error(paths[i] + ": no such EuRoC sensor.yaml");
        auto root = loadYaml(paths[i]);
        if (!root) return root.status();
        const YAML::Node& n = *root;
        if (Status s = refuseSelfMaskKeys(n, paths[i]); !s) return s;
        if (n["camera_model"] && n["camera_model"].as<std::string>() != "pinhole")
            return Status::error(paths[i] + ": camera_model must be pinhole");
        if (n["distortion_model"] && n["distortion_model"].as<std::string>() != "radial-tangential")
            return Status::error(paths[i] + ": distortion_model must be radial-tangential");
        auto in = numbers(n["intrinsics"], 4, paths[i] + ": intrinsics");
        if (!in) return in.status();
        auto dc = numbers(n["distortion_coefficients"], 4, paths[i] + ": distortion_coefficients");
        if (!dc) return dc.status();
        auto res = numbers(n["resolution"], 2, paths[i] + ": resolution");
        if (!res) return res.status();
        auto t = numbers(n["T_BS"], 16, paths[i] + ": T_BS");
        if (!t) return t.status();
        K[i] = camera((*in)[0], (*in)[1], (*in)[2], (*in)[3]);
        D[i] = cv::Mat(*dc, true).reshape(1, 1);
        TBS[i] = cv::Mat(4, 4, CV_64F, t->data()).clone();
        auto size = imageSizeFrom(*res, paths[i] + ": resolution");
        if (!size) return size.status();
        if (i == 0) c.imageSize = *size;
        else if (*size != c.imageSize) return Status::error(c.origin + ": the two cameras' resolutions differ");
    }
    // T_BS maps sensor to body; cam0 -> cam1 is inv(T_BS1) * T_BS0 (docs/notes).
    const cv::Mat T10 = TBS[1].inv() * TBS[0];
    c.K1 = K[0];
    c.D1 = D[0];
    c.K2 = K[1];
    c.D2 = D[1];
    c.R = T10(cv::Rect(0, 0, 3, 3)).clone();
    c.T = T10(cv::Rect(3, 0, 1, 3)).clone();
    return c;
}

constexpr const char* kSingleEurocFile = "a single EuRoC sensor.yaml (one camera); give both as CAM0.yaml,CAM1.yaml";

Result<StereoCalibration> readCalibration(const std::string& path, cv::Size imageSize) {
    Result<StereoCalibration> result = Status::error(path + ": no calibration");
    const auto parts = text::split(path, ',');
    if (parts.size() == 2) {
        result = loadEurocCalibration(parts[0], parts[1]);
    } else {
        if (!std::filesystem::exists(path)) return Status::error(path + ": no such calibration file");
        if (Status s = checkReadableFile(path, "calibration"); !s) return s;
        const std::string content = readText(path);
        const bool openCvStorage = text::startsWith(content, "%YAML:") || content.find("<opencv_storage>") != std::string::npos;
        if (const auto format = detectDatasetFormat(content); format && !openCvStorage) {
            result = readDatasetCalibration(*format, content, path, imageSize);
        } else if (openCvStorage) {
            // EuRoC's sensor.yaml is OpenCV YAML too, one camera of the pair.
            const auto has = [&](const char* key) { return content.find(std::string("\n") + key + ":") != std::string::npos; };
            if (has("T_BS") && !has("K1") && !has("M1") && !has("focal_px")) return Status::error(path + ": " + kSingleEurocFile);
            result = fromFileStorage(path);
        } else {
            auto root = loadYaml(path);
            if (!root) return root.status();
            if (!root->IsMap()) return Status::error(path + ": not a calibration (expected a YAML mapping at the top level)");
            if ((*root)["cam0"] && (*root)["cam1"]) result = fromKalibr(*root, path);
            else if ((*root)["T_BS"]) return Status::error(path + ": " + kSingleEurocFile);
            else if ((*root)["schema_version"])
                return Status::error(path + ": a Parallax config (schema_version), not a calibration; give it as --config");
            else if (((*root)["self_mask_left"] || (*root)["self_mask_right"]) && !(*root)["K1"] && !(*root)["M1"] && !(*root)["focal_px"])
                return Status::error(path + ": a self mask (self_mask_left/right), not a calibration; give it as --self-mask");
            else {
                // Plain YAML with a calibration's keys: OpenCV's parser wants its own "%YAML:1.0" first line, in place of
                // a byte-order mark or another %YAML directive (a "---" after it is fine).
                std::string body = content;
                if (text::startsWith(body, "\xEF\xBB\xBF")) body.erase(0, 3);
                if (text::startsWith(body, "%YAML")) body.erase(0, std::min(body.size(), body.find('\n')));
                const std::string withHeader = "%YAML:1.0\n" + body;
                result = fromFileStorage(path, &withHeader);
            }
        }
    }
    if (!result) return result;
    if (Status s = result->check(); !s) return s;
    return result;
}

}  // namespace

Result<StereoCalibration> loadEurocCalibration(const std::string& cam0, const std::string& cam1) {
    return guarded(cam0 + "," + cam1, [&] { return readEuroc(cam0, cam1); });
}

Result<StereoCalibration> loadCalibration(const std::string& path, cv::Size imageSize) {
    return guarded(path, [&] { return readCalibration(path, imageSize); });
}

Status saveCalibration(const StereoCalibration& c, const std::string& path) {
    if (Status s = c.check(); !s) return s;
    std::string text;
    try {
        // Into memory first (YAML or XML by the path's extension), then one atomic write: never half a file.
        const std::string ext = std::filesystem::path(path).extension().string();
        const int format = ext == ".xml" || ext == ".XML" ? cv::FileStorage::FORMAT_XML : cv::FileStorage::FORMAT_YAML;
        cv::FileStorage fs(path, cv::FileStorage::WRITE | cv::FileStorage::MEMORY | format);
        if (!fs.isOpened()) return Status::error(path + ": cannot write calibration");
        fs << "image_width" << c.imageSize.width << "image_height" << c.imageSize.height;
        fs << "K1" << c.K1 << "D1" << c.D1 << "K2" << c.K2 << "D2" << c.D2 << "R" << c.R << "T" << c.T;
        for (CameraView view : kCameraViews) {
            const auto& polygons = c.selfMask.of(view);
            if (polygons.empty()) continue;
            fs << selfMaskKey(view) << "[";
            for (const Polygon& p : polygons) {
                fs << "[:";
                for (const cv::Point2f& q : p) fs << static_cast<double>(q.x) << static_cast<double>(q.y);
                fs << "]";
            }
            fs << "]";
        }
        text = fs.releaseAndGetString();
    } catch (const cv::Exception& e) {
        return Status::error(path + ": cannot write calibration: " + e.what());
    }
    return writeFileAtomically(path, text);
}

bool sameCameras(const StereoCalibration& a, const StereoCalibration& b) {
    auto eq = [](const cv::Mat& x, const cv::Mat& y) { return x.size() == y.size() && (x.empty() || cv::norm(x, y, cv::NORM_INF) == 0); };
    return a.imageSize == b.imageSize && eq(a.K1, b.K1) && eq(a.K2, b.K2) && eq(a.D1, b.D1) && eq(a.D2, b.D2) && eq(a.R, b.R) && eq(a.T, b.T);
}

bool sameCalibration(const StereoCalibration& a, const StereoCalibration& b) { return sameCameras(a, b) && a.selfMask == b.selfMask; }

}  // namespace parallax::calib
