#include "views2d/plot_axes.hpp"

#include <QPainter>
#include <algorithm>
#include <cmath>

namespace parallax::ui {

double niceTickStep(double span, int maxTicks) {
    if (!(span > 0) || maxTicks < 1) return 1;
    const double raw = span / maxTicks;
    const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
    for (const double m : {1.0, 2.0, 5.0})
        if (m * magnitude >= raw) return m * magnitude;
    return 10 * magnitude;
}

namespace {
QString tickText(double value, double step) {
    const int decimals = step >= 1 ? 0 : static_cast<int>(std::ceil(-std::log10(step)));
    return QString::number(value, 'f', decimals);
}
}  // namespace

QImage framedPlot(const QImage& plot, const PlotAxis& x, const PlotAxis& y, const QString& caption, QColor captionColour) {
    if (plot.isNull()) return plot;
    // Text scales with the plot (the view scales the whole image to its size): about 1/28 of the longer side.
    const int fontPx = std::max(9, std::max(plot.width(), plot.height()) / 28);
    QFont font;
    font.setPixelSize(fontPx);
    const QFontMetrics fm(font);
    const double yEnd = y.start + y.perPixel * plot.height();
    const double yStep = niceTickStep(std::abs(yEnd - y.start), std::max(2, plot.height() / (3 * fontPx)));
    const int left = fm.horizontalAdvance(tickText(std::max(std::abs(y.start), std::abs(yEnd)), yStep)) + fm.height() + 10;
    const int bottom = 2 * fm.height() + 8 + (caption.isEmpty() ? 0 : fm.height() + 6);
    QImage out(plot.width() + left + 8, plot.height() + bottom + 6, QImage::Format_RGB32);
    out.fill(QColor(24, 24, 28));
    QPainter p(&out);
    p.setFont(font);
    const QPoint origin(left, 6);
    p.drawImage(origin, plot);
    p.setPen(QColor(200, 200, 200));
    p.drawRect(QRect(origin, plot.size()).adjusted(-1, -1, 0, 0));
    auto ticks = [](const PlotAxis& a, int pixels, double step, auto&& draw) {
        const double end = a.start + a.perPixel * pixels;
        const double lo = std::min(a.start, end), hi = std::max(a.start, end);
        for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9; v += step) draw(v, (v - a.start) / a.perPixel);
    };
    ticks(y, plot.height(), yStep, [&](double v, double py) {
        const int yy = origin.y() + static_cast<int>(std::lround(py));
        p.drawLine(left - 5, yy, left - 1, yy);
        const QString t = tickText(v, yStep);
        p.drawText(left - 7 - fm.horizontalAdvance(t), yy + fm.ascent() / 2 - 1, t);
    });
    const double xEnd = x.start + x.perPixel * plot.width();
    const double xStep = niceTickStep(std::abs(xEnd - x.start), std::max(2, plot.width() / (5 * fontPx)));
    const int axisY = origin.y() + plot.height();
    ticks(x, plot.width(), xStep, [&](double v, double px) {
        const int xx = left + static_cast<int>(std::lround(px));
        p.drawLine(xx, axisY, xx, axisY + 4);
        const QString t = tickText(v, xStep);
        const int tw = fm.horizontalAdvance(t);
        p.drawText(std::clamp(xx - tw / 2, 0, out.width() - tw), axisY + 4 + fm.ascent(), t);
    });
    p.drawText(QRect(left, axisY + 6 + fm.height(), plot.width(), fm.height()), Qt::AlignCenter, x.title);
    p.save();  // the y title reads bottom to top along the left edge
    p.translate(fm.ascent() / 2 + 2, origin.y() + plot.height() / 2.0);
    p.rotate(-90);
    p.drawText(QRect(-plot.height() / 2, -fm.ascent(), plot.height(), fm.height()), Qt::AlignCenter, y.title);
    p.restore();
    if (!caption.isEmpty()) {
        p.setPen(captionColour);
        p.drawText(QRect(4, out.height() - fm.height() - 6, out.width() - 8, fm.height() + 2), Qt::AlignLeft | Qt::AlignVCenter,
                   fm.elidedText(caption, Qt::ElideRight, out.width() - 8));
    }
    return out;
}

}  // namespace parallax::ui
