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

void ImageView::setAnnotations(ImageAnnotations annotations) {
    m_annotations = std::move(annotations);
    update();
}

void ImageView::paintAnnotations(QPainter& p, const QRect& onScreen) const {
    if (m_annotations.empty() || onScreen.isEmpty()) return;
    const double sx = static_cast<double>(onScreen.width()) / m_image.width(),
                 sy = static_cast<double>(onScreen.height()) / m_image.height();
    const QFontMetrics metrics = p.fontMetrics();
    // The band: one cell per grid along the bottom edge, a line of text high.
    const int band = metrics.height() + 2;
    for (const auto& cell : m_annotations.band) {
        const int left = onScreen.x() + static_cast<int>(std::lround(cell.u1 * sx));
        const int right = onScreen.x() + static_cast<int>(std::lround(cell.u2 * sx));
        const QRect r(left, onScreen.bottom() + 1 - band, std::max(1, right - left - 1), band);
        p.fillRect(r, cell.fill);
        if (cell.label.isEmpty()) continue;
        // A narrow cell keeps a number: the label, else its whole part ("5" of "5.2"), else that in a smaller font.
        const QString whole = cell.label.section('.', 0, 0);
        p.setPen(Qt::black);
        if (metrics.horizontalAdvance(cell.label) + 2 <= r.width()) {
            p.drawText(r, Qt::AlignCenter, cell.label);
        } else if (metrics.horizontalAdvance(whole) + 2 <= r.width()) {
            p.drawText(r, Qt::AlignCenter, whole);
        } else {
            p.save();
            QFont small = p.font();
            small.setPixelSize(std::max(7, metrics.height() * 2 / 3));
            p.setFont(small);
            if (p.fontMetrics().horizontalAdvance(whole) + 1 <= r.width()) p.drawText(r, Qt::AlignCenter, whole);
            p.restore();
        }
    }
    // The labels, each on a dark box kept whole inside the image.
    for (const auto& label : m_annotations.labels) {
        const QRectF region(onScreen.x() + label.region.x() * sx, onScreen.y() + label.region.y() * sy, label.region.width() * sx,
                            label.region.height() * sy);
        QRectF box(QPointF(0, 0), QSizeF(metrics.horizontalAdvance(label.text) + 6, metrics.height() + 2));
        if (label.place == ImageAnnotations::Label::Place::Above) {
            box.moveLeft(region.left());
            if (region.top() - 2 - box.height() >= onScreen.top())
                box.moveBottom(region.top() - 2);
            else if (region.bottom() + 2 + box.height() <= onScreen.bottom())
                box.moveTop(region.bottom() + 2);
            else
                box.moveCenter(QPointF(box.center().x(), region.center().y()));
        } else {
            box.moveCenter(QPointF(region.center().x(), 0));
            box.moveTop(region.bottom() + 3);
        }
        box.moveLeft(std::clamp(box.left(), static_cast<double>(onScreen.left()),
                                std::max<double>(onScreen.left(), onScreen.right() + 1 - box.width())));
        box.moveTop(std::clamp(box.top(), static_cast<double>(onScreen.top()),
                               std::max<double>(onScreen.top(), onScreen.bottom() + 1 - box.height())));
        p.fillRect(box, QColor(0, 0, 0, 170));
        p.setPen(label.colour);
        p.drawText(box, Qt::AlignCenter, label.text);
    }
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
    if (!m_image.isNull()) {
        p.drawImage(imageRect(), m_image);
        paintAnnotations(p, imageRect());
    }
    if (!m_legend.isNull()) {
        // 1:1, its labels at the UI font's size: a legend wider than the view (made before a resize) is cut, not squeezed.
        p.drawImage(QPoint((width() - m_legend.width()) / 2, height() - m_legend.height()), m_legend);
    }
    // The caption wraps in a narrow view rather than running out of it (the class view's legend is long).
    p.setPen(Qt::white);
    const QRect text =
        p.fontMetrics().boundingRect(QRect(6, 3, std::max(40, width() - 12), height()), Qt::TextWordWrap, m_caption);
    p.fillRect(text.adjusted(-6, -3, 6, 3), QColor(0, 0, 0, 150));
    p.drawText(text, Qt::TextWordWrap, m_caption);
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
