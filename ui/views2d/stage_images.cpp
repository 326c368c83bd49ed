#include "views2d/stage_images.hpp"

#include <QFontInfo>
#include <QFontMetrics>
#include <QPainter>
#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/core.hpp>

#include "ground/ground.hpp"
#include "stereo/disparity_colormap.hpp"
#include "views2d/mat_qimage.hpp"
#include "views2d/plot_axes.hpp"

namespace parallax::ui {

QColor idColour(int id) { return QColor::fromHsv((id * 67) % 360, 200, 255); }

QImage labelImage(const pipeline::FrameResult& r) {
    QImage base = toQImage(r.rectifiedLeft).convertToFormat(QImage::Format_RGB32);
    if (r.labels.empty()) return base;
    std::map<int, QRgb> colourOfLabel;
    for (const auto& o : r.obstacles) {
        // The obstacle's label is the label under its member pixels: find one inside its bounding box.
        for (int y = o.bbox.y; y < o.bbox.y + o.bbox.height && !colourOfLabel.count(o.id); ++y)
            for (int x = o.bbox.x; x < o.bbox.x + o.bbox.width; ++x)
                if (const int l = r.labels.at<int>(y, x); l > 0 && r.obstacleMask.at<std::uint8_t>(y, x)) {
                    colourOfLabel[l] = idColour(o.id).rgb();
                    break;
                }
    }
    for (int y = 0; y < base.height(); ++y) {
        auto* line = reinterpret_cast<QRgb*>(base.scanLine(y));
        const int* l = r.labels.ptr<int>(y);
        for (int x = 0; x < base.width(); ++x) {
            if (l[x] > 0) {
                const auto it = colourOfLabel.find(l[x]);
                line[x] = it != colourOfLabel.end() ? it->second : qRgb(128, 128, 128);
            } else {
                line[x] = qRgb(qRed(line[x]) / 3, qGreen(line[x]) / 3, qBlue(line[x]) / 3);
            }
        }
    }
    return base;
}

QImage withObstacles(QImage image, const pipeline::FrameResult& r) {
    if (r.obstacles.empty()) return image;
    image = image.convertToFormat(QImage::Format_RGB32);
    QPainter p(&image);
    p.setRenderHint(QPainter::Antialiasing);
    for (const auto& o : r.obstacles) {
        p.setPen(QPen(idColour(o.id), std::max(1, image.width() / 320)));
        p.drawEllipse(QPointF(o.center2d.x, o.center2d.y), o.radius2d, o.radius2d);
    }
    return image;
}

std::vector<ImageAnnotations::Label> obstacleLabels(const pipeline::FrameResult& r) {
    std::vector<ImageAnnotations::Label> labels;
    for (const auto& o : r.obstacles)
        labels.push_back({QRectF(o.center2d.x - o.radius2d, o.center2d.y - o.radius2d, 2 * o.radius2d, 2 * o.radius2d),
                          QString("#%1 %2 m").arg(o.id).arg(o.nearestM, 0, 'f', 1), idColour(o.id),
                          ImageAnnotations::Label::Place::Above});
    return labels;
}

std::vector<ImageAnnotations::BandCell> gridBand(const pipeline::FrameResult& r, double farthestM) {
    std::vector<ImageAnnotations::BandCell> band;
    if (!r.regions) return band;
    for (const auto& g : r.regions->grids) {
        if (g.blocked) {
            // Red near, yellow at the far edge z_f: the ground path's obstacles at any distance, not only the look-ahead's.
            const double t = std::clamp(g.zM / std::max(1e-6, farthestM), 0.0, 1.0);
            band.push_back({g.u1, g.u2, QColor::fromHsv(static_cast<int>(60 * t), 230, 230, 200),
                            QString::number(g.zM, 'f', g.zM < 10 ? 1 : 0)});
        } else if (!g.seen) {
            band.push_back({g.u1, g.u2, QBrush(QColor(150, 150, 150, 200), Qt::BDiagPattern), QString()});  // unknown: never free
        }
    }
    return band;
}

QImage classImage(const pipeline::FrameResult& r) {
    QImage base = toQImage(r.leftGray).convertToFormat(QImage::Format_RGB32);
    if (r.classes.empty()) return base;
    // Obstacle pixels above the flight level (regions.flight_band) in violet: seen, but left out of the sectors.
    const auto& level = r.regions ? r.regions->flightLevel : std::nullopt;
    const cv::Mat disparity = level ? r.disparity.toFloat() : cv::Mat();
    for (int y = 0; y < base.height(); ++y) {
        auto* line = reinterpret_cast<QRgb*>(base.scanLine(y));
        const std::uint8_t* c = r.classes.ptr<std::uint8_t>(y);
        const float* d = level ? disparity.ptr<float>(y) : nullptr;
        for (int x = 0; x < base.width(); ++x) {
            const int g = qGray(line[x]);
            if (c[x] == ground::kRoad) line[x] = qRgb(g / 2, 128 + g / 2, g / 2);
            else if (c[x] == ground::kObstacle && d && ground::aboveFlightLevel(*level, r.regions->clearanceAboveM, r.baselineM, y, x, d[x]))
                line[x] = qRgb(96 + g / 3, g / 3, 128 + g / 2);
            else if (c[x] == ground::kObstacle) line[x] = qRgb(128 + g / 2, g / 3, g / 3);
        }
    }
    const double leftRow = level ? level->horizonAt(0) : -1, rightRow = level ? level->horizonAt(base.width() - 1) : -1;
    if (level && std::max(leftRow, rightRow) >= 0 && std::min(leftRow, rightRow) < base.height()) {
        QPainter p(&base);
        p.setPen(QPen(QColor(200, 120, 255), std::max(1, base.height() / 240), Qt::DashLine));
        p.drawLine(QPointF(0, leftRow), QPointF(base.width() - 1, rightRow));  // tilted by the camera's roll
    }
    return base;
}

namespace {
// A histogram image (V- or U-disparity counts) as 8-bit grey, log-scaled so sparse bins still show.
cv::Mat logCountImage(const cv::Mat& counts) {
    cv::Mat logCounts;
    counts.convertTo(logCounts, CV_32F);
    cv::log(logCounts + 1.0f, logCounts);
    double maxValue = 0;
    cv::minMaxLoc(logCounts, nullptr, &maxValue);
    cv::Mat grey;
    logCounts.convertTo(grey, CV_8U, maxValue > 0 ? 255.0 / maxValue : 1.0);
    return grey;
}
}  // namespace

QImage vDisparityImage(const pipeline::FrameResult& r, double flattestSlope) {
    if (r.vDisparity.empty()) return {};
    const cv::Mat grey = logCountImage(r.vDisparity);
    // Narrow (d_max + 1 columns for h rows): stretched sideways so the profile is visible; x scaled by k below.
    const int k = std::max(1, grey.rows / std::max(1, grey.cols));
    QImage image = toQImage(grey).convertToFormat(QImage::Format_RGB32).scaled(grey.cols * k, grey.rows, Qt::IgnoreAspectRatio, Qt::FastTransformation);
    QString caption;
    QColor captionColour(0, 220, 0);
    if (r.roadProfile) {
        // disparity = s1 * row + s0 (in the middle column x0): from the row where it is 0 to the bottom row.
        QPainter p(&image);
        p.setRenderHint(QPainter::Antialiasing);
        p.setPen(QPen(QColor(0, 220, 0), std::max(1, image.height() / 240)));
        const double s1 = r.roadProfile->s1, s0 = r.roadProfile->s0;
        const double top = s1 > 0 ? std::max(0.0, -s0 / s1) : 0.0;
        p.drawLine(QPointF(k * (s1 * top + s0), top), QPointF(k * (s1 * (image.height() - 1) + s0), image.height() - 1));
        caption = QString("road: d = %1 v %2 %3 px  (flattest %4)").arg(s1, 0, 'f', 3).arg(s0 < 0 ? "-" : "+").arg(std::abs(s0), 0, 'f', 1).arg(flattestSlope, 0, 'f', 3);
        // The roll term as the disparity it adds from the left edge to the right.
        if (r.roadProfile->s2 != 0)
            caption += QString("  roll %1%2 px").arg(r.roadProfile->s2 < 0 ? "-" : "+").arg(std::abs(r.roadProfile->s2) * (r.classes.cols - 1), 0, 'f', 2);
    } else {
        caption = QString("no road profile (no line steeper than %1 px/row)").arg(flattestSlope, 0, 'f', 3);
        captionColour = QColor(255, 80, 80);
    }
    return framedPlot(image, {"disparity d (px)", 0, 1.0 / k}, {"image row v", 0, 1}, caption, captionColour);
}

QImage uDisparityImage(const pipeline::FrameResult& r) {
    if (r.disparity.disparity16.empty()) return {};
    const int maxDisparity = r.disparity.minDisparity + r.disparity.numDisparities - 1;
    const cv::Mat grey = logCountImage(ground::uDisparity(r.disparity.toFloat(), r.disparity.valid, std::max(0, maxDisparity)));
    // Short (d_max + 1 rows for w columns): stretched downwards; row d is drawn at k d.
    const int k = std::max(1, grey.cols / std::max(1, 2 * grey.rows));
    QImage image = toQImage(grey).convertToFormat(QImage::Format_RGB32).scaled(grey.cols, grey.rows * k, Qt::IgnoreAspectRatio, Qt::FastTransformation);
    QString caption;
    // Nearer than the look-ahead distance = larger disparity than f B / look-ahead: below this line.
    if (r.lookaheadM > 0 && r.focalPx > 0 && r.baselineM > 0) {
        const double d = r.focalPx * r.baselineM / r.lookaheadM;
        QPainter p(&image);
        p.setPen(QPen(QColor(255, 80, 80), std::max(1, image.width() / 320)));
        p.drawLine(QPointF(0, k * d), QPointF(image.width(), k * d));
        caption = QString("red line: look-ahead %1 m = %2 px; nearer is below it").arg(r.lookaheadM, 0, 'f', 1).arg(d, 0, 'f', 1);
    }
    return framedPlot(image, {"image column u", 0, 1}, {"disparity d (px)", 0, 1.0 / k}, caption, QColor(255, 120, 120));
}

namespace {

/// A range sensor's cone as the left view shows it: a circle of its half-angle about its projected axis.
struct ConeOnImage {
    QPointF centre;
    double radius;
    QColor colour;
    QString label;
};

/// The cones of the sensors that gave a reading for this frame (a scene without range sensors shows none).
std::vector<ConeOnImage> sensorCones(const pipeline::FrameResult& r, const config::PipelineConfig& cfg) {
    std::vector<ConeOnImage> out;
    if (!cfg.cull.enabled || r.focalPx <= 0) return out;
    const double cx = r.principalPx.x, cy = r.principalPx.y;  // where the culling filter puts the cones
    struct Cone {
        const char* id;
        double cone, yaw, pitch;
        QColor colour;
    };
    const Cone cones[] = {
        {name(filter::RangeSensor::Ultrasonic), cfg.cull.ultrasonicConeDeg, cfg.cull.ultrasonicYawDeg,
         cfg.cull.ultrasonicPitchDeg, QColor(255, 200, 0)},
        {name(filter::RangeSensor::Tof), cfg.cull.tofConeDeg, cfg.cull.tofYawDeg, cfg.cull.tofPitchDeg, QColor(0, 200, 255)}};
    for (const auto& c : cones) {
        const filter::CullReport* report = nullptr;
        for (const auto& candidate : r.culling)
            if (candidate.sensor == c.id) report = &candidate;
        if (!report) continue;
        // Axis (yaw right, pitch up) projected, radius from the half-angle (a circle near the image centre).
        const double u = cx + r.focalPx * std::tan(c.yaw * M_PI / 180), v = cy - r.focalPx * std::tan(c.pitch * M_PI / 180);
        out.push_back({QPointF(u, v), r.focalPx * std::tan(c.cone * M_PI / 360), c.colour,
                       QString("%1 %2 m, %3").arg(c.id).arg(report->distanceM, 0, 'f', 2).arg(name(report->status))});
    }
    return out;
}

}  // namespace

QImage withSensorCones(QImage image, const pipeline::FrameResult& r, const config::PipelineConfig& cfg) {
    const std::vector<ConeOnImage> cones = sensorCones(r, cfg);
    if (cones.empty()) return image;
    image = image.convertToFormat(QImage::Format_RGB32);
    QPainter p(&image);
    p.setRenderHint(QPainter::Antialiasing);
    p.setBrush(Qt::NoBrush);
    for (const auto& c : cones) {
        p.setPen(QPen(c.colour, std::max(1, image.width() / 480), Qt::DashLine));
        p.drawEllipse(c.centre, c.radius, c.radius);
    }
    return image;
}

std::vector<ImageAnnotations::Label> sensorConeLabels(const pipeline::FrameResult& r, const config::PipelineConfig& cfg) {
    std::vector<ImageAnnotations::Label> labels;
    for (const auto& c : sensorCones(r, cfg))  // under the cone, legible over sky and ground
        labels.push_back({QRectF(c.centre.x() - c.radius, c.centre.y() - c.radius, 2 * c.radius, 2 * c.radius), c.label, c.colour,
                          ImageAnnotations::Label::Place::Below});
    return labels;
}

QImage disparityLegend(const pipeline::FrameResult& r, int width, const QFont& font) {
    const stereo::DisparityMap& d = r.disparity;
    if (d.numDisparities <= 0 || width < 80) return {};
    // The ramp goes through colorizeDisparity itself, so legend and view can never disagree.
    const int barW = width - 20;
    stereo::DisparityMap ramp;
    ramp.minDisparity = d.minDisparity;
    ramp.numDisparities = d.numDisparities;
    ramp.disparity16.create(1, barW, CV_16S);
    ramp.valid = cv::Mat(1, barW, CV_8U, cv::Scalar(255));
    const double span = std::max(1, d.numDisparities - 1);
    for (int x = 0; x < barW; ++x)
        ramp.disparity16.at<std::int16_t>(0, x) =
            static_cast<std::int16_t>(std::lround((d.minDisparity + span * x / (barW - 1)) * stereo::kDisparityScale));
    const QImage bar = toQImage(stereo::colorizeDisparity(ramp));
    // The labels are in the UI's font at its size on screen, like the views' other text: the legend is drawn 1:1,
    // never scaled with the view. In pixels, so that an image (96 dpi) and a 192 dpi screen agree.
    QFont labels = font;
    labels.setPixelSize(QFontInfo(font).pixelSize());
    const QFontMetrics fm(labels);
    const int pxBaseline = 16 + fm.ascent(), mBaseline = pxBaseline + fm.height();
    QImage out(width, mBaseline + fm.descent() + 2, QImage::Format_RGB32);
    out.fill(QColor(24, 24, 28));
    QPainter p(&out);
    p.drawImage(QRect(10, 2, barW, 10), bar);
    p.setFont(labels);
    p.setPen(QColor(220, 220, 220));
    const double fb = r.focalPx * r.baselineM;
    // As many ticks as fit, each label pair with room to spare (at 160 px five labels ran into each other).
    const int labelRoom =
        std::max(fm.horizontalAdvance(QStringLiteral("000 px")), fm.horizontalAdvance(QStringLiteral("0000 m"))) +
        3 * fm.averageCharWidth();
    const int ticks = std::clamp(barW / std::max(1, labelRoom), 1, 4);
    for (int i = 0; i <= ticks; ++i) {
        const double disp = d.minDisparity + span * i / ticks;
        const int x = 10 + (barW - 1) * i / ticks;
        p.drawLine(x, 12, x, 15);
        const QString px = QString("%1 px").arg(disp, 0, 'f', 0);
        const QString m = disp > 0 && fb > 0 ? QString("%1 m").arg(fb / disp, 0, 'f', disp > 0 && fb / disp < 10 ? 1 : 0) : QString("inf");
        const int align = i == 0 ? 0 : i == ticks ? -1 : -2;  // keep the end labels inside
        auto place = [&](const QString& t, int y) {
            const int tw = fm.horizontalAdvance(t);
            p.drawText(align == 0 ? x : align == -1 ? x - tw : x - tw / 2, y, t);
        };
        place(px, pxBaseline);
        place(m, mBaseline);
    }
    return out;
}

QImage withSelfMask(QImage image, const cv::Mat& mask) {
    if (image.isNull() || mask.empty() || mask.cols != image.width() || mask.rows != image.height()) return image;
    image = image.convertToFormat(QImage::Format_RGB32);
    // Diagonal hatching, so the camera image stays readable under it: the polygons are drawn to see what they cover.
    for (int y = 0; y < mask.rows; ++y) {
        const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
        auto* px = reinterpret_cast<QRgb*>(image.scanLine(y));
        for (int x = 0; x < mask.cols; ++x) {
            if (!m[x]) continue;
            const bool line = (x + y) % 6 < 2;
            const QColor c(px[x]);
            px[x] = line ? qRgb(40, 120, 255) : qRgb(c.red() / 2, c.green() / 2, (c.blue() + 255) / 2);
        }
    }
    return image;
}

QImage withDrawnPolygons(QImage image, const std::vector<QPolygonF>& closed, const QPolygonF& open) {
    if (image.isNull() || (closed.empty() && open.isEmpty())) return image;
    image = image.convertToFormat(QImage::Format_RGB32);
    QPainter p(&image);
    p.setRenderHint(QPainter::Antialiasing);
    // Pixel centres are whole numbers in the drawing, half-pixel offsets in the painter's coordinates.
    const QPointF centre(0.5, 0.5);
    const double dot = std::max(1.5, image.width() / 320.0);
    for (const QPolygonF& polygon : closed) {
        p.setPen(QPen(QColor(255, 150, 0), 1));
        p.setBrush(QColor(255, 150, 0, 70));
        p.drawPolygon(polygon.translated(centre));
    }
    p.setBrush(Qt::NoBrush);
    p.setPen(QPen(QColor(255, 230, 0), 1, Qt::DashLine));
    if (open.size() > 1) p.drawPolyline(open.translated(centre));
    p.setPen(Qt::NoPen);
    p.setBrush(QColor(255, 230, 0));
    for (const QPointF& q : open) p.drawEllipse(q + centre, dot, dot);
    return image;
}

QImage withEpipolarLines(QImage image, int spacing) {
    if (image.isNull() || spacing <= 0) return image;
    image = image.convertToFormat(QImage::Format_RGB32);
    QPainter p(&image);
    for (int y = spacing / 2, i = 0; y < image.height(); y += spacing, ++i) {
        p.setPen(QPen(i % 2 ? QColor(0, 255, 255, 150) : QColor(255, 0, 255, 150), 1));
        p.drawLine(0, y, image.width(), y);
    }
    return image;
}

}  // namespace parallax::ui
