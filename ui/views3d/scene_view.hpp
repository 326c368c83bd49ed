#pragma once
/// SceneView: the 3D view of the current frame (VTK in a QVTKOpenGLNativeWidget). The point cloud
/// (built through PCL off the GUI thread, voxel-downsampled, coloured by intensity or depth), the obstacle
/// spheres in metres with ids and distances, the top-down field of perception on the ground plane
/// (obstacle-aware trapezoids, safety margins, horizontal angle of view, waypoint path), the camera
/// frustum and axes; reset, top-down and follow-camera presets. Camera frame: x right, y down, z forward.
/// While hidden (a background tab) it only remembers the newest result, so it never costs the engine.
#include <QImage>
#include <QWidget>
#include <memory>

#include "base/status.hpp"
#include "pipeline/frame_result.hpp"

class QComboBox;
class QDoubleSpinBox;
class QLabel;

namespace parallax::ui {

/// Sets the OpenGL surface format VTK's widget needs; call before constructing the QApplication.
void prepareOpenGL();

class SceneView : public QWidget {
    Q_OBJECT
public:
    enum class Preset { Reset, TopDown, FollowCamera };
    static constexpr std::size_t kLabelledObstacles = 8;  ///< labels on the nearest spheres only

    explicit SceneView(QWidget* parent = nullptr);
    ~SceneView() override;

    /// The newest result and the farthest perception distance z_f (m) the regions extend to.
    void setResult(pipeline::FrameResultPtr result, double farthestM);
    void applyPreset(Preset preset);
    /// The rendered picture of the VTK window (what the user sees in the 3D area).
    QImage snapshot();
    /// What the 3D area shows now, without rendering again (null before the view is first painted).
    QImage shownImage();
    /// Writes the current cloud (PCD or PLY by extension).
    Status saveCloud(const QString& path) const;

    std::size_t cloudPointCount() const;
    int sphereCount() const;
    int regionCount() const;  ///< blocked grids drawn as trapezoids
    std::int64_t cloudFrame() const;  ///< index of the frame whose cloud is shown, -1 before any
    std::uint64_t cloudGeneration() const;  ///< config generation of the result whose cloud is shown

Q_SIGNALS:
    void cloudShown(qint64 frame);

protected:
    void showEvent(QShowEvent* e) override;
    void resizeEvent(QResizeEvent* e) override;
    void paintEvent(QPaintEvent* e) override;

private:
    void fitInfoHeight();
    struct Scene;
    void refresh();
    void ensureRenderWidget();
    void requestRender();
    void requestCloud();
    void drawOverlays(const pipeline::FrameResult& r);
    void updateInfo();

    std::unique_ptr<Scene> m_scene;
    pipeline::FrameResultPtr m_result;
    double m_farthestM = 20;
    QComboBox* m_colorBy = nullptr;
    QDoubleSpinBox* m_voxel = nullptr;
    QLabel* m_info = nullptr;
    bool m_building = false;      ///< a cloud is being built on the worker
    bool m_cloudWanted = false;   ///< a newer result arrived while building
    bool m_presetApplied = false;
    bool m_renderPending = false;  ///< a render is queued for the next event-loop pass
};

}  // namespace parallax::ui
