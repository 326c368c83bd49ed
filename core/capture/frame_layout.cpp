#include "capture/frame_layout.hpp"

namespace parallax::capture {

Result<Layout> parseLayout(const std::string& name, const std::string& context) {
    if (name == "sbs" || name.empty()) return Layout::SideBySide;
    if (name == "tb") return Layout::TopBottom;
    return Status::error(context + ": layout '" + name + "' is not sbs or tb");
}

Status splitViews(const cv::Mat& combined, Layout layout, cv::Mat& left, cv::Mat& right, const std::string& context) {
    if (layout == Layout::SideBySide) {
        if (combined.cols % 2 != 0)
            return Status::error(context + ": side-by-side frame width " + std::to_string(combined.cols) + " is odd");
        const int w = combined.cols / 2;
        left = combined.colRange(0, w).clone();
        right = combined.colRange(w, 2 * w).clone();
    } else {
        if (combined.rows % 2 != 0)
            return Status::error(context + ": top-bottom frame height " + std::to_string(combined.rows) + " is odd");
        const int h = combined.rows / 2;
        left = combined.rowRange(0, h).clone();
        right = combined.rowRange(h, 2 * h).clone();
    }
    return Status::ok();
}

}  // namespace parallax::capture
