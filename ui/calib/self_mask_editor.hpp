#pragma once
/// SelfMaskEditor: draws the vehicle's own parts (calib::SelfMask) on the left and right rectified views, and saves
/// them as a mask file in raw image px, which the window then applies by reopening the source with ?self_mask=FILE.
/// A click on a view adds a point to that view's open polygon; a double click, Enter or "Close polygon" closes it;
/// Backspace or "Undo" takes back the last point (or, with no open polygon, the view's last polygon); Esc drops the
/// open polygon. Points are kept in rectified px, as drawn, and only mapped to raw px when saved: each edge is cut
/// into pieces of at most kEdgeStepPx first, so that the saved polygon follows the edge seen, bent by the lens.
#include <QWidget>
#include <array>
#include <vector>

#include "calib/calibration.hpp"
#include "calib/rectifier.hpp"

class QLabel;
class QPushButton;

namespace parallax::ui {

class SelfMaskEditor : public QWidget {
    Q_OBJECT
public:
    explicit SelfMaskEditor(QWidget* parent = nullptr);

    /// Starts over from a source's calibration: its mask (raw px) becomes the drawing; its rectification maps points.
    Status setSource(const calib::StereoCalibration& calibration, const calib::RectifyParams& rectify);
    bool hasSource() const { return m_rectifier.configured(); }
    /// The drawing belongs to these cameras (another clip of the same rig keeps it; other cameras start over).
    bool drawsFor(const calib::StereoCalibration& calibration) const { return hasSource() && calib::sameCameras(calibration, m_calibration); }
    /// Changed since it started or was last saved.
    bool unsaved() const { return m_unsaved; }
    /// The drawing was saved to `path` (the window applied it): Save suggests that file next time.
    void markSaved(const QString& path);
    /// Another crop or rectification of the same cameras (rectify.*): the drawing is carried over through raw px, so
    /// it stays on the parts it was drawn on. Nothing changes when the settings are the ones in use.
    Status setRectification(const calib::StereoCalibration& calibration, const calib::RectifyParams& rectify);

    void addPoint(calib::CameraView view, QPointF rectifiedPixel);
    /// Closes the view's open polygon (at least 3 points; fewer are kept open and the reason shown).
    bool closePolygon(calib::CameraView view);
    void undo(calib::CameraView view);
    void dropOpenPolygon(calib::CameraView view);
    void clear(calib::CameraView view);
    /// The keys of a view with the focus while drawing (Help > Keyboard shortcuts lists them).
    struct DrawingKey {
        int key;
        const char* name;
        const char* does;
    };
    static constexpr DrawingKey kDrawingKeys[] = {{Qt::Key_Return, "Enter", "close the open polygon"},
                                                  {Qt::Key_Enter, "Enter (keypad)", "close the open polygon"},
                                                  {Qt::Key_Backspace, "Backspace", "take back the last point, or the last polygon"},
                                                  {Qt::Key_Escape, "Esc", "drop the open polygon"}};
    /// A key pressed on a view: false when it is none of kDrawingKeys.
    bool handleKey(calib::CameraView view, int key);

    /// In rectified px, for drawing over the views.
    const std::vector<QPolygonF>& closedPolygons(calib::CameraView view) const { return m_closed[index(view)]; }
    const QPolygonF& openPolygon(calib::CameraView view) const { return m_open[index(view)]; }
    /// The closed polygons in raw px, as saved (open ones are not part of it).
    calib::SelfMask mask() const;
    /// Writes mask() (atomically, with the image size it was drawn for); on failure nothing is written. An existing
    /// file that is not a self mask (a calibration, a config) is refused, not replaced.
    Status save(const QString& path) const;

    static constexpr double kEdgeStepPx = 8.0;

Q_SIGNALS:
    void changed();  ///< the drawing changed: redraw the views
    /// "Save and apply" chose a file and wrote it: the window reopens the source with it.
    void saved(QString path);

private:
    static int index(calib::CameraView view) { return view == calib::CameraView::Left ? 0 : 1; }
    void chooseFileAndSave();
    void updateSummary();
    void edited();  ///< after every change of the drawing

    calib::StereoCalibration m_calibration;
    calib::Rectifier m_rectifier;
    calib::RectifyParams m_rectify;
    cv::Size m_imageSize;
    std::string m_origin;  ///< the mask file the drawing started from or was saved to, if any
    bool m_unsaved = false;
    std::array<std::vector<QPolygonF>, 2> m_closed;
    std::array<QPolygonF, 2> m_open;
    calib::CameraView m_active = calib::CameraView::Right;
    QLabel* m_summary = nullptr;
    QLabel* m_note = nullptr;
    QPushButton* m_save = nullptr;
};

}  // namespace parallax::ui
