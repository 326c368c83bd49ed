#include "views3d/scene_view.hpp"

#include <algorithm>
#include <numeric>

#include <QVTKOpenGLNativeWidget.h>
#include <vtkActor.h>
#include <vtkAxesActor.h>
#include <vtkBillboardTextActor3D.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkImageData.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkSphereSource.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFutureWatcher>
#include <QLabel>
#include <QSurfaceFormat>
#include <QTimer>
#include <QToolButton>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrentRun>
#include <cmath>
#include <cstring>

#include "cloud/cloud.hpp"
#include "views2d/stage_images.hpp"
#include "widgets/flow_layout.hpp"

namespace parallax::ui {
namespace {

using Rgb = std::array<unsigned char, 3>;

/// Line segments and filled polygons with one colour per cell, gathered for one frame.
class Shapes {
public:
    Shapes() {
        m_colours->SetNumberOfComponents(3);
        m_colours->SetName("colour");
    }
    void polyline(const std::vector<cv::Point3d>& pts, Rgb colour, bool closed = false) {
        std::vector<vtkIdType> ids;
        for (const auto& p : pts) ids.push_back(m_points->InsertNextPoint(p.x, p.y, p.z));
        if (closed && !ids.empty()) ids.push_back(ids.front());
        m_lines->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
        m_colours->InsertNextTypedTuple(colour.data());
    }
    void polygon(const std::vector<cv::Point3d>& pts, Rgb colour) {
        std::vector<vtkIdType> ids;
        for (const auto& p : pts) ids.push_back(m_points->InsertNextPoint(p.x, p.y, p.z));
        m_polys->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
        m_polyColours.push_back(colour);
    }
    /// Fills `data` (lines first, then polygons: VTK orders cell data that way).
    void moveInto(vtkPolyData* data) {
        for (const Rgb& c : m_polyColours) m_colours->InsertNextTypedTuple(c.data());
        data->Initialize();
        data->SetPoints(m_points);
        data->SetLines(m_lines);
        data->SetPolys(m_polys);
        data->GetCellData()->SetScalars(m_colours);
    }

private:
    vtkNew<vtkPoints> m_points;
    vtkNew<vtkCellArray> m_lines, m_polys;
    vtkNew<vtkUnsignedCharArray> m_colours;
    std::vector<Rgb> m_polyColours;
};

vtkSmartPointer<vtkActor> actorFor(vtkPolyData* data, bool cellColours) {
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputData(data);
    mapper->SetColorModeToDirectScalars();
    if (cellColours) mapper->SetScalarModeToUseCellData();
    else mapper->SetScalarModeToUsePointData();
    auto actor = vtkSmartPointer<vtkActor>::New();
    actor->SetMapper(mapper);
    return actor;
}

/// Height of the ground below the camera from the V-disparity road line (d = s1 * row + s0 gives
/// h = baseline / s1 for a level camera); 0 (the camera's own plane) when no line was found.
double groundHeightM(const pipeline::FrameResult& r) {
    if (!r.roadProfile || r.roadProfile->s1 <= 1e-6) return 0.0;
    const double h = r.baselineM / r.roadProfile->s1;
    return h > 0 && h < 20 ? h : 0.0;
}

}  // namespace

void prepareOpenGL() { QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat()); }

struct SceneView::Scene {
    QVTKOpenGLNativeWidget* widget = nullptr;
    vtkNew<vtkGenericOpenGLRenderWindow> window;
    vtkNew<vtkRenderer> renderer;
    vtkNew<vtkPolyData> cloud, shapes, areas;
    vtkSmartPointer<vtkActor> cloudActor, shapesActor, areasActor;
    vtkNew<vtkAxesActor> axes;
    std::vector<vtkSmartPointer<vtkSphereSource>> sphereSources;
    std::vector<vtkSmartPointer<vtkActor>> spheres;
    std::vector<vtkSmartPointer<vtkBillboardTextActor3D>> labels;
    std::vector<cloud::ColoredPoint> points;
    /// The results the cloud shows and is being built from: the result itself, not its index or generation (the same
    /// frame again after a parameter change is another cloud, and another source starts its generations again).
    pipeline::FrameResultPtr cloudResult, buildingResult;
    std::int64_t cloudFrame() const { return cloudResult ? cloudResult->index : -1; }
    int visibleSpheres = 0, regions = 0;
    double groundY = 0;
    QFutureWatcher<std::vector<cloud::ColoredPoint>> builder;

    void growSpheres(std::size_t n) {
        while (spheres.size() < n) {
            auto source = vtkSmartPointer<vtkSphereSource>::New();
            source->SetThetaResolution(24);
            source->SetPhiResolution(16);
            vtkNew<vtkPolyDataMapper> mapper;
            mapper->SetInputConnection(source->GetOutputPort());
            auto actor = vtkSmartPointer<vtkActor>::New();
            actor->SetMapper(mapper);
            actor->GetProperty()->SetOpacity(0.45);
            auto label = vtkSmartPointer<vtkBillboardTextActor3D>::New();
            label->GetTextProperty()->SetFontSize(14);
            label->GetTextProperty()->SetBold(true);
            // On a dark box, as in the 2D views: the sphere behind it has the label's own colour.
            label->GetTextProperty()->SetBackgroundColor(0.0, 0.0, 0.0);
            label->GetTextProperty()->SetBackgroundOpacity(0.65);
            renderer->AddActor(actor);
            renderer->AddActor(label);
            sphereSources.push_back(source);
            spheres.push_back(actor);
            labels.push_back(label);
        }
    }
};

SceneView::SceneView(QWidget* parent) : QWidget(parent), m_scene(std::make_unique<Scene>()) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(2, 2, 2, 2);
    // The controls wrap onto a second row in a narrow dock rather than eliding their labels.
    auto* controls = new QWidget(this);
    auto* bar = new FlowLayout(controls);
    bar->setContentsMargins(0, 0, 0, 0);
    QSizePolicy wrapping(QSizePolicy::Preferred, QSizePolicy::Preferred);
    wrapping.setHeightForWidth(true);
    controls->setSizePolicy(wrapping);
    auto button = [&](const QString& text, const QString& tip, auto&& onClick) {
        auto* b = new QToolButton(controls);
        b->setText(text);
        b->setToolTip(tip);
        connect(b, &QToolButton::clicked, this, onClick);
        bar->addWidget(b);
        return b;
    };
    button("Reset view", "Oblique view of the whole field of perception", [this] { applyPreset(Preset::Reset); });
    button("Top-down", "Look straight down on the ground plane, forward up", [this] { applyPreset(Preset::TopDown); });
    button("Follow camera", "Look from just behind the drone's camera", [this] { applyPreset(Preset::FollowCamera); });
    m_colorBy = new QComboBox(controls);
    m_colorBy->addItems({"colour: intensity", "colour: depth"});
    m_colorBy->setToolTip("Colour the point cloud by the left image or by distance (near = warm)");
    bar->addWidget(m_colorBy);
    m_voxel = new QDoubleSpinBox(controls);
    m_voxel->setRange(0.0, 1.0);
    m_voxel->setSingleStep(0.01);
    m_voxel->setDecimals(2);
    m_voxel->setValue(0.05);
    m_voxel->setSuffix(" m voxel");
    m_voxel->setToolTip("Edge of the voxel the cloud is downsampled with (PCL VoxelGrid); 0 shows every point");
    bar->addWidget(m_voxel);
    layout->addWidget(controls);
    connect(m_colorBy, qOverload<int>(&QComboBox::currentIndexChanged), this, [this] { requestCloud(); });
    connect(m_voxel, qOverload<double>(&QDoubleSpinBox::valueChanged), this, [this] { requestCloud(); });

    Scene& s = *m_scene;
    s.window->AddRenderer(s.renderer);
    s.renderer->SetBackground(0.09, 0.09, 0.11);
    // FXAA instead of VTK's default 8x multisampling: with software OpenGL a render took 21 ms multisampled
    // and 10-12 ms with FXAA (the slider-to-redrawn latency with the 3D view in front 87 -> 66-73 ms).
    s.window->SetMultiSamples(0);
    s.renderer->SetUseFXAA(true);
    m_info = new QLabel("no frame yet", this);
    m_info->setWordWrap(true);  // a long line would set the dock's (and the window's) minimum width
    m_info->setAlignment(Qt::AlignLeft | Qt::AlignTop);
    layout->addWidget(m_info);
    fitInfoHeight();

    s.cloudActor = actorFor(s.cloud, false);
    s.cloudActor->GetProperty()->SetPointSize(2);
    s.shapesActor = actorFor(s.shapes, true);
    s.shapesActor->GetProperty()->SetLineWidth(2);
    s.areasActor = actorFor(s.areas, true);
    s.areasActor->GetProperty()->SetOpacity(0.35);
    s.axes->SetTotalLength(0.5, 0.5, 0.5);
    s.axes->SetAxisLabels(false);
    for (vtkProp* p : std::initializer_list<vtkProp*>{s.cloudActor, s.shapesActor, s.areasActor, s.axes}) s.renderer->AddActor(p);

    connect(&s.builder, &QFutureWatcher<std::vector<cloud::ColoredPoint>>::finished, this, [this] {
        Scene& sc = *m_scene;
        sc.points = sc.builder.result();
        sc.cloudResult = std::move(sc.buildingResult);
        vtkNew<vtkPoints> pts;
        vtkNew<vtkCellArray> verts;
        vtkNew<vtkUnsignedCharArray> colours;
        colours->SetNumberOfComponents(3);
        pts->SetNumberOfPoints(static_cast<vtkIdType>(sc.points.size()));
        colours->SetNumberOfTuples(static_cast<vtkIdType>(sc.points.size()));
        for (vtkIdType i = 0; i < static_cast<vtkIdType>(sc.points.size()); ++i) {
            const auto& p = sc.points[static_cast<std::size_t>(i)];
            pts->SetPoint(i, p.x, p.y, p.z);
            const unsigned char rgb[3] = {p.r, p.g, p.b};
            colours->SetTypedTuple(i, rgb);
            verts->InsertNextCell(1, &i);
        }
        sc.cloud->Initialize();
        sc.cloud->SetPoints(pts);
        sc.cloud->SetVerts(verts);
        sc.cloud->GetPointData()->SetScalars(colours);
        m_building = false;
        updateInfo();
        requestRender();
        Q_EMIT cloudShown(sc.cloudFrame());
        if (m_cloudWanted) requestCloud();
    });
}

SceneView::~SceneView() { m_scene->builder.waitForFinished(); }

void SceneView::setResult(pipeline::FrameResultPtr result, double farthestM) {
    m_result = std::move(result);
    m_farthestM = farthestM;
    if (isVisible()) refresh();
}

void SceneView::showEvent(QShowEvent* e) {
    QWidget::showEvent(e);
    refresh();  // it may have missed results while hidden
}

void SceneView::paintEvent(QPaintEvent* e) {
    QWidget::paintEvent(e);
    // The render widget is made on the first paint, not the first show: when the main window first shows,
    // every tabbed dock is shown for a moment before the tab bars hide all but the front one, and only the
    // front one is painted.
    if (!m_scene->widget)
        QTimer::singleShot(0, this, [this] {
            if (!isVisible() || m_scene->widget) return;
            ensureRenderWidget();
            refresh();
        });
}

void SceneView::ensureRenderWidget() {
    Scene& s = *m_scene;
    if (s.widget) return;
    // Made when first shown: an OpenGL widget switches its whole top-level window to OpenGL composition,
    // which with software OpenGL cost every other view's repaint ~10 ms while the 3D view was never opened.
    s.widget = new QVTKOpenGLNativeWidget(this);
    // Small enough that the controls, wrapped onto two rows in a narrow dock, and the info lines keep their place.
    s.widget->setMinimumSize(240, 120);
    s.widget->setRenderWindow(s.window);
    vtkNew<vtkInteractorStyleTrackballCamera> style;
    s.widget->interactor()->SetInteractorStyle(style);
    static_cast<QVBoxLayout*>(layout())->insertWidget(1, s.widget, 1);  // between the tool bar and the info line
}

void SceneView::requestRender() {
    // The widget's paint only shows the last vtkRenderWindow::Render (VTK renders on request, not on paint), so
    // a change of the scene must render. One render per event-loop pass however many changes it brought.
    if (!m_scene->widget || m_renderPending) return;
    m_renderPending = true;
    QTimer::singleShot(0, this, [this] {
        m_renderPending = false;
        if (m_scene->widget && isVisible()) m_scene->window->Render();
    });
}

QImage SceneView::shownImage() { return m_scene->widget ? m_scene->widget->grabFramebuffer() : QImage(); }

void SceneView::refresh() {
    if (!m_result) return;
    drawOverlays(*m_result);
    if (!m_presetApplied) {
        applyPreset(Preset::Reset);
        m_presetApplied = true;
    }
    // The same frame again after a parameter change is another cloud (it was left stale on a paused frame).
    if (m_result != m_scene->cloudResult && m_result != m_scene->buildingResult) requestCloud();
    requestRender();
}

void SceneView::requestCloud() {
    if (!m_result) return;
    if (m_building) {
        m_cloudWanted = true;  // only the newest frame is built next, never a backlog
        return;
    }
    m_cloudWanted = false;
    m_building = true;
    cloud::CloudOptions options;
    options.colorBy = m_colorBy->currentIndex() == 1 ? cloud::ColorBy::Depth : cloud::ColorBy::Intensity;
    options.voxelLeafM = static_cast<float>(m_voxel->value());
    options.maxRangeM = static_cast<float>(m_farthestM * 1.5);
    pipeline::FrameResultPtr r = m_result;
    m_scene->buildingResult = r;
    m_scene->builder.setFuture(QtConcurrent::run([r, options] { return cloud::buildCloud(r->points, r->rectifiedLeft, options); }));
}

void SceneView::drawOverlays(const pipeline::FrameResult& r) {
    Scene& s = *m_scene;
    const double gy = groundHeightM(r);
    s.groundY = gy;
    Shapes shapes, areas;

    // Camera frustum to 1 m and the image's corners.
    const double f = r.focalPx > 0 ? r.focalPx : 1.0;
    const int w = r.points.cols, h = r.points.rows;
    std::vector<cv::Point3d> corners;
    for (const auto& [u, v] : std::initializer_list<std::pair<int, int>>{{0, 0}, {w, 0}, {w, h}, {0, h}})
        corners.emplace_back((u - r.principalPx.x) / f, (v - r.principalPx.y) / f, 1.0);
    shapes.polyline(corners, {230, 230, 230}, true);
    for (const auto& c : corners) shapes.polyline({{0, 0, 0}, c}, {230, 230, 230});

    s.regions = 0;
    if (r.regions) {
        const auto& reg = *r.regions;
        const double zf = m_farthestM;
        const auto rad = [](double deg) { return deg * M_PI / 180.0; };
        const cv::Point3d left(zf * std::tan(rad(reg.fovLeftDeg)), gy, zf), right(zf * std::tan(rad(reg.fovRightDeg)), gy, zf);
        shapes.polyline({left, {0, gy, 0}, right}, {160, 160, 160});  // horizontal angle of view
        shapes.polyline({left, right}, {160, 160, 160});              // the far edge z_f
        auto ground = [gy](const ground::Trapezoid& t) {
            return std::vector<cv::Point3d>{{t.frontLeft.x, gy, t.frontLeft.y}, {t.frontRight.x, gy, t.frontRight.y},
                                            {t.rearRight.x, gy, t.rearRight.y}, {t.rearLeft.x, gy, t.rearLeft.y}};
        };
        for (const auto& g : reg.grids) {
            if (!g.blocked) continue;
            ++s.regions;
            areas.polygon(ground(g.area), {220, 40, 40});
            shapes.polyline(ground(g.margin), {255, 200, 60}, true);
        }
        if (!reg.waypoint.rotate) {
            const cv::Point3d wp(reg.waypoint.xM, gy, reg.waypoint.zM);
            shapes.polyline({{0, gy, 0}, wp}, {80, 220, 255});
            shapes.polyline({{wp.x - 0.3, gy, wp.z}, {wp.x + 0.3, gy, wp.z}}, {80, 220, 255});
            shapes.polyline({{wp.x, gy, wp.z - 0.3}, {wp.x, gy, wp.z + 0.3}}, {80, 220, 255});
        }
    }
    shapes.moveInto(s.shapes);
    areas.moveInto(s.areas);

    // Spheres: a pool of actors, the unused ones hidden. Only the nearest few carry a label: dozens of labels at
    // similar depths pile into one unreadable smear, and the nearest are the ones that matter for flying.
    s.growSpheres(r.obstacles.size());
    std::vector<std::size_t> byDistance(r.obstacles.size());
    std::iota(byDistance.begin(), byDistance.end(), std::size_t{0});
    const auto labelled = byDistance.begin() + static_cast<std::ptrdiff_t>(std::min(byDistance.size(), kLabelledObstacles));
    std::partial_sort(byDistance.begin(), labelled, byDistance.end(),
                      [&](std::size_t a, std::size_t b) { return r.obstacles[a].nearestM < r.obstacles[b].nearestM; });
    std::vector<bool> hasLabel(r.obstacles.size(), false);
    for (auto it = byDistance.begin(); it != labelled; ++it) hasLabel[*it] = true;
    for (std::size_t i = 0; i < s.spheres.size(); ++i) {
        const bool used = i < r.obstacles.size();
        s.spheres[i]->SetVisibility(used);
        s.labels[i]->SetVisibility(used && hasLabel[i]);
        if (!used) continue;
        const auto& o = r.obstacles[i];
        const QColor c = idColour(o.id);
        s.sphereSources[i]->SetCenter(o.centerM[0], o.centerM[1], o.centerM[2]);
        s.sphereSources[i]->SetRadius(std::max(0.02, o.radiusM));
        s.spheres[i]->GetProperty()->SetColor(c.redF(), c.greenF(), c.blueF());
        s.labels[i]->SetPosition(o.centerM[0], o.centerM[1] - o.radiusM - 0.1, o.centerM[2]);
        s.labels[i]->SetInput(QString("#%1  %2 m").arg(o.id).arg(o.nearestM, 0, 'f', 1).toUtf8().constData());
        s.labels[i]->GetTextProperty()->SetColor(c.redF(), c.greenF(), c.blueF());
    }
    s.visibleSpheres = static_cast<int>(r.obstacles.size());
    updateInfo();
}

void SceneView::fitInfoHeight() {
    // As many lines as the text takes at the view's width (at least two): a word-wrapped label kept shorter than its
    // text drew it centred and cut, its first line under the 3D area, in a narrow dock.
    // Four lines at most: before the view is laid out its width is nominal, and the text's height at that width
    // would raise the window's minimum past the screen.
    const int line = m_info->fontMetrics().lineSpacing();
    const int needed = isVisible() && width() >= 200 ? m_info->heightForWidth(width() - 4) + 4 : 0;
    m_info->setMinimumHeight(std::clamp(needed, 2 * line + 6, 4 * line + 6));
}

void SceneView::resizeEvent(QResizeEvent* e) {
    QWidget::resizeEvent(e);
    fitInfoHeight();
}

void SceneView::updateInfo() {
    if (!m_result) return;
    const Scene& s = *m_scene;
    const qint64 cloudFrame = s.cloudFrame();
    m_info->setText(
        QString("frame %1: %2 points%3, %4 sphere(s)%7, %5 blocked region(s)%6")
            .arg(m_result->index)
            .arg(s.points.size())
            .arg(cloudFrame == m_result->index ? QString() : QString(" (of frame %1)").arg(cloudFrame))
            .arg(s.visibleSpheres)
            .arg(s.regions)
            .arg(m_result->regions ? QString(", ground %1 m below").arg(s.groundY, 0, 'f', 2) : QString(", ground path off"))
            .arg(s.visibleSpheres > static_cast<int>(kLabelledObstacles)
                     ? QString(" (the nearest %1 labelled)").arg(kLabelledObstacles)
                     : QString()));
    fitInfoHeight();
}

void SceneView::applyPreset(Preset preset) {
    vtkCamera* cam = m_scene->renderer->GetActiveCamera();
    const double zf = m_farthestM, gy = m_scene->groundY;
    switch (preset) {
        case Preset::Reset:  // behind, above and to the right, the whole field of perception in view
            cam->SetFocalPoint(0, gy * 0.5, zf * 0.3);
            cam->SetPosition(zf * 0.18, gy - zf * 0.28, -zf * 0.12);
            cam->SetViewUp(0, -1, 0);
            break;
        case Preset::TopDown:  // looking down (+y), forward (+z) up on the screen, right is +x
            cam->SetFocalPoint(0, gy, zf * 0.5);
            cam->SetPosition(0, gy - zf * 1.6, zf * 0.5);
            cam->SetViewUp(0, 0, 1);
            break;
        case Preset::FollowCamera:  // just behind and above the drone's camera, looking where it looks
            cam->SetFocalPoint(0, 0, zf * 0.5);
            cam->SetPosition(0, -0.4, -1.5);
            cam->SetViewUp(0, -1, 0);
            break;
    }
    cam->SetViewAngle(50);
    m_scene->renderer->ResetCameraClippingRange();
    requestRender();
}

QImage SceneView::snapshot() {
    ensureRenderWidget();
    // A render widget made a moment ago has no OpenGL context yet; a framebuffer grab initialises it.
    if (!m_scene->widget->isValid()) m_scene->widget->grabFramebuffer();
    m_scene->window->Render();
    vtkNew<vtkWindowToImageFilter> grab;
    grab->SetInput(m_scene->window);
    grab->SetInputBufferTypeToRGB();
    grab->ReadFrontBufferOff();
    grab->Update();
    vtkImageData* image = grab->GetOutput();
    int dims[3] = {0, 0, 0};
    image->GetDimensions(dims);
    QImage out(dims[0], dims[1], QImage::Format_RGB888);
    const auto* src = static_cast<const unsigned char*>(image->GetScalarPointer());
    if (!src) return {};
    for (int y = 0; y < dims[1]; ++y)  // VTK's rows run bottom-up
        std::memcpy(out.scanLine(dims[1] - 1 - y), src + static_cast<std::size_t>(y) * dims[0] * 3, static_cast<std::size_t>(dims[0]) * 3);
    return out;
}

Status SceneView::saveCloud(const QString& path) const { return cloud::saveCloud(m_scene->points, path.toStdString()); }
std::size_t SceneView::cloudPointCount() const { return m_scene->points.size(); }
int SceneView::sphereCount() const { return m_scene->visibleSpheres; }
int SceneView::regionCount() const { return m_scene->regions; }
std::int64_t SceneView::cloudFrame() const { return m_scene->cloudFrame(); }
std::uint64_t SceneView::cloudGeneration() const { return m_scene->cloudResult ? m_scene->cloudResult->configGeneration : 0; }

}  // namespace parallax::ui
