#pragma once
/// PerformanceView: per-stage milliseconds of the last frames as a stacked live chart, with the end-to-end
/// frames/s, latency, dropped results and the active matcher mode.
#include <QWidget>
#include <deque>
#include <string>
#include <vector>

#include "pipeline/frame_result.hpp"

namespace parallax::ui {

class PerformanceView : public QWidget {
    Q_OBJECT
public:
    explicit PerformanceView(QWidget* parent = nullptr);
    void add(const pipeline::FrameResult& r, double shownFps, std::uint64_t droppedResults);
    QSize sizeHint() const override { return {480, 200}; }

protected:
    void paintEvent(QPaintEvent*) override;

private:
    static constexpr std::size_t kHistory = 240;
    std::vector<pipeline::Stage> m_stages;               ///< in pipeline order, as first seen
    std::deque<std::vector<double>> m_history;           ///< per frame, ms per stage (m_stages order)
    QString m_summary;
};

}  // namespace parallax::ui
