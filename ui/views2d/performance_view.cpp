#include "views2d/performance_view.hpp"

#include <QPainter>
#include <algorithm>
#include <cmath>

#include "views2d/plot_axes.hpp"

namespace parallax::ui {

PerformanceView::PerformanceView(QWidget* parent) : QWidget(parent) { setMinimumSize(240, 120); }

void PerformanceView::add(const pipeline::FrameResult& r, double shownFps, std::uint64_t droppedResults) {
    std::vector<double> ms(m_stages.size(), 0.0);
    for (const auto& st : r.stageTimes) {
        auto it = std::find(m_stages.begin(), m_stages.end(), st.stage);
        if (it == m_stages.end()) {
            m_stages.push_back(st.stage);
            for (auto& h : m_history) h.push_back(0.0);
            ms.push_back(0.0);
            it = m_stages.end() - 1;
        }
        ms[static_cast<std::size_t>(it - m_stages.begin())] += st.ms;
    }
    m_history.push_back(std::move(ms));
    if (m_history.size() > kHistory) m_history.pop_front();
    m_summary = QString("%1 ms/frame processing (%2 frames/s possible), %3 frames/s shown, latency %4 ms, %5 results dropped, matcher %6 (%7)")
                    .arg(r.totalMs, 0, 'f', 1)
                    .arg(r.totalMs > 0 ? 1000.0 / r.totalMs : 0.0, 0, 'f', 0)
                    .arg(shownFps, 0, 'f', 1)
                    .arg(r.latencyMs, 0, 'f', 1)
                    .arg(droppedResults)
                    .arg(QString::fromStdString(r.matcherName))
                    .arg(name(r.matcherMode));
    update();
}

void PerformanceView::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.fillRect(rect(), QColor(24, 24, 28));
    p.setPen(QColor(220, 220, 220));
    // The summary wraps onto as many lines as the width needs (a single line was clipped in a narrow dock).
    const QRect header = p.fontMetrics().boundingRect(QRect(6, 4, width() - 12, height()), Qt::TextWordWrap,
                                                      m_summary.isEmpty() ? QString("no frames yet") : m_summary);
    p.drawText(header, Qt::TextWordWrap, m_summary.isEmpty() ? QString("no frames yet") : m_summary);
    if (m_history.empty()) return;
    double peak = 1.0;
    for (const auto& h : m_history) {
        double sum = 0;
        for (double v : h) sum += v;
        peak = std::max(peak, sum);
    }
    // A y axis in ms with round ticks; the top is the next tick above the slowest frame shown.
    int legendW = 0;  // as wide as its longest entry
    for (const auto stage : m_stages) legendW = std::max(legendW, p.fontMetrics().horizontalAdvance(QString("%1 00.00 ms").arg(name(stage))));
    legendW += 24;
    const int axisW = p.fontMetrics().horizontalAdvance("000 ms") + 8;
    const QRectF chart(axisW, header.bottom() + 10, std::max(40, width() - legendW - axisW - 8), std::max(30, height() - header.bottom() - 30));
    const double step = niceTickStep(peak, std::max(2, static_cast<int>(chart.height() / 28)));
    const double top = std::ceil(peak / step) * step;
    p.setPen(QColor(70, 70, 80));
    for (double v = 0; v <= top + 1e-9; v += step) {
        const double y = chart.bottom() - v / top * chart.height();
        p.drawLine(QPointF(chart.left(), y), QPointF(chart.right(), y));
    }
    const double barW = chart.width() / static_cast<double>(kHistory);
    for (std::size_t f = 0; f < m_history.size(); ++f) {
        double y = chart.bottom();
        for (std::size_t s = 0; s < m_history[f].size(); ++s) {
            const double h = m_history[f][s] / top * chart.height();
            p.fillRect(QRectF(chart.left() + f * barW, y - h, std::max(1.0, barW), h), QColor::fromHsv(static_cast<int>(s * 41 % 360), 180, 230));
            y -= h;
        }
    }
    p.setPen(QColor(180, 180, 180));
    for (double v = 0; v <= top + 1e-9; v += step) {
        const double y = chart.bottom() - v / top * chart.height();
        const QString t = QString("%1 ms").arg(v, 0, 'f', step < 1 ? 1 : 0);
        p.drawText(QPointF(chart.left() - 6 - p.fontMetrics().horizontalAdvance(t), y + p.fontMetrics().ascent() / 2.0 - 1), t);
    }
    p.drawLine(chart.bottomLeft(), chart.topLeft());
    p.drawText(QPointF(chart.left(), chart.bottom() + p.fontMetrics().ascent() + 4),
               p.fontMetrics().elidedText(QString("processing time per frame by stage, the last %1 frames (newest on the right)").arg(kHistory),
                                          Qt::ElideRight, static_cast<int>(chart.width())));
    // Legend with the newest frame's value per stage.
    const auto& last = m_history.back();
    for (std::size_t s = 0; s < m_stages.size(); ++s) {
        const double y = chart.top() + 12 + 14.0 * static_cast<double>(s);
        p.fillRect(QRectF(width() - legendW, y - 9, 10, 10), QColor::fromHsv(static_cast<int>(s * 41 % 360), 180, 230));
        p.setPen(QColor(220, 220, 220));
        p.drawText(QPointF(width() - legendW + 14, y), QString("%1 %2 ms").arg(name(m_stages[s])).arg(s < last.size() ? last[s] : 0.0, 0, 'f', 2));
    }
}

}  // namespace parallax::ui
