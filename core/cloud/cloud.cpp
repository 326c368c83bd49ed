#include "cloud/cloud.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>
#include <pcl/filters/voxel_grid.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace parallax::cloud {
namespace {

using PclCloud = pcl::PointCloud<pcl::PointXYZRGB>;

const cv::Mat& turboLut() {
    static const cv::Mat lut = [] {
        cv::Mat ramp(1, 256, CV_8UC1);
        for (int i = 0; i < 256; ++i) ramp.at<std::uint8_t>(0, i) = static_cast<std::uint8_t>(i);
        cv::Mat colours;
        cv::applyColorMap(ramp, colours, cv::COLORMAP_TURBO);
        return colours;
    }();
    return lut;
}

cv::Vec3b intensityAt(const cv::Mat& image, int y, int x) {
    switch (image.type()) {
        case CV_8UC3: return image.at<cv::Vec3b>(y, x);
        case CV_8UC1: {
            const std::uint8_t v = image.at<std::uint8_t>(y, x);
            return {v, v, v};
        }
        case CV_16UC1: {
            const auto v = static_cast<std::uint8_t>(image.at<std::uint16_t>(y, x) >> 8);
            return {v, v, v};
        }
        default: return {200, 200, 200};
    }
}

PclCloud::Ptr toPcl(const std::vector<ColoredPoint>& points) {
    auto out = std::make_shared<PclCloud>();
    out->reserve(points.size());
    for (const ColoredPoint& p : points) {
        pcl::PointXYZRGB q(p.r, p.g, p.b);
        q.x = p.x;
        q.y = p.y;
        q.z = p.z;
        out->push_back(q);
    }
    return out;
}

}  // namespace

cv::Vec3b depthColor(float rangeM, float maxRangeM) {
    // Near = warm: index 255 at the camera, 0 at the far limit.
    const float t = std::clamp(1.0f - rangeM / std::max(maxRangeM, 1e-3f), 0.0f, 1.0f);
    return turboLut().at<cv::Vec3b>(0, static_cast<int>(std::lround(t * 255.0f)));
}

std::vector<ColoredPoint> buildCloud(const cv::Mat& points, const cv::Mat& image, const CloudOptions& options) {
    std::vector<ColoredPoint> raw;
    if (points.empty() || points.type() != CV_32FC3) return raw;
    const bool haveImage = !image.empty() && image.size() == points.size();
    raw.reserve(points.total() / 2);
    for (int y = 0; y < points.rows; ++y) {
        const auto* row = points.ptr<cv::Vec3f>(y);
        for (int x = 0; x < points.cols; ++x) {
            const cv::Vec3f& p = row[x];
            if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]) || std::abs(p[2]) >= 10000.0f || p[2] <= 0) continue;
            const float range = static_cast<float>(cv::norm(p));
            if (range > options.maxRangeM) continue;
            const cv::Vec3b bgr = options.colorBy == ColorBy::Depth ? depthColor(range, options.maxRangeM)
                                  : haveImage                      ? intensityAt(image, y, x)
                                                                   : cv::Vec3b(200, 200, 200);
            raw.push_back({p[0], p[1], p[2], bgr[2], bgr[1], bgr[0]});
        }
    }
    if (options.voxelLeafM <= 0 || raw.empty()) return raw;

    pcl::VoxelGrid<pcl::PointXYZRGB> grid;
    grid.setInputCloud(toPcl(raw));
    grid.setLeafSize(options.voxelLeafM, options.voxelLeafM, options.voxelLeafM);
    PclCloud filtered;
    grid.filter(filtered);  // averages position and colour of the points in each voxel
    std::vector<ColoredPoint> out;
    out.reserve(filtered.size());
    for (const auto& q : filtered) out.push_back({q.x, q.y, q.z, q.r, q.g, q.b});
    return out;
}

Status saveCloud(const std::vector<ColoredPoint>& cloud, const std::string& path) {
    const auto dot = path.rfind('.');
    const std::string ext = dot == std::string::npos ? std::string() : path.substr(dot);
    if (ext != ".pcd" && ext != ".ply") return Status::error(path + ": point cloud files end in .pcd or .ply");
    if (cloud.empty()) return Status::error(path + ": the cloud is empty (no valid disparity in this frame)");
    const PclCloud::Ptr pc = toPcl(cloud);
    const int rc = ext == ".pcd" ? pcl::io::savePCDFileBinary(path, *pc) : pcl::io::savePLYFileBinary(path, *pc);
    if (rc != 0) return Status::error(path + ": cannot write the point cloud (PCL error " + std::to_string(rc) + ")");
    return Status::ok();
}

}  // namespace parallax::cloud
