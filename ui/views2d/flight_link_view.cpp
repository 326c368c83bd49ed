#include "views2d/flight_link_view.hpp"

#include <QFileInfo>
#include <QHBoxLayout>
#include <QLabel>
#include <QPainter>
#include <QPainterPath>
#include <QPushButton>
#include <QSlider>
#include <QTimer>
#include <QVBoxLayout>
#include <cmath>

namespace parallax::ui {

void SectorPlot::set(const std::optional<mavlink::ObstacleDistance>& sectors, const std::vector<mavlink::ObstacleDistance3d>& points) {
    m_sectors = sectors;
    m_points = points;
    update();
}

void SectorPlot::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.setRenderHint(QPainter::Antialiasing);
    p.fillRect(rect(), QColor(24, 24, 28));
    const double radius = std::min(width(), height()) / 2.0 - 18;
    const QPointF centre(width() / 2.0, height() / 2.0);
    if (!m_sectors) {
        p.setPen(QColor(200, 200, 200));
        p.drawText(rect(), Qt::AlignCenter, "no OBSTACLE_DISTANCE yet");
        return;
    }
    const auto& m = *m_sectors;
    const double maxM = m.maxDistanceCm / 100.0;
    const double increment = m.incrementF > 0 ? m.incrementF : m.increment;
    const QRectF outer(centre.x() - radius, centre.y() - radius, 2 * radius, 2 * radius);
    for (std::size_t i = 0; i < m.distancesCm.size(); ++i) {
        const std::uint16_t d = m.distancesCm[i];
        // Qt angles: degrees counter-clockwise from 3 o'clock; a bearing is clockwise from the nose (12 o'clock).
        const double bearing = m.angleOffsetDeg + increment * static_cast<double>(i);
        const double startQt = 90.0 - (bearing + increment / 2.0);
        QColor fill;
        double r = radius;
        if (d == 0xFFFF) fill = QColor(60, 60, 66);                       // unknown
        else if (d > m.maxDistanceCm) fill = QColor(40, 120, 60);          // free up to max
        else {
            r = std::max(4.0, radius * (d / 100.0) / maxM);
            fill = QColor::fromHsv(static_cast<int>(std::clamp(d / 100.0 / maxM, 0.0, 1.0) * 60), 220, 230);  // red near, yellow far
        }
        QPainterPath wedge(centre);
        wedge.arcTo(QRectF(centre.x() - r, centre.y() - r, 2 * r, 2 * r), startQt, increment);
        wedge.closeSubpath();
        p.fillPath(wedge, fill);
    }
    // Range rings every 5 m, the nose, the 3D points (body FRD: x forward = up, y right = right).
    p.setPen(QPen(QColor(150, 150, 150), 1, Qt::DotLine));
    for (double ring = 5; ring < maxM; ring += 5) {
        const double r = radius * ring / maxM;
        p.drawEllipse(centre, r, r);
        p.drawText(QPointF(centre.x() + 3, centre.y() - r - 2), QString("%1 m").arg(ring, 0, 'f', 0));
    }
    p.setPen(QPen(QColor(200, 200, 200), 1));
    p.drawEllipse(outer);
    p.drawText(QPointF(centre.x() - 14, centre.y() - radius - 4), QString("nose, %1 m").arg(maxM, 0, 'f', 0));
    QPolygonF vehicle({centre + QPointF(0, -8), centre + QPointF(6, 6), centre + QPointF(-6, 6)});
    p.setBrush(QColor(230, 230, 230));
    p.drawPolygon(vehicle);
    p.setBrush(QColor(80, 170, 255));
    for (const auto& pt : m_points) {
        const QPointF at(centre.x() + radius * pt.y / maxM, centre.y() - radius * pt.x / maxM);
        p.drawEllipse(at, 4, 4);
        p.drawText(at + QPointF(6, -4), QString::number(pt.obstacleId));
    }
}

FlightLinkView::FlightLinkView(QWidget* parent) : QWidget(parent) {
    m_plot = new SectorPlot(this);
    m_text = new QLabel(this);
    m_text->setTextFormat(Qt::PlainText);
    m_text->setAlignment(Qt::AlignTop | Qt::AlignLeft);
    m_text->setFont(QFont("monospace", 9));
    m_text->setTextInteractionFlags(Qt::TextSelectableByMouse);
    m_sourceLabel = new QLabel("From the running pipeline (what `fly` would send)", this);
    m_scrub = new QSlider(Qt::Horizontal, this);
    m_scrub->setVisible(false);
    m_scrub->setToolTip("Record of the .tlog shown");
    m_back = new QPushButton("Back to the pipeline", this);
    m_back->setVisible(false);
    connect(m_back, &QPushButton::clicked, this, &FlightLinkView::showPipeline);
    connect(m_scrub, &QSlider::valueChanged, this, &FlightLinkView::replayTlogUpTo);
    // The heartbeat at 1 Hz from its own timer, as `fly` sends it (also while playback is paused).
    auto* heartbeat = new QTimer(this);
    connect(heartbeat, &QTimer::timeout, this, [this] {
        if (!m_output) return;
        (void)m_output->heartbeat();
        takeDecoded();
    });
    heartbeat->start(1000);
    auto* top = new QHBoxLayout;
    top->addWidget(m_sourceLabel, 1);
    top->addWidget(m_back);
    auto* body = new QHBoxLayout;
    body->addWidget(m_plot, 3);
    body->addWidget(m_text, 2);
    auto* layout = new QVBoxLayout(this);
    layout->addLayout(top);
    layout->addWidget(m_scrub);
    layout->addLayout(body, 1);
    refresh(0);
}

void FlightLinkView::addResult(const pipeline::FrameResult& r, const config::PipelineConfig& cfg) {
    // A new config (another sector filter, 3D on or off) starts a new output, as a new flight would.
    if (!m_output || r.configGeneration != m_configGeneration) {
        m_output = std::make_unique<flight::MavlinkOutput>(cfg, flight::MavlinkOutput::TimeBase::CaptureClock);
        m_output->setTap([this](const std::vector<std::uint8_t>& bytes) { m_parser.feed(bytes.data(), bytes.size()); });
        m_configGeneration = r.configGeneration;
        m_config = cfg;
    }
    auto sent = m_output->publish(r);
    // What the flight controller would have sent back (DISTANCE_SENSOR, VFR_HUD): on the desk, the clip's tracks.
    char line[160];
    std::snprintf(line, sizeof line, "inputs: speed %.2f m/s (%s)", r.speedMps, r.speedFromTelemetry ? "telemetry" : "manual");
    m_inputs = line;
    for (const auto& c : r.culling) {
        std::snprintf(line, sizeof line, ", %s %.2f m (%s)", c.sensor.c_str(), c.distanceM, name(c.status));
        m_inputs += line;
    }
    takeDecoded();
    if (sent && std::isfinite(sent->latencyMs)) m_lastLatencyMs = sent->latencyMs;
}

double FlightLinkView::deskNowS() const { return static_cast<double>(steadyNowNs() - m_startNs) / 1e9; }

void FlightLinkView::takeDecoded() {
    // Arrival on the wall clock, as at the flight controller (frame times jump back when a clip loops).
    while (auto f = m_parser.next()) m_desk.add(*f, deskNowS());
    m_desk.setParserCounts(m_parser.badCrc(), m_parser.unknown());
    if (!m_tlog) refresh(deskNowS());
}

Status FlightLinkView::openTlog(const QString& path) {
    auto records = mavlink::readTlog(path.toStdString());
    if (!records) return records.status();
    if (records->empty()) return Status::error(path.toStdString() + ": no MAVLink messages in it");
    m_tlog = std::move(*records);
    m_tlogPath = path;
    m_sourceLabel->setText(QString("From %1 (%2 messages)").arg(QFileInfo(path).fileName()).arg(m_tlog->size()));
    m_scrub->blockSignals(true);
    m_scrub->setRange(0, static_cast<int>(m_tlog->size()) - 1);
    m_scrub->setValue(static_cast<int>(m_tlog->size()) - 1);
    m_scrub->blockSignals(false);
    m_scrub->setVisible(true);
    m_back->setVisible(true);
    replayTlogUpTo(m_scrub->value());
    return Status::ok();
}

void FlightLinkView::showPipeline() {
    m_tlog.reset();
    m_scrub->setVisible(false);
    m_back->setVisible(false);
    m_sourceLabel->setText("From the running pipeline (what `fly` would send)");
    m_desk = {};
    m_parser = {};
    m_output.reset();  // the next result starts afresh
    refresh(deskNowS());
}

void FlightLinkView::replayTlogUpTo(int record) {
    if (!m_tlog) return;
    double nowS = 0;
    m_replay = flight::replayTlog(*m_tlog, static_cast<std::size_t>(std::max(0, record)) + 1, &nowS);
    refresh(nowS);
}

void FlightLinkView::refresh(double nowS) {
    const flight::LinkMonitor& shown = monitor();
    m_plot->set(shown.sectors(), shown.obstacles3d());
    std::string text = shown.report(nowS, false);  // the painted plot stands beside it
    if (!m_tlog) {
        char line[160];
        std::snprintf(line, sizeof line, "latency capture -> encoded: %.1f ms (last frame)\n", m_lastLatencyMs);
        text += line;
        std::snprintf(line, sizeof line, "sector filter: confirm %d, hold %d frames; 3D %s\n", m_config.mavlink.sectorConfirmFrames,
                      m_config.mavlink.sectorHoldFrames, m_config.mavlink.sendObstacles3d ? "on" : "off");
        text += line;
        if (!m_inputs.empty()) text += m_inputs + "\n";
    }
    m_text->setText(QString::fromStdString(text));
}

}  // namespace parallax::ui
