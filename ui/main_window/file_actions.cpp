// MainWindow's file actions beyond configs: recording the raw stream, exporting processed frames,
// snapshots of views, the point cloud, and re-importing a drone bundle. All the work is the engine's
// (ClipRecorder, exportFrameRange, deploy::readBundle); here are only dialogs and messages.
#include <QCheckBox>
#include <QDialog>
#include <QDialogButtonBox>
#include <QDockWidget>
#include <QFileDialog>
#include <QDir>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLineEdit>
#include <QMessageBox>
#include <QScrollArea>
#include <QSpinBox>
#include <QStatusBar>
#include <QToolButton>
#include <QtConcurrent/QtConcurrentRun>

#include <opencv2/core.hpp>

#include "config/registry.hpp"
#include "deploy/bundle.hpp"
#include "main_window/main_window.hpp"

#include "pipeline/result_io.hpp"
#include "views3d/scene_view.hpp"

namespace parallax::ui {

bool MainWindow::startRecording(const QString& dir) {
    pipeline::Runner* r = m_engine.runner();
    if (!r) {
        showError("record: open a source first");
        return false;
    }
    if (Status s = r->startRecording(dir.toStdString(), m_engine.sourceUri()); !s) {
        showError("record: " + QString::fromStdString(s.message()));
        return false;
    }
    m_recordingDir = dir;
    statusBar()->showMessage("recording the raw stream into " + dir, 5000);
    return true;
}

bool MainWindow::stopRecording() {
    pipeline::Runner* r = m_engine.runner();
    if (!r || !r->recording()) return true;
    const Status s = r->stopRecording();
    if (!s) {
        showError("record: " + QString::fromStdString(s.message()));
        return false;
    }
    statusBar()->showMessage("recording finished: open it with File > Open source > Clip, folder " + m_recordingDir, 8000);
    m_recLabel->clear();
    return true;
}

void MainWindow::chooseRecording(bool start) {
    if (!start) {
        stopRecording();
        return;
    }
    const QString dir = QFileDialog::getSaveFileName(this, "Record the raw stream into a new clip folder", "recording");
    if (dir.isEmpty() || !startRecording(dir)) {
        const QSignalBlocker block(m_recordAction);
        m_recordAction->setChecked(false);
    }
}

bool MainWindow::startFrameExport(const QString& dir, qint64 first, qint64 last, bool saveImages) {
    if (m_export.isRunning()) {
        showError("export: one export is already running");
        return false;
    }
    pipeline::FrameRangeExport request{m_engine.sourceUri(), m_engine.config(), first, last, dir.toStdString(), saveImages};
    statusBar()->showMessage(QString("exporting frames %1..%2 into %3 ...").arg(first).arg(last).arg(dir));
    // A separate pipeline on its own copy of the source: the live view keeps running meanwhile.
    m_export = QtConcurrent::run([this, request] {
        const Status s = pipeline::exportFrameRange(request, [this](std::int64_t done, std::int64_t total) {
            QMetaObject::invokeMethod(this, [this, done, total] { statusBar()->showMessage(QString("exporting: %1 / %2 frames").arg(done).arg(total)); });
            return !m_closing.load();
        });
        const QString message = s ? QString("exported frames %1..%2 into %3 (obstacles.jsonl and NNNNNN_<stage> images)")
                                        .arg(request.first).arg(request.last).arg(QString::fromStdString(request.dir))
                                  : "export: " + QString::fromStdString(s.message());
        QMetaObject::invokeMethod(this, [this, message, ok = s.isOk()] {
            if (ok) statusBar()->showMessage(message, 10000);
            else showError(message);
            Q_EMIT frameExportFinished(ok, message);
        });
    });
    return true;
}

void MainWindow::chooseFrameExport() {
    const pipeline::Runner* r = m_engine.runner();
    if (!r || !r->sourceInfo().seekable || r->sourceInfo().frameCount <= 0) {
        showError("export: the source is live; record it first, then export frames of the recording");
        return;
    }
    QDialog dialog(this);
    dialog.setWindowTitle("Export processed frames");
    auto* form = new QFormLayout(&dialog);
    auto* first = new QSpinBox(&dialog);
    auto* last = new QSpinBox(&dialog);
    const int lastFrame = static_cast<int>(r->sourceInfo().frameCount - 1);
    for (QSpinBox* s : {first, last}) s->setRange(0, lastFrame);
    first->setValue(m_current ? static_cast<int>(m_current->index) : 0);
    last->setValue(lastFrame);
    auto* dir = new QLineEdit(QDir::current().absoluteFilePath("export"), &dialog);
    dir->setObjectName("export.dir");
    auto* browse = new QToolButton(&dialog);
    browse->setText("...");
    browse->setToolTip("Choose the folder the frames are written into");
    connect(browse, &QToolButton::clicked, &dialog, [&dialog, dir] {
        const QString chosen = QFileDialog::getExistingDirectory(&dialog, "Export processed frames into", dir->text());
        if (!chosen.isEmpty()) dir->setText(chosen);
    });
    auto* dirRow = new QHBoxLayout;
    dirRow->addWidget(dir, 1);
    dirRow->addWidget(browse);
    auto* images = new QCheckBox("also every intermediate stage image", &dialog);
    images->setChecked(true);
    form->addRow("First frame", first);
    form->addRow("Last frame", last);
    form->addRow("Into folder", dirRow);
    form->addRow(images);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Save | QDialogButtonBox::Cancel, &dialog);
    form->addRow(buttons);
    connect(buttons, &QDialogButtonBox::accepted, &dialog, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
    if (dialog.exec() == QDialog::Accepted) startFrameExport(dir->text(), first->value(), last->value(), images->isChecked());
}

bool MainWindow::saveSnapshot(const QString& viewName, const QString& path) {
    for (QDockWidget* d : findChildren<QDockWidget*>()) {
        if (d->objectName() != viewName) continue;
        // The 3D area is OpenGL: read VTK's own buffer (a widget grab shows it black).
        QWidget* content = d->widget();
        if (auto* scroll = qobject_cast<QScrollArea*>(content)) content = scroll->widget();  // the whole form, not the part in view
        QImage image = content == m_scene ? m_scene->snapshot() : content->grab().toImage();
        if (image.isNull() || !image.save(path)) {
            showError("snapshot: cannot write " + path);
            return false;
        }
        statusBar()->showMessage("snapshot saved to " + path, 5000);
        return true;
    }
    showError("snapshot: no view named " + viewName);
    return false;
}

bool MainWindow::saveCloud(const QString& path) {
    if (Status s = m_scene->saveCloud(path); !s) {
        showError("point cloud: " + QString::fromStdString(s.message()));
        return false;
    }
    statusBar()->showMessage(QString("%1 points saved to %2").arg(m_scene->cloudPointCount()).arg(path), 5000);
    return true;
}

Result<QStringList> MainWindow::compareWithBundle(const QString& dir) const {
    auto bundle = deploy::readBundle(dir.toStdString());
    if (!bundle) return bundle.status();
    QStringList out;
    const auto& registry = config::Registry::instance();
    for (const std::string& key : registry.differences(m_engine.config(), bundle->config)) {
        const auto* e = registry.find(key);
        out << QString::fromStdString(key + ": " + param::toText(e->get(m_engine.config())) + " here, " + param::toText(e->get(bundle->config)) +
                                      " in the bundle");
    }
    if (const pipeline::Runner* r = m_engine.runner()) {
        const auto& here = r->calibration();
        const auto& there = bundle->calibration;
        if (here.imageSize != there.imageSize || std::abs(here.baselineM() - there.baselineM()) > 1e-9 || cv::norm(here.K1, there.K1) > 1e-9)
            out << QString("calibration: the bundle's (%1x%2, baseline %3 m) differs from this source's (%4x%5, baseline %6 m)")
                       .arg(there.imageSize.width).arg(there.imageSize.height).arg(there.baselineM(), 0, 'f', 4)
                       .arg(here.imageSize.width).arg(here.imageSize.height).arg(here.baselineM(), 0, 'f', 4);
        if (here.selfMask != there.selfMask)
            out << QString("self mask: the bundle's (left %1, right %2 polygon(s)) differs from this source's (left %3, right %4)")
                       .arg(there.selfMask.left.size()).arg(there.selfMask.right.size()).arg(here.selfMask.left.size()).arg(here.selfMask.right.size());
    }
    return out;
}

bool MainWindow::applyBundle(const QString& dir) {
    auto bundle = deploy::readBundle(dir.toStdString());
    if (!bundle) {
        showError("import: " + QString::fromStdString(bundle.error()));
        return false;
    }
    return applyChange(bundle->config, "import bundle " + QFileInfo(dir).fileName());
}

void MainWindow::chooseBundleImport() {
    const QString dir = QFileDialog::getExistingDirectory(this, "Import a drone bundle (its folder)");
    if (dir.isEmpty()) return;
    auto diff = compareWithBundle(dir);
    if (!diff) {
        showError("import: " + QString::fromStdString(diff.error()));
        return;
    }
    if (diff->isEmpty()) {
        QMessageBox::information(this, "Import drone bundle", "The bundle holds exactly the configuration in force.");
        return;
    }
    if (QMessageBox::question(this, "Import drone bundle", "What differs:\n" + diff->join("\n") + "\n\nApply the bundle's configuration?") ==
        QMessageBox::Yes)
        applyBundle(dir);
}

}  // namespace parallax::ui
