#include "views2d/mat_qimage.hpp"

#include <opencv2/imgproc.hpp>

namespace parallax::ui {

QImage toQImage(const cv::Mat& in) {
    if (in.empty()) return {};
    cv::Mat m = in;
    if (m.depth() == CV_16U) m.convertTo(m, CV_8U, 1.0 / 256.0);
    if (m.channels() == 1) {
        QImage img(m.data, m.cols, m.rows, static_cast<int>(m.step), QImage::Format_Grayscale8);
        return img.copy();
    }
    cv::Mat rgb;
    cv::cvtColor(m, rgb, m.channels() == 4 ? cv::COLOR_BGRA2RGB : cv::COLOR_BGR2RGB);
    QImage img(rgb.data, rgb.cols, rgb.rows, static_cast<int>(rgb.step), QImage::Format_RGB888);
    return img.copy();
}

}  // namespace parallax::ui
