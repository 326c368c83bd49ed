#include "calib/self_mask.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "base/atomic_file.hpp"
#include "base/strings.hpp"
#include "base/text_file.hpp"
#include "config/yaml_strict.hpp"

namespace parallax::calib {

const char* selfMaskKey(CameraView view) { return view == CameraView::Left ? "self_mask_left" : "self_mask_right"; }

Result<std::vector<Polygon>> polygonsFrom(const std::vector<std::vector<double>>& flat, const std::string& where) {
    std::vector<Polygon> out;
    for (std::size_t i = 0; i < flat.size(); ++i) {
        const auto& xy = flat[i];
        const std::string which = where + " polygon " + std::to_string(i + 1);
        if (xy.size() % 2 != 0) return Status::error(which + ": an odd count of numbers (" + std::to_string(xy.size()) + "); give x, y pairs");
        if (xy.size() < 6) return Status::error(which + ": " + std::to_string(xy.size() / 2) + " points; a polygon needs at least 3");
        Polygon p;
        for (std::size_t k = 0; k < xy.size(); k += 2) {
            if (!std::isfinite(xy[k]) || !std::isfinite(xy[k + 1])) return Status::error(which + ": a coordinate is not a finite number");
            p.emplace_back(static_cast<float>(xy[k]), static_cast<float>(xy[k + 1]));
        }
        out.push_back(std::move(p));
    }
    return out;
}

Status checkSelfMask(const SelfMask& mask, cv::Size size, const std::string& calibrationOrigin) {
    const std::string& origin = mask.origin.empty() ? calibrationOrigin : mask.origin;
    if (!mask.drawnFor.empty() && mask.drawnFor != size)
        return Status::error(origin + ": drawn for " + std::to_string(mask.drawnFor.width) + "x" + std::to_string(mask.drawnFor.height) +
                             " images, but the camera gives " + std::to_string(size.width) + "x" + std::to_string(size.height));
    for (CameraView view : kCameraViews) {
        const auto& polygons = mask.of(view);
        for (std::size_t i = 0; i < polygons.size(); ++i)
            for (const cv::Point2f& p : polygons[i])
                if (!(p.x >= 0 && p.y >= 0 && p.x <= size.width && p.y <= size.height))
                    return Status::error(origin + ": " + selfMaskKey(view) + " polygon " + std::to_string(i + 1) + " has the point (" +
                                         text::formatDouble(p.x) + ", " + text::formatDouble(p.y) + ") outside the " +
                                         std::to_string(size.width) + "x" + std::to_string(size.height) +
                                         " image (drawn for another camera or resolution?)");
    }
    return Status::ok();
}

Result<SelfMask> loadSelfMask(const std::string& path) {
    auto text = readTextFile(path, "self mask");
    if (!text) return text.status();
    // An image mask (what some SDKs take) is the first thing people try: say what this one is instead of a YAML error.
    if (text->find('\0') != std::string::npos || text->rfind("\x89PNG", 0) == 0)
        return Status::error(path + ": an image or other binary file; a self mask is a YAML file of polygons (self_mask_left, "
                             "self_mask_right: lists of x, y in raw image px)");
    auto root = yaml::loadSingleDocument(*text, path);
    if (!root) return root.status();
    if (!root->IsMap()) return Status::error(path + ": not a self mask (expected self_mask_left and/or self_mask_right)");
    SelfMask mask;
    mask.origin = path;
    if ((*root)["image_width"] || (*root)["image_height"]) {
        try {
            mask.drawnFor = {(*root)["image_width"].as<int>(), (*root)["image_height"].as<int>()};
        } catch (const YAML::Exception&) {
            return Status::error(path + ": image_width and image_height must both be given, as whole numbers of px");
        }
        if (mask.drawnFor.width <= 0 || mask.drawnFor.height <= 0)
            return Status::error(path + ": image_width and image_height must be positive");
    }
    for (CameraView view : kCameraViews) {
        const YAML::Node n = (*root)[selfMaskKey(view)];
        if (!n) continue;
        const std::string where = path + ": " + selfMaskKey(view);
        std::vector<std::vector<double>> flat;
        try {
            if (!n.IsSequence()) return Status::error(where + ": expected a list of polygons, each a list of x, y numbers");
            for (const auto& polygon : n) {
                if (!polygon.IsSequence()) return Status::error(where + ": expected a list of polygons, each a list of x, y numbers");
                flat.emplace_back();
                for (const auto& v : polygon) flat.back().push_back(v.as<double>());
            }
        } catch (const YAML::Exception& e) {
            return Status::error(where + ": not a number (line " + std::to_string(e.mark.line + 1) + ")");
        }
        auto polygons = polygonsFrom(flat, where);
        if (!polygons) return polygons.status();
        mask.of(view) = std::move(*polygons);
    }
    for (auto it = root->begin(); it != root->end(); ++it) {
        const std::string key = it->first.IsScalar() ? it->first.Scalar() : "(not a name, line " + std::to_string(it->first.Mark().line + 1) + ")";
        if (key != selfMaskKey(CameraView::Left) && key != selfMaskKey(CameraView::Right) && key != "image_width" && key != "image_height")
            return Status::error(path + ": unknown key '" + key + "' (a self mask holds self_mask_left, self_mask_right and optionally "
                                 "image_width, image_height)");
    }
    if (mask.empty()) return Status::error(path + ": no polygon (give self_mask_left and/or self_mask_right)");
    return mask;
}

std::string formatSelfMask(const SelfMask& mask, const std::string& comment) {
    std::string out;
    if (!comment.empty())
        for (const std::string& line : text::split(comment, '\n')) out += "# " + line + "\n";
    if (!mask.drawnFor.empty())
        out += "image_width: " + std::to_string(mask.drawnFor.width) + "\nimage_height: " + std::to_string(mask.drawnFor.height) + "\n";
    for (CameraView view : kCameraViews) {
        if (mask.of(view).empty()) continue;
        out += std::string(selfMaskKey(view)) + ":\n";
        // To 1/100 px, in any locale: printf's %f writes "600,25" where the desk app's Qt set a German LC_NUMERIC, which
        // would read back as two numbers.
        auto coordinate = [](float v) { return text::formatDouble(std::round(static_cast<double>(v) * 100) / 100); };
        for (const Polygon& polygon : mask.of(view)) {
            std::string xy;
            for (const cv::Point2f& q : polygon) xy += (xy.empty() ? "" : ", ") + coordinate(q.x) + ", " + coordinate(q.y);
            out += "  - [" + xy + "]\n";
        }
    }
    return out;
}

Status saveSelfMask(const std::string& path, const SelfMask& mask, const std::string& comment) {
    if (mask.empty()) return Status::error(path + ": not written: the self mask has no polygon");
    return writeFileAtomically(path, formatSelfMask(mask, comment));
}

cv::Mat rasterise(const std::vector<Polygon>& polygons, cv::Size size) {
    cv::Mat out = cv::Mat::zeros(size, CV_8U);
    // Eighth-pixel fixed point: cv::fillPoly takes integer points, and 3 fractional bits keep a drawn edge where it was.
    constexpr int kShift = 3;
    std::vector<std::vector<cv::Point>> fixed;
    for (const Polygon& p : polygons) {
        fixed.emplace_back();
        for (const cv::Point2f& q : p) fixed.back().emplace_back(cvRound(q.x * (1 << kShift)), cvRound(q.y * (1 << kShift)));
    }
    if (!fixed.empty()) {
        cv::fillPoly(out, fixed, cv::Scalar(255), cv::LINE_8, kShift);
        cv::polylines(out, fixed, true, cv::Scalar(255), 1, cv::LINE_8, kShift);
    }
    return out;
}

std::string describeSelfMask(const SelfMask& mask, cv::Size size) {
    auto share = [&](const std::vector<Polygon>& p) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.1f %%", 100 * coveredShare(p, size));
        return std::string(buf);
    };
    return "self mask" + (mask.origin.empty() ? std::string() : " " + mask.origin) + ": left " + std::to_string(mask.left.size()) +
           " polygon(s), " + share(mask.left) + " of the raw view; right " + std::to_string(mask.right.size()) + " polygon(s), " +
           share(mask.right);
}

double coveredShare(const std::vector<Polygon>& polygons, cv::Size size) {
    if (size.area() == 0) return 0;
    return static_cast<double>(cv::countNonZero(rasterise(polygons, size))) / size.area();
}

}  // namespace parallax::calib
