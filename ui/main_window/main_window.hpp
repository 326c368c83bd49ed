#pragma once
/// MainWindow: the tuning and review window. Every stage of the newest result in dockable, tabbed views
/// (left with spheres and sensor cones, right, disparity, threshold, obstacle components, classes,
/// V-disparity, top-down regions and sectors, performance), the registry-generated parameter panel with
/// undo/redo, playback controls and pixel read-outs. It never processes images itself.
#include <QDockWidget>
#include <array>
#include <QLabel>
#include <QMainWindow>
#include <QMenu>
#include <QSettings>
#include <QSlider>
#include <QUndoStack>
#include <QUrl>
#include <QFuture>
#include <atomic>
#include <optional>

#include "calib/self_mask.hpp"
#include "engine/engine_bridge.hpp"
#include "params/presets.hpp"
#include "widgets/elided_label.hpp"

namespace parallax::ui {

class ImageView;
class ParameterPanel;
class PerformanceView;
class FlightLinkView;
class SceneView;
class TopDownView;
class Timeline;
class TunePanel;
class CompareView;
class MessageLog;
class SelfMaskEditor;

class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(EngineBridge& engine, QWidget* parent = nullptr);
    ~MainWindow() override;  ///< waits for a running frame export (told to stop first)

    /// Opens a source, with a calibration file that wins over the source's own when given; errors are shown whole
    /// and the current source keeps running. Returns success.
    bool openSource(const QString& uri, const QString& calibration = {}, const QString& selfMask = {});
    /// The persistent warning shown while the calibration is nominal (empty when it is real).
    QString calibrationWarning() const;
    /// Loads a YAML config strictly; on any problem nothing is applied and the report is shown.
    bool loadConfig(const QString& path);
    /// Applies a parameter change (undoable); on refusal the panel springs back and the reason is shown.
    bool applyChange(const config::PipelineConfig& next, const QString& what);
    /// Writes the drone bundle of the config in force and the source's calibration (same code as `parallax-cli export`).
    bool exportBundle(const QString& dir);
    /// Records every frame from now on into a new clip folder (lossless; opens again as a clip).
    bool startRecording(const QString& dir);
    bool stopRecording();
    /// Processes frames [first, last] of the source on a separate pipeline (the view keeps running) and
    /// writes obstacles.jsonl and the stage images into dir; frameExportFinished tells the outcome.
    bool startFrameExport(const QString& dir, qint64 first, qint64 last, bool saveImages);
    /// Saves the picture of the view dock named viewName ("view.3d", "view.disparity", ...) as PNG.
    bool saveSnapshot(const QString& viewName, const QString& path);
    /// Saves the 3D view's point cloud (PCD or PLY).
    bool saveCloud(const QString& path);
    /// What differs between the config in force (and the source's calibration) and a bundle's.
    Result<QStringList> compareWithBundle(const QString& dir) const;
    /// Applies a bundle's config (undoable); refusals are shown.
    bool applyBundle(const QString& dir);
    /// Applies a preset by name (shipped or the user's) as one undo step; the modified markers then compare with it.
    bool applyPreset(const QString& name);
    /// Saves the config in force as the user preset `name` (replace: overwrite a user preset of that name).
    bool savePreset(const QString& name, bool replace);
    PresetLibrary& presets() { return m_presets; }
    /// Keys whose values differ from the loaded file or preset (or the defaults when none was loaded).
    QStringList changesSinceLoaded() const;
    /// Brings the view dock named `name` ("3d" or "view.3d") to the front; false when there is none.
    bool raiseView(const QString& name);
    /// Shows a .tlog recording in the Flight link view (and raises it); errors are shown and nothing changes.
    bool openMavlinkRecording(const QString& path);
    FlightLinkView* flightLinkView() const { return m_flightLink; }
    /// Pauses on frame `index`; one past the clip's end (or below 0) shows the nearest frame there is, says so in the
    /// messages and returns false.
    bool showFramePaused(qint64 index);
    std::int64_t framesShown() const { return m_framesShown; }
    ImageView* disparityView() const { return m_disparityView; }
    ImageView* obstacleView() const { return m_obstacleView; }
    ImageView* leftView() const { return m_leftView; }
    ImageView* rightView() const { return m_rightView; }
    ImageView* thresholdView() const { return m_thresholdView; }
    QAction* epipolarAction() const { return m_epipolarAction; }
    QAction* selfMaskAction() const { return m_selfMaskAction; }
    /// Edit > Draw self mask: shows the Self mask panel, starting from the source's mask; clicks on the left and
    /// right views then draw. False (and the reason shown) without a source.
    bool startDrawingSelfMask();
    SelfMaskEditor* selfMaskEditor() const { return m_maskEditor; }
    /// Reopens the source with ?self_mask=path, on the frame shown when paused (the editor's Save and apply).
    bool applySelfMaskFile(const QString& path);
    ParameterPanel* parameterPanel() const { return m_panel; }
    TunePanel* tunePanel() const { return m_tune; }
    CompareView* compareView() const { return m_compare; }
    /// The config in force before the change that undo would revert (nullopt: nothing to undo).
    std::optional<config::PipelineConfig> configBeforeLastChange() const;
    SceneView* sceneView() const { return m_scene; }
    QUndoStack* undoStack() { return &m_undo; }
    Timeline* timeline() const { return m_timeline; }
    pipeline::FrameResultPtr currentResult() const { return m_current; }
    QAction* playAction() const { return m_playAction; }
    /// Dock places and sizes and the window's geometry (the app saves them on close and restores them at start).
    void saveLayout(QSettings& settings) const;
    bool restoreLayout(const QSettings& settings);
    /// View > Reset layout: the docks as they are when the window is made.
    void resetLayout();
    /// The app remembers the layout on close; tests do not.
    void setRememberLayout(bool remember) { m_rememberLayout = remember; }
    MessageLog* messageLog() const { return m_messages; }
    /// Every shortcut of the window with what it does, as table rows (Help > Keyboard shortcuts).
    QStringList shortcutList() const;
    QSlider* frameSlider() const { return m_frameSlider; }
    /// Help > First steps: what to do in the first minutes, with links into the documentation folder.
    static QString firstStepsHtml(const QString& docsDir);
    /// The shipped documentation (PREFIX/share/doc/parallax, or the source tree's docs/); empty when neither exists.
    static QString documentationDir();

Q_SIGNALS:
    void frameExportFinished(bool ok, QString message);

protected:
    void closeEvent(QCloseEvent* e) override;
    void showEvent(QShowEvent* e) override;
    void dragEnterEvent(QDragEnterEvent* e) override;
    void dropEvent(QDropEvent* e) override;

private Q_SLOTS:
    void showResult(const parallax::pipeline::FrameResultPtr& result);
    void showHover(QPoint pixel);
    /// Into the Messages dock (kept whole) and the status bar.
    void showError(const QString& message);
    void showWarning(const QString& message);

private:
    qint64 seekableFrameCount() const;  ///< 0 for a live source
    void showFirstSteps();
    void openDocument(const QUrl& url);  ///< with the desktop's program; says so when none opens it
    void keepTabTitlesWhole();
    void sizeDocksToWindow();
    void buildViews();
    void buildActions();
    void updateSourceControls();
    void drawViews();
    void chooseRecording(bool start);
    void chooseFrameExport();
    void chooseBundleImport();
    void onPanelChange(const config::PipelineConfig& next, const QString& key, bool final);
    friend class ConfigChangeCommand;
    bool applyQuietly(const config::PipelineConfig& cfg);
    /// applyChange, then the config is the reference of the modified markers (a loaded file, a preset).
    bool applyAsReference(const config::PipelineConfig& cfg, const QString& what);

    EngineBridge& m_engine;
    ImageView* m_leftView = nullptr;
    ImageView* m_rightView = nullptr;
    ImageView* m_disparityView = nullptr;
    ImageView* m_thresholdView = nullptr;
    ImageView* m_obstacleView = nullptr;
    ImageView* m_classView = nullptr;
    ImageView* m_vDisparityView = nullptr;
    ImageView* m_uDisparityView = nullptr;
    TopDownView* m_topDown = nullptr;
    PerformanceView* m_performance = nullptr;
    FlightLinkView* m_flightLink = nullptr;
    SceneView* m_scene = nullptr;
    ParameterPanel* m_panel = nullptr;
    TunePanel* m_tune = nullptr;
    CompareView* m_compare = nullptr;
    QSlider* m_frameSlider = nullptr;
    static constexpr int kLayoutVersion = 1;  ///< raise when the docks change: an old saved layout is then ignored
    QByteArray m_defaultLayout;
    bool m_rememberLayout = false;
    bool m_layoutRestored = false;  ///< a saved layout was restored: the first show keeps its dock sizes
    bool m_docksSized = false;
    MessageLog* m_messages = nullptr;
    SelfMaskEditor* m_maskEditor = nullptr;
    QDockWidget* m_maskDock = nullptr;
    QString m_lastMaskError;  ///< said once, not on every redraw
    bool drawingSelfMask() const;
    std::array<std::pair<ImageView*, calib::CameraView>, 2> cameraViews() const;  ///< the views a self mask is drawn on
    bool restartMaskDrawing();  ///< the drawing starts over from the current source's cameras and mask
    Timeline* m_timeline = nullptr;
    QLabel* m_frameLabel = nullptr;
    ElidedLabel* m_statsLabel = nullptr;  ///< what the frame found, then speed, then timing: shortened from the end
    QLabel* m_hoverLabel = nullptr;
    QAction* m_playAction = nullptr;
    QMenu* m_recentMenu = nullptr;
    QAction* m_epipolarAction = nullptr;
    QAction* m_selfMaskAction = nullptr;
    QAction* m_recordAction = nullptr;
    QLabel* m_recLabel = nullptr;
    QLabel* m_calibrationLabel = nullptr;  ///< persistent, while the calibration is nominal
    QString m_recordingDir;
    std::atomic<bool> m_closing{false};  ///< tells a running frame export to stop
    QFuture<void> m_export;
    QUndoStack m_undo;
    config::PipelineConfig m_loaded;       ///< the last loaded file or preset (defaults before any)
    PresetLibrary m_presets;
    config::PipelineConfig m_beforeDrag;   ///< config in force when the current slider drag started
    bool m_dragging = false;
    pipeline::FrameResultPtr m_current;
    std::int64_t m_framesShown = 0;
    double m_fpsEstimate = 0;
    qint64 m_lastShownMs = 0;
};

}  // namespace parallax::ui
