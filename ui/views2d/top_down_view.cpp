#include "views2d/top_down_view.hpp"

#include <QPainter>
#include <QPainterPath>
#include <cmath>

#include "views2d/plot_axes.hpp"

namespace parallax::ui {

TopDownView::TopDownView(QWidget* parent) : QWidget(parent) { setMinimumSize(200, 150); }

void TopDownView::setResult(pipeline::FrameResultPtr result, double farthestM) {
    m_result = std::move(result);
    m_farthestM = farthestM;
    update();
}

void TopDownView::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.fillRect(rect(), QColor(24, 24, 28));
    p.setRenderHint(QPainter::Antialiasing);
    p.setPen(QColor(220, 220, 220));
    p.drawText(6, 16, "Top-down: regions, margins, waypoint, 72 sectors (cm)");
    if (!m_result || !m_result->regions) {
        p.drawText(6, 34, "ground path off: no regions (ground.enabled)");
        return;
    }
    const auto& regions = *m_result->regions;
    // Metres to widget pixels: the camera at the bottom centre, z_f a little below the top edge.
    const double zFar = m_farthestM;
    const double scale = std::min((height() - 40.0) / (zFar * 1.05), (width() - 20.0) / (2.2 * zFar));
    const QPointF origin(width() / 2.0, height() - 12.0);
    auto map = [&](double x, double z) { return QPointF(origin.x() + x * scale, origin.y() - z * scale); };
    auto polygon = [&](const ground::Trapezoid& t) {
        QPolygonF poly;
        poly << map(t.frontLeft.x, t.frontLeft.y) << map(t.frontRight.x, t.frontRight.y) << map(t.rearRight.x, t.rearRight.y)
             << map(t.rearLeft.x, t.rearLeft.y);
        return poly;
    };
    // Sectors: wedges from the camera, radius = the sector's distance; unknown dim, free outlined only.
    const double maxCm = regions.maxDistanceCm;
    for (int i = 0; i < ground::kSectorCount; ++i) {
        const std::uint16_t v = regions.sectorsCm[static_cast<std::size_t>(i)];
        const double centre = i * ground::kSectorDeg;
        const double rangeM = v == ground::kSectorUnknown ? zFar * 0.3 : std::min<double>(v, maxCm) / 100.0;
        QPainterPath wedge(origin);
        const QRectF circle(origin.x() - rangeM * scale, origin.y() - rangeM * scale, 2 * rangeM * scale, 2 * rangeM * scale);
        // Qt angles: degrees counter-clockwise from +x (3 o'clock); bearing b clockwise from forward -> 90 - b.
        wedge.arcTo(circle, 90 - centre - ground::kSectorDeg / 2, ground::kSectorDeg);
        wedge.closeSubpath();
        if (v == ground::kSectorUnknown) p.fillPath(wedge, QColor(60, 60, 70, 120));
        else if (v > maxCm) p.strokePath(wedge, QPen(QColor(80, 160, 80, 120), 1));
        else p.fillPath(wedge, QColor(230, 120, 30, 110));
    }
    // Metre scale: range rings from the camera at a round step, each labelled on the forward axis.
    const double ringStep = niceTickStep(zFar, 5);
    p.setBrush(Qt::NoBrush);
    for (double rM = ringStep; rM <= zFar * 1.05 + 1e-9; rM += ringStep) {
        const QRectF ring(origin.x() - rM * scale, origin.y() - rM * scale, 2 * rM * scale, 2 * rM * scale);
        p.setPen(QPen(QColor(110, 110, 120), 1, Qt::DotLine));
        p.drawArc(ring, 0, 180 * 16);  // the half ahead of the camera
        p.setPen(QColor(150, 150, 160));
        p.drawText(map(0, rM) + QPointF(3, -2), QString("%1 m").arg(rM, 0, 'f', ringStep < 1 ? 1 : 0));
    }
    // Field of view rays.
    p.setPen(QPen(QColor(160, 160, 160), 1, Qt::DashLine));
    for (const double deg : {regions.fovLeftDeg, regions.fovRightDeg}) {
        const double b = deg * M_PI / 180;
        p.drawLine(origin, map(zFar * std::tan(b), zFar));
    }
    p.drawLine(map(zFar * std::tan(regions.fovLeftDeg * M_PI / 180), zFar), map(zFar * std::tan(regions.fovRightDeg * M_PI / 180), zFar));
    // Margins then regions.
    for (const auto& g : regions.grids) {
        if (!g.blocked) continue;
        p.setPen(QPen(QColor(255, 200, 60), 1));
        p.setBrush(Qt::NoBrush);
        p.drawPolygon(polygon(g.margin));
        p.setPen(Qt::NoPen);
        p.setBrush(QColor(220, 40, 40, 140));
        p.drawPolygon(polygon(g.area));
    }
    // Waypoint path.
    const auto& w = regions.waypoint;
    p.setBrush(Qt::NoBrush);
    if (w.rotate) {
        p.setPen(QColor(255, 80, 80));
        p.drawText(6, 34, "waypoint: rotate (no free zone on the far edge)");
    } else {
        p.setPen(QPen(QColor(80, 220, 255), 2));
        p.drawLine(origin, map(w.xM, w.zM));
        p.drawEllipse(map(w.xM, w.zM), 4, 4);
        p.drawText(6, 34, QString("waypoint: %1, x %2 m at z %3 m").arg(QString::fromStdString(w.side)).arg(w.xM, 0, 'f', 2).arg(w.zM, 0, 'f', 1));
    }
    p.setPen(QColor(200, 200, 200));
    p.drawText(6, 52, QString("sector 0 (ahead): %1").arg(regions.sectorsCm[0] == ground::kSectorUnknown ? QString("unknown")
                                                          : regions.sectorsCm[0] > maxCm                 ? QString("free")
                                                                                                         : QString("%1 cm").arg(regions.sectorsCm[0])));
}

}  // namespace parallax::ui
