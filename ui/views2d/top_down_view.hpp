#pragma once
/// TopDownView: the field of perception seen from above (camera at the bottom centre, x right, z forward):
/// the horizontal angle of view, the obstacle-aware trapezoids and their safety margins, the chosen waypoint
/// path, and the 72 OBSTACLE_DISTANCE sectors as a polar plot: exactly the bins a flight controller receives.
#include <QWidget>

#include "pipeline/frame_result.hpp"

namespace parallax::ui {

class TopDownView : public QWidget {
    Q_OBJECT
public:
    explicit TopDownView(QWidget* parent = nullptr);
    void setResult(pipeline::FrameResultPtr result, double farthestM);
    QSize sizeHint() const override { return {480, 360}; }

protected:
    void paintEvent(QPaintEvent*) override;

private:
    pipeline::FrameResultPtr m_result;
    double m_farthestM = 20;
};

}  // namespace parallax::ui
