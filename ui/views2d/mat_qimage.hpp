#pragma once
#include <QImage>
#include <opencv2/core/mat.hpp>

namespace parallax::ui {

/// Deep-copies an 8-bit grey or BGR cv::Mat (16-bit is scaled down) into a QImage.
QImage toQImage(const cv::Mat& mat);

}  // namespace parallax::ui
