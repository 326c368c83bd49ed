#pragma once
/// Axes for the plot views: tick steps a person reads at a glance (1, 2 or 5 times a power of ten) and a frame
/// with ticks, numbers and axis titles around a plot image.
#include <QImage>
#include <QString>

namespace parallax::ui {

/// The smallest of 1, 2, 5 x 10^n that splits `span` into at most about `maxTicks` steps.
double niceTickStep(double span, int maxTicks);

/// One axis of a plot image: the value at pixel p is start + p * perPixel (p from the left or the top).
struct PlotAxis {
    QString title;
    double start = 0;
    double perPixel = 1;
};

/// The plot with a margin on the left (y ticks and numbers) and below (x ticks, numbers, the x title); `caption`
/// (e.g. the fitted equation) is a line of its own under the axis, never over the data.
QImage framedPlot(const QImage& plot, const PlotAxis& x, const PlotAxis& y, const QString& caption = {}, QColor captionColour = Qt::white);

}  // namespace parallax::ui
