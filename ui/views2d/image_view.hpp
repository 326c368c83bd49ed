#pragma once
/// ImageView: shows one pipeline image scaled to fit (aspect kept) with a caption, and reports the
/// image pixel under the mouse so the window can show disparity and depth there.
#include <QBrush>
#include <QImage>
#include <QWidget>
#include <optional>
#include <vector>

namespace parallax::ui {

/// What an image view draws over its image at the screen's scale: text and the grid band keep their size in screen
/// pixels whatever the image's resolution (drawn into a 1344-column street image shown 450 px wide, they were 5 px
/// tall).
struct ImageAnnotations {
    /// A cell of the band along the image's bottom edge, over image columns [u1, u2).
    struct BandCell {
        int u1 = 0, u2 = 0;
        QBrush fill;
        QString label;  ///< drawn when it fits the cell
    };
    /// Text about a region of the image (image px), on a dark box, always inside the image.
    struct Label {
        enum class Place {
            Above,  ///< over the region; under it where there is no room above, on it where neither fits
            Below,  ///< under the region, centred
        };
        QRectF region;
        QString text;
        QColor colour;
        Place place = Place::Above;
    };
    std::vector<BandCell> band;
    std::vector<Label> labels;
    bool empty() const { return band.empty() && labels.empty(); }
};

class ImageView : public QWidget {
    Q_OBJECT
public:
    explicit ImageView(const QString& caption, QWidget* parent = nullptr);
    void setImage(const QImage& image);
    const QImage& image() const { return m_image; }
    /// A strip drawn under the image, centred and unscaled (a colour legend); null removes it.
    void setLegend(const QImage& legend);
    const QImage& legend() const { return m_legend; }
    /// Drawn over the image at the screen's scale until replaced (an empty set removes them).
    void setAnnotations(ImageAnnotations annotations);
    const ImageAnnotations& annotations() const { return m_annotations; }
    QSize sizeHint() const override { return {480, 360}; }
    /// The image point under a widget position (pixel centres at whole numbers); nullopt outside the image. Within
    /// `grabPx` widget pixels of the image a position is held at its edge (a mask must reach the border).
    std::optional<QPointF> imagePointAt(QPoint widgetPos, int grabPx = 0) const;
    /// How many image pixels one pixel on screen spans (the view scales the image to fit); 1 without an image.
    double imagePixelsPerWidgetPixel() const;
    /// The widget position showing an image point (what a test clicks).
    QPoint widgetPointOf(QPointF imagePoint) const;

Q_SIGNALS:
    void hovered(QPoint imagePixel);  ///< (-1, -1) when the mouse leaves the image
    /// A press or a double click on the image (not on the border around it).
    void pressed(QPointF imagePoint, Qt::MouseButton button);
    void doubleClicked(QPointF imagePoint);
    /// A key pressed while the view has the focus (a click gives it the focus).
    void keyPressed(int key);

protected:
    void paintEvent(QPaintEvent*) override;
    void mouseMoveEvent(QMouseEvent* e) override;
    void mousePressEvent(QMouseEvent* e) override;
    void mouseDoubleClickEvent(QMouseEvent* e) override;
    void keyPressEvent(QKeyEvent* e) override;
    void leaveEvent(QEvent*) override;

private:
    static constexpr int kEdgeGrabPx = 8;  ///< presses this close outside the image land on its edge
    QRect imageRect() const;
    void paintAnnotations(QPainter& p, const QRect& onScreen) const;
    QString m_caption;
    QImage m_image;
    QImage m_legend;
    ImageAnnotations m_annotations;
};

}  // namespace parallax::ui
