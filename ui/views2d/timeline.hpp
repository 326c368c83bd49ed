#pragma once
/// Timeline: a strip right under the seek slider, as wide as it, for clip review. Frames where obstacles nearer than the
/// look-ahead distance were seen are marked red (filled in as the clip is processed), bookmarks blue, the
/// current frame white; a click or drag seeks there.
#include <QWidget>
#include <set>

namespace parallax::ui {

class Timeline : public QWidget {
    Q_OBJECT
public:
    explicit Timeline(QWidget* parent = nullptr);
    void setFrameCount(qint64 count);  ///< 0: not a seekable clip (the strip is disabled)
    void setCurrent(qint64 frame);
    void markEvent(qint64 frame, bool obstacle);
    void toggleBookmark(qint64 frame);
    const std::set<qint64>& events() const { return m_events; }
    const std::set<qint64>& bookmarks() const { return m_bookmarks; }
    /// The nearest event or bookmark after (direction > 0) or before the current frame; -1 when none.
    qint64 nextMark(int direction) const;
    QSize sizeHint() const override { return {600, 22}; }
    /// Where frame 0 and the last frame sit from the ends: the seek slider's handle half-length, so that a frame's
    /// mark lies under the handle's centre when the slider shows that frame.
    void setEndMargin(int px);
    /// The x of a frame's mark (frames 0 .. count - 1 between the end margins).
    double xOf(qint64 frame) const;

Q_SIGNALS:
    void seekRequested(qint64 frame);

protected:
    void paintEvent(QPaintEvent*) override;
    void mousePressEvent(QMouseEvent* e) override;
    void mouseMoveEvent(QMouseEvent* e) override;

private:
    qint64 frameAt(int x) const;
    qint64 m_count = 0, m_current = -1;
    int m_endMargin = 4;
    std::set<qint64> m_events, m_bookmarks;
};

}  // namespace parallax::ui
