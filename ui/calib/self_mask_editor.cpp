#include "calib/self_mask_editor.hpp"

#include <QFileDialog>
#include <QFileInfo>
#include <QGridLayout>
#include <QLabel>
#include <QPushButton>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

namespace parallax::ui {

using calib::CameraView;

SelfMaskEditor::SelfMaskEditor(QWidget* parent) : QWidget(parent) {
    auto* layout = new QVBoxLayout(this);
    auto* help = new QLabel(
        "Draw the vehicle's own parts (airframe, propeller guards, landing gear) on the <b>Left</b> and <b>Right</b> views: "
        "click to add points, double-click or Enter to close a polygon, Backspace to undo, Esc to drop the open polygon. "
        "Draw a few pixels beyond the parts' edges. Disparities that see the vehicle in either view are dropped.",
        this);
    help->setWordWrap(true);
    layout->addWidget(help);
    m_summary = new QLabel(this);
    m_summary->setObjectName("summary");
    layout->addWidget(m_summary);
    m_note = new QLabel(this);
    m_note->setObjectName("note");
    m_note->setWordWrap(true);
    layout->addWidget(m_note);
    auto* grid = new QGridLayout;
    auto button = [&](const QString& text, const QString& tip, int row, int column, auto&& onClick) {
        auto* b = new QPushButton(text, this);
        b->setToolTip(tip);
        connect(b, &QPushButton::clicked, this, onClick);
        grid->addWidget(b, row, column);
    };
    button("Close polygon", "Close the open polygon of the view last drawn on (Enter)", 0, 0, [this] { closePolygon(m_active); });
    button("Undo", "Take back the last point, or the last polygon (Backspace)", 0, 1, [this] { undo(m_active); });
    button("Clear left", "Remove every polygon of the left view", 1, 0, [this] { clear(CameraView::Left); });
    button("Clear right", "Remove every polygon of the right view", 1, 1, [this] { clear(CameraView::Right); });
    layout->addLayout(grid);
    m_save = new QPushButton("Save and apply...", this);
    m_save->setToolTip("Write the polygons to a mask file (raw image px) and reopen the source with it (?self_mask=FILE)");
    connect(m_save, &QPushButton::clicked, this, &SelfMaskEditor::chooseFileAndSave);
    layout->addWidget(m_save);
    layout->addStretch(1);
    updateSummary();
}

Status SelfMaskEditor::setSource(const calib::StereoCalibration& calibration, const calib::RectifyParams& rectify) {
    calib::Rectifier r;
    if (Status s = r.configure(calibration, rectify); !s) return s;
    m_rectifier = std::move(r);
    m_rectify = rectify;
    m_calibration = calibration;
    m_imageSize = calibration.imageSize;
    m_origin = calibration.selfMask.origin;
    m_unsaved = false;
    for (CameraView view : calib::kCameraViews) {
        m_closed[index(view)].clear();
        m_open[index(view)].clear();
        for (const calib::Polygon& raw : calibration.selfMask.of(view)) {
            QPolygonF drawn;
            for (const cv::Point2f& p : raw) {
                const cv::Point2f q = m_rectifier.rectifiedPixelOf(view, p);
                drawn << QPointF(q.x, q.y);
            }
            m_closed[index(view)].push_back(drawn);
        }
    }
    m_note->clear();
    updateSummary();
    Q_EMIT changed();
    return Status::ok();
}

Status SelfMaskEditor::setRectification(const calib::StereoCalibration& calibration, const calib::RectifyParams& rectify) {
    if (!hasSource() || param::sameSection(rectify, m_rectify)) return Status::ok();
    calib::Rectifier next;
    if (Status s = next.configure(calibration, rectify); !s) return s;
    for (CameraView view : calib::kCameraViews) {
        auto carry = [&](QPolygonF& polygon) {
            for (QPointF& p : polygon) {
                const cv::Point2f raw = m_rectifier.rawPixelOf(view, cv::Point2f(static_cast<float>(p.x()), static_cast<float>(p.y())));
                const cv::Point2f q = next.rectifiedPixelOf(view, raw);
                p = QPointF(q.x, q.y);
            }
        };
        for (QPolygonF& polygon : m_closed[index(view)]) carry(polygon);
        carry(m_open[index(view)]);
    }
    m_rectifier = std::move(next);
    m_rectify = rectify;
    updateSummary();
    Q_EMIT changed();
    return Status::ok();
}

void SelfMaskEditor::addPoint(CameraView view, QPointF p) {
    if (!hasSource()) return;
    m_active = view;
    p.setX(std::clamp(p.x(), 0.0, static_cast<double>(m_imageSize.width - 1)));
    p.setY(std::clamp(p.y(), 0.0, static_cast<double>(m_imageSize.height - 1)));
    m_open[index(view)] << p;
    m_note->clear();
    edited();
}

bool SelfMaskEditor::closePolygon(CameraView view) {
    m_active = view;
    QPolygonF& open = m_open[index(view)];
    if (open.size() < 3) {
        m_note->setText(QString("A polygon needs at least 3 points (the %1 view's open one has %2)")
                            .arg(view == CameraView::Left ? "left" : "right")
                            .arg(open.size()));
        return false;
    }
    m_closed[index(view)].push_back(open);
    open.clear();
    m_note->clear();
    edited();
    return true;
}

bool SelfMaskEditor::handleKey(CameraView view, int key) {
    switch (key) {
        case Qt::Key_Return:
        case Qt::Key_Enter: closePolygon(view); return true;
        case Qt::Key_Backspace: undo(view); return true;
        case Qt::Key_Escape: dropOpenPolygon(view); return true;
        default: return false;
    }
}

void SelfMaskEditor::edited() {
    m_unsaved = true;
    updateSummary();
    Q_EMIT changed();
}

void SelfMaskEditor::markSaved(const QString& path) {
    m_origin = path.toStdString();
    m_unsaved = false;
    updateSummary();
}

void SelfMaskEditor::undo(CameraView view) {
    m_active = view;
    QPolygonF& open = m_open[index(view)];
    if (!open.isEmpty()) open.removeLast();
    else if (!m_closed[index(view)].empty()) m_closed[index(view)].pop_back();
    else return;
    edited();
}

void SelfMaskEditor::dropOpenPolygon(CameraView view) {
    m_active = view;
    if (m_open[index(view)].isEmpty()) return;
    m_open[index(view)].clear();
    edited();
}

void SelfMaskEditor::clear(CameraView view) {
    m_closed[index(view)].clear();
    m_open[index(view)].clear();
    edited();
}

calib::SelfMask SelfMaskEditor::mask() const {
    calib::SelfMask out;
    out.drawnFor = m_imageSize;
    const auto w = static_cast<float>(m_imageSize.width), h = static_cast<float>(m_imageSize.height);
    for (CameraView view : calib::kCameraViews)
        for (const QPolygonF& drawn : m_closed[index(view)]) {
            calib::Polygon raw;
            for (int i = 0; i < drawn.size(); ++i) {
                const QPointF a = drawn[i], b = drawn[(i + 1) % drawn.size()];
                const int pieces = std::max(1, static_cast<int>(std::ceil(std::hypot(b.x() - a.x(), b.y() - a.y()) / kEdgeStepPx)));
                for (int k = 0; k < pieces; ++k) {
                    const QPointF p = a + (b - a) * (static_cast<double>(k) / pieces);
                    const cv::Point2f q = m_rectifier.rawPixelOf(view, cv::Point2f(static_cast<float>(p.x()), static_cast<float>(p.y())));
                    // A rectified view's border can show what lies beyond the raw image: held at its edge.
                    raw.emplace_back(std::clamp(q.x, 0.0f, w), std::clamp(q.y, 0.0f, h));
                }
            }
            out.of(view).push_back(std::move(raw));
        }
    return out;
}

Status SelfMaskEditor::save(const QString& path) const {
    // The file dialog asks before replacing a file, but not what the file is: a calibration chosen by mistake would go.
    if (QFileInfo::exists(path) && !calib::loadSelfMask(path.toStdString()))
        return Status::error(path.toStdString() + ": not replaced: it exists and is not a self mask file (a calibration or a config?); "
                                                  "choose another name");
    const calib::SelfMask m = mask();
    const std::string comment = "Self mask drawn in parallax on the rectified views, saved in raw image px (left = cam0, right = "
                                "cam1).\nUse it with --self-mask FILE or ?self_mask=FILE.";
    return calib::saveSelfMask(path.toStdString(), m, comment);
}

void SelfMaskEditor::chooseFileAndSave() {
    // The file the drawing started from or was saved to, when it is a mask file of its own (never a calibration that
    // holds the keys).
    const bool ownFile = !m_origin.empty() && calib::loadSelfMask(m_origin).isOk();
    const QString suggested = ownFile ? QString::fromStdString(m_origin) : QString("self-mask.yaml");
    const QString path = QFileDialog::getSaveFileName(this, "Save self mask", suggested, "Self mask (*.yaml *.yml)");
    if (path.isEmpty()) return;
    if (Status s = save(path); !s) {
        m_note->setText(QString::fromStdString(s.message()));
        return;
    }
    Q_EMIT saved(QFileInfo(path).absoluteFilePath());
}

void SelfMaskEditor::updateSummary() {
    if (!hasSource()) {
        m_summary->setText("Open a source first.");
        m_save->setEnabled(false);
        return;
    }
    auto describe = [&](CameraView view) {
        const auto& closed = m_closed[index(view)];
        const int open = static_cast<int>(m_open[index(view)].size());
        std::vector<calib::Polygon> rectified;
        for (const QPolygonF& drawn : closed) {
            rectified.emplace_back();
            for (const QPointF& p : drawn) rectified.back().emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
        }
        QString text = QString("%1 polygon(s), %2 % of the view").arg(closed.size()).arg(100 * calib::coveredShare(rectified, m_imageSize), 0, 'f', 1);
        if (open > 0) text += QString(", %1 point(s) open").arg(open);
        return text;
    };
    m_summary->setText("Left: " + describe(CameraView::Left) + "\nRight: " + describe(CameraView::Right));
    m_save->setEnabled(!m_closed[0].empty() || !m_closed[1].empty());
}

}  // namespace parallax::ui
