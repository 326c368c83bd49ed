#include "views2d/timeline.hpp"

#include <QMouseEvent>
#include <QPainter>
#include <algorithm>

namespace parallax::ui {

Timeline::Timeline(QWidget* parent) : QWidget(parent) {
    setMinimumHeight(18);
    setToolTip("Clip timeline: red = obstacles nearer than the look-ahead distance, blue = bookmarks (Ctrl+B); click to seek");
}

void Timeline::setFrameCount(qint64 count) {
    if (count != m_count) {
        m_events.clear();
        m_bookmarks.clear();
    }
    m_count = std::max<qint64>(0, count);
    setEnabled(m_count > 0);
    update();
}

void Timeline::setCurrent(qint64 frame) {
    m_current = frame;
    update();
}

void Timeline::markEvent(qint64 frame, bool obstacle) {
    if (obstacle) m_events.insert(frame);
    else m_events.erase(frame);  // a re-tuned pass over the clip updates its marks
    update();
}

void Timeline::toggleBookmark(qint64 frame) {
    if (frame < 0) return;
    if (!m_bookmarks.erase(frame)) m_bookmarks.insert(frame);
    update();
}

qint64 Timeline::nextMark(int direction) const {
    qint64 best = -1;
    for (const auto* marks : {&m_events, &m_bookmarks})
        for (const qint64 f : *marks) {
            if (direction > 0 && f > m_current && (best < 0 || f < best)) best = f;
            if (direction < 0 && f < m_current && (best < 0 || f > best)) best = f;
        }
    return best;
}

void Timeline::setEndMargin(int px) {
    m_endMargin = std::max(0, px);
    update();
}

double Timeline::xOf(qint64 frame) const {
    return m_count > 1 ? m_endMargin + (width() - 2 * m_endMargin) * static_cast<double>(frame) / (m_count - 1) : m_endMargin;
}

qint64 Timeline::frameAt(int x) const {
    if (m_count <= 1) return 0;
    return std::clamp<qint64>(
        qRound64((x - m_endMargin) * static_cast<double>(m_count - 1) / std::max(1, width() - 2 * m_endMargin)), 0, m_count - 1);
}

void Timeline::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.fillRect(rect(), m_count > 0 ? QColor(40, 40, 46) : QColor(70, 70, 70));
    if (m_count <= 0) return;
    for (const qint64 f : m_events) p.fillRect(QRectF(xOf(f) - 1, 3, 2.5, height() - 6), QColor(230, 60, 60));
    for (const qint64 f : m_bookmarks) {
        const QPointF tip(xOf(f), height() - 2.0);
        const QPointF tri[3] = {tip, {tip.x() - 5, 2}, {tip.x() + 5, 2}};
        p.setPen(Qt::NoPen);
        p.setBrush(QColor(80, 160, 255));
        p.drawPolygon(tri, 3);
    }
    if (m_current >= 0) p.fillRect(QRectF(xOf(m_current) - 1, 0, 2, height()), Qt::white);
}

void Timeline::mousePressEvent(QMouseEvent* e) {
    if (m_count > 0) Q_EMIT seekRequested(frameAt(e->pos().x()));
}

void Timeline::mouseMoveEvent(QMouseEvent* e) {
    if (m_count > 0 && (e->buttons() & Qt::LeftButton)) Q_EMIT seekRequested(frameAt(e->pos().x()));
}

}  // namespace parallax::ui
