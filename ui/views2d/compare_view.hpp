#pragma once
/// CompareView: A/B compare. The frame on screen processed under two configurations, A = the config in force and
/// B = a loaded file, the Tune dock's best or the config before the last change, each by a fresh pipeline on its own
/// (pipeline::processClipFrame: neither carries history the other lacks), side by side: both disparities, their
/// difference, the sectors each would send, the obstacles, and the keys that differ; on demand both configurations'
/// scores on the whole clip. The work runs off the GUI thread.
#include <QFuture>
#include <QWidget>
#include <atomic>
#include <functional>
#include <optional>

#include "config/pipeline_config.hpp"
#include "pipeline/clip_score.hpp"
#include "pipeline/frame_result.hpp"

class QLabel;
class QPushButton;

namespace parallax::ui {

class EngineBridge;
class ImageView;
class SectorPlot;

/// |d_A - d_B| in px as a picture: black where they agree, brighter red up to 4 px and more; blue where only one of
/// them has a disparity; dark grey where neither has.
QImage disparityDifferenceImage(const stereo::DisparityMap& a, const stereo::DisparityMap& b);

class CompareView : public QWidget {
    Q_OBJECT
public:
    using ConfigSource = std::function<std::optional<config::PipelineConfig>()>;
    /// currentFrame: the index of the frame on screen (-1: none).
    CompareView(EngineBridge& engine, std::function<qint64()> currentFrame, QWidget* parent = nullptr);
    ~CompareView() override;  ///< cancels a scoring in progress and waits for it

    /// Where the B buttons take their config from (the Tune dock, the undo stack).
    void setSources(ConfigSource tuneBest, ConfigSource beforeLastChange);
    void setConfigB(const config::PipelineConfig& b, const QString& name);
    /// Loads B from a YAML file (strict); on a problem B is unchanged and the report shown.
    bool loadConfigB(const QString& path);
    const std::optional<config::PipelineConfig>& configB() const { return m_b; }

    /// Processes frame `index` of the open clip under A and B; compared(ok, message) tells the outcome.
    bool compareFrame(qint64 index);
    /// Scores A and B on the whole open clip; scored(ok, message) tells the outcome.
    bool scoreBoth();
    bool busy() const { return m_busy; }

    const std::optional<pipeline::FrameResult>& resultA() const { return m_resultA; }
    const std::optional<pipeline::FrameResult>& resultB() const { return m_resultB; }
    const QImage& differenceImage() const;
    QString summary() const;
    QString message() const;
    const std::vector<pipeline::ClipScore>& scores() const { return m_scores; }  ///< A then B, after scoreBoth

Q_SIGNALS:
    void compared(bool ok, QString message);
    void scored(bool ok, QString message);

private:
    bool clipOfEngine(pipeline::ClipEntry& clip, QString& why) const;
    void showComparison();
    void showScores();
    void setBusy(bool busy);
    void say(const QString& text, bool isError);

    EngineBridge& m_engine;
    std::function<qint64()> m_currentFrame;
    ConfigSource m_tuneBest, m_beforeLastChange;
    std::optional<config::PipelineConfig> m_b;
    QString m_bName;
    config::PipelineConfig m_aUsed, m_bUsed;  ///< what the shown comparison ran with
    QString m_bNameUsed;

    QLabel* m_bLabel = nullptr;
    QPushButton* m_fromFile = nullptr;
    QPushButton* m_fromTune = nullptr;
    QPushButton* m_fromUndo = nullptr;
    QPushButton* m_compare = nullptr;
    QPushButton* m_score = nullptr;
    ImageView* m_dispA = nullptr;
    ImageView* m_dispB = nullptr;
    ImageView* m_diff = nullptr;
    SectorPlot* m_sectorsA = nullptr;
    SectorPlot* m_sectorsB = nullptr;
    QLabel* m_summary = nullptr;
    QLabel* m_message = nullptr;  ///< refusals and errors (the comparison shown stays)
    QLabel* m_scoreTable = nullptr;

    bool m_busy = false;
    std::atomic<bool> m_cancel{false};  ///< set on destruction: a scoring in progress ends within a frame
    QFuture<void> m_work;
    std::optional<pipeline::FrameResult> m_resultA, m_resultB;
    std::vector<pipeline::ClipScore> m_scores;
};

}  // namespace parallax::ui
