#pragma once
/// FlightLinkView: what the flight controller gets, decoded from the bytes Parallax would send: the sectors exactly
/// as encoded (after the mounting yaw, the sector filter and saturation) as a polar plot seen from above with the
/// nose up, the 3D obstacles as sent, message rates, the heartbeat, the inputs received and the latency. Two
/// sources: the running pipeline on the desk (each result goes through the same flight::MavlinkOutput as `fly`,
/// with no link, its bytes decoded by flight::LinkMonitor), or a .tlog recording scrubbed record by record.
#include <QWidget>
#include <memory>
#include <optional>

#include "base/frame.hpp"
#include "config/pipeline_config.hpp"
#include "flight/latency_stats.hpp"
#include "flight/link_monitor.hpp"
#include "flight/mavlink_output.hpp"
#include "mavlink/tlog.hpp"
#include "pipeline/frame_result.hpp"

class QLabel;
class QSlider;
class QPushButton;

namespace parallax::ui {

/// The polar plot itself.
class SectorPlot : public QWidget {
    Q_OBJECT
public:
    explicit SectorPlot(QWidget* parent = nullptr) : QWidget(parent) { setMinimumSize(220, 220); }
    void set(const std::optional<mavlink::ObstacleDistance>& sectors, const std::vector<mavlink::ObstacleDistance3d>& points);

protected:
    void paintEvent(QPaintEvent*) override;

private:
    std::optional<mavlink::ObstacleDistance> m_sectors;
    std::vector<mavlink::ObstacleDistance3d> m_points;
};

class FlightLinkView : public QWidget {
    Q_OBJECT
public:
    explicit FlightLinkView(QWidget* parent = nullptr);
    /// A result of the desk pipeline, with the config it ran under (the sector filter and 3D keys come from it).
    void addResult(const pipeline::FrameResult& r, const config::PipelineConfig& cfg);
    /// Shows a .tlog instead of the pipeline; errors name the file and the byte.
    Status openTlog(const QString& path);
    /// Back to the running pipeline.
    void showPipeline();
    /// What is shown: the pipeline's decoded output, or the .tlog up to the scrubbed record.
    const flight::LinkMonitor& monitor() const { return m_tlog ? m_replay : m_desk; }
    bool showingTlog() const { return m_tlog.has_value(); }
    QSize sizeHint() const override { return {560, 360}; }

private:
    void replayTlogUpTo(int record);
    void takeDecoded();
    double deskNowS() const;
    void refresh(double nowS);

    // desk pipeline
    std::unique_ptr<flight::MavlinkOutput> m_output;
    std::int64_t m_startNs = steadyNowNs();
    std::uint64_t m_configGeneration = 0;
    config::PipelineConfig m_config;
    mavlink::Parser m_parser;
    double m_lastLatencyMs = 0;
    std::string m_inputs;  ///< the last result's speed and range inputs, as text (on the desk they come from the clip)
    // .tlog
    std::optional<std::vector<mavlink::TlogRecord>> m_tlog;
    QString m_tlogPath;

    flight::LinkMonitor m_desk, m_replay;
    SectorPlot* m_plot;
    QLabel* m_text;
    QLabel* m_sourceLabel;
    QSlider* m_scrub;
    QPushButton* m_back;
};

}  // namespace parallax::ui
