#pragma once
/// How the two views share one image: side by side (left half = left view) or top-bottom.
#include <string>

#include <opencv2/core/mat.hpp>

#include "base/status.hpp"

namespace parallax::capture {

enum class Layout { SideBySide, TopBottom };

Result<Layout> parseLayout(const std::string& name, const std::string& context);
/// Splits a combined frame into deep copies of both views; fails on an odd width (sbs) or height (tb).
Status splitViews(const cv::Mat& combined, Layout layout, cv::Mat& left, cv::Mat& right, const std::string& context);

}  // namespace parallax::capture
