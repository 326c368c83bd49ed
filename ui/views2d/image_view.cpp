#include "views2d/image_view.hpp"

#include <QKeyEvent>
#include <QMouseEvent>
#include <QPainter>
#include <algorithm>
#include <cmath>

namespace parallax::ui {

ImageView::ImageView(const QString& caption, QWidget* parent) : QWidget(parent), m_caption(caption) {
    setMouseTracking(true);
    setFocusPolicy(Qt::ClickFocus);  // a click on a view takes the focus from an edit (which then applies its value)
    setMinimumSize(160, 120);
    setAttribute(Qt::WA_OpaquePaintEvent);
}

void ImageView::setImage(const QImage& image) {
    m_image = image;
    update();
}

void ImageView::setLegend(const QImage& legend) {
    m_legend = legend;
    update();
}

QRect ImageView::imageRect() const {
    if (m_image.isNull()) return {};
    QSize s = m_image.size();
    s.scale(QSize(width(), std::max(1, height() - m_legend.height())), Qt::KeepAspectRatio);
    return QRect(QPoint((width() - s.width()) / 2, (height() - m_legend.height() - s.height()) / 2), s);
}

void ImageView::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.fillRect(rect(), QColor(24, 24, 28));
    if (!m_image.isNull()) p.drawImage(imageRect(), m_image);
    if (!m_legend.isNull()) {
        const int w = std::min(width(), m_legend.width());
        p.drawImage(QRect((width() - w) / 2, height() - m_legend.height(), w, m_legend.height()), m_legend);
    }
    p.setPen(Qt::white);
    p.fillRect(QRect(0, 0, p.fontMetrics().horizontalAdvance(m_caption) + 12, p.fontMetrics().height() + 6), QColor(0, 0, 0, 150));
    p.drawText(6, p.fontMetrics().ascent() + 3, m_caption);
}

void ImageView::mouseMoveEvent(QMouseEvent* e) {
    const QRect r = imageRect();
    if (r.isEmpty() || !r.contains(e->pos())) {
        Q_EMIT hovered({-1, -1});
        return;
    }
    const int x = (e->pos().x() - r.x()) * m_image.width() / r.width();
    const int y = (e->pos().y() - r.y()) * m_image.height() / r.height();
    Q_EMIT hovered({x, y});
}

void ImageView::leaveEvent(QEvent*) { Q_EMIT hovered({-1, -1}); }

double ImageView::imagePixelsPerWidgetPixel() const {
    const QRect r = imageRect();
    return r.isEmpty() ? 1.0 : static_cast<double>(m_image.width()) / r.width();
}

std::optional<QPointF> ImageView::imagePointAt(QPoint widgetPos, int grabPx) const {
    const QRect r = imageRect();
    if (r.isEmpty() || !r.adjusted(-grabPx, -grabPx, grabPx, grabPx).contains(widgetPos)) return std::nullopt;
    widgetPos.setX(std::clamp(widgetPos.x(), r.left(), r.right()));
    widgetPos.setY(std::clamp(widgetPos.y(), r.top(), r.bottom()));
    // Widget pixel centres onto image coordinates whose pixel centres are whole numbers.
    return QPointF((widgetPos.x() - r.x() + 0.5) * m_image.width() / r.width() - 0.5,
                   (widgetPos.y() - r.y() + 0.5) * m_image.height() / r.height() - 0.5);
}

QPoint ImageView::widgetPointOf(QPointF p) const {
    const QRect r = imageRect();
    if (r.isEmpty()) return {};
    return QPoint(r.x() + static_cast<int>(std::floor((p.x() + 0.5) * r.width() / m_image.width())),
                  r.y() + static_cast<int>(std::floor((p.y() + 0.5) * r.height() / m_image.height())));
}

void ImageView::mousePressEvent(QMouseEvent* e) {
    if (const auto p = imagePointAt(e->pos(), kEdgeGrabPx)) Q_EMIT pressed(*p, e->button());
    QWidget::mousePressEvent(e);
}

void ImageView::mouseDoubleClickEvent(QMouseEvent* e) {
    // Not passed on: QWidget's default treats a double click as one more press.
    if (const auto p = imagePointAt(e->pos(), kEdgeGrabPx); p && e->button() == Qt::LeftButton) Q_EMIT doubleClicked(*p);
    e->accept();
}

void ImageView::keyPressEvent(QKeyEvent* e) {
    Q_EMIT keyPressed(e->key());
    QWidget::keyPressEvent(e);
}

}  // namespace parallax::ui
