#include "sources/open_source_dialog.hpp"

#include <QComboBox>
#include <QDialogButtonBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QPushButton>
#include <QSettings>
#include <QSpinBox>
#include <QTabWidget>
#include <QToolButton>
#include <QTreeWidget>
#include <QVBoxLayout>

#include "capture/source_uri.hpp"

namespace parallax::ui {

QStringList RecentSources::list() { return QSettings().value("sources/recent").toStringList(); }

void RecentSources::add(const QString& uri) {
    QStringList recent = list();
    recent.removeAll(uri);
    recent.prepend(uri);
    while (recent.size() > kMaxRecent) recent.removeLast();
    QSettings().setValue("sources/recent", recent);
}

OpenSourceDialog::OpenSourceDialog(const QString& current, QWidget* parent) : QDialog(parent) {
    setWindowTitle("Open source");
    auto* layout = new QVBoxLayout(this);
    m_pages = new QTabWidget(this);
    m_pages->addTab(clipPage(), "Clip");
    m_pages->addTab(pairPage(), "Image pair");
    m_pages->addTab(sequencePage(), "Image sequence");
    m_pages->addTab(videoPage(), "Video");
    m_pages->addTab(cameraPage(), "Camera (V4L2)");
    m_pages->addTab(gstreamerPage(), "GStreamer");
    m_pages->addTab(recentPage(), "Recent");
    layout->addWidget(m_pages);

    auto* common = new QFormLayout;
    m_calibration = pathField("calibration", false, this, "Calibration (*.yaml *.yml *.xml *.txt);;All files (*)");
    m_calibration->setPlaceholderText("optional: OpenCV/Kalibr YAML, KITTI/Karlsruhe/Middlebury calib.txt, or a EuRoC pair CAM0.yaml,CAM1.yaml "
                                      "(a clip's calibration.yaml is found by itself)");
    common->addRow("Calibration", m_calibration->parentWidget());
    m_selfMask = pathField("self_mask", false, this, "Self mask (*.yaml *.yml);;All files (*)");
    m_selfMask->setPlaceholderText("optional: YAML of polygons where the vehicle's own parts are in view (self_mask_left, self_mask_right)");
    common->addRow("Self mask", m_selfMask->parentWidget());
    m_uri = new QLineEdit(current, this);
    m_uri->setObjectName("uri");
    m_uri->setToolTip("The source URI that will be opened; the same text works with parallax-cli --source");
    common->addRow("Source URI", m_uri);
    layout->addLayout(common);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Open | QDialogButtonBox::Cancel, this);
    connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    layout->addWidget(buttons);

    connect(m_pages, &QTabWidget::currentChanged, this, [this] { compose(); });
    connect(m_calibration, &QLineEdit::textEdited, this, [this] { compose(); });
    connect(m_selfMask, &QLineEdit::textEdited, this, [this] { compose(); });
    refreshDevices();
    prefill(current);
    resize(720, 460);
}

void OpenSourceDialog::prefill(const QString& current) {
    // The page of the source in use with its fields filled, so a change (another calibration, a timestamps file) is
    // an edit of what is open, not a new form. Parsed as the engine parses it (options after the last '?', so a
    // glob's '?' stays in the path). Other kinds keep the URI line only.
    m_uri->setText(current);  // the device scan composed the clip page's URI over it
    const auto parsed = capture::parseSourceUri(current.toStdString());
    if (!parsed) return;
    const QString scheme = QString::fromStdString(parsed->scheme);
    QStringList paths;
    for (const auto& part : parsed->bodyParts()) paths << QString::fromStdString(part);
    auto option = [&](const char* key) { return QString::fromStdString(parsed->option(key)); };
    auto set = [this](const char* name, const QString& value) {
        if (QLineEdit* f = field(name)) f->setText(value);
    };
    // Not composed while filling (a tab switch or the frame rate would write another URI over the one in use).
    const QSignalBlocker blockPages(m_pages), blockFps(m_seqFps);
    if (scheme == "sample") {
        set("clip.dir", QString::fromStdString(parsed->body));
        m_pages->setCurrentIndex(0);
    } else if (scheme == "pair" && paths.size() == 2) {
        set("pair.left", paths[0]);
        set("pair.right", paths[1]);
        m_pages->setCurrentIndex(1);
    } else if (scheme == "seq" && paths.size() == 2) {
        set("seq.left", paths[0]);
        set("seq.right", paths[1]);
        set("seq.timestamps", option("timestamps"));
        if (!option("fps").isEmpty()) m_seqFps->setValue(option("fps").toInt());
        m_pages->setCurrentIndex(2);
    } else {
        return;
    }
    m_calibration->setText(option("calibration"));
    m_selfMask->setText(option("self_mask"));
}

QString OpenSourceDialog::uri() const { return m_uri->text().trimmed(); }

QLineEdit* OpenSourceDialog::field(const QString& name) const { return findChild<QLineEdit*>(name); }

QLineEdit* OpenSourceDialog::pathField(const QString& name, bool directory, QWidget* page, const QString& filter) {
    // A line edit with a browse button; the row widget holds both.
    auto* row = new QWidget(page);
    auto* h = new QHBoxLayout(row);
    h->setContentsMargins(0, 0, 0, 0);
    auto* edit = new QLineEdit(row);
    edit->setObjectName(name);
    auto* browse = new QToolButton(row);
    browse->setText("...");
    h->addWidget(edit, 1);
    h->addWidget(browse);
    connect(browse, &QToolButton::clicked, this, [this, edit, directory, filter] {
        const QString path = directory ? QFileDialog::getExistingDirectory(this, "Choose a folder", edit->text())
                                       : QFileDialog::getOpenFileName(this, "Choose a file", edit->text(), filter);
        if (path.isEmpty()) return;
        edit->setText(path);
        compose();
    });
    connect(edit, &QLineEdit::textEdited, this, [this] { compose(); });
    return edit;
}

QWidget* OpenSourceDialog::clipPage() {
    auto* page = new QWidget;
    auto* form = new QFormLayout(page);
    form->addRow(new QLabel("A clip folder (left/, right/, calibration.yaml, optional tracks): made by\n"
                            "'parallax-cli sample', recorded by the app (File > Record) or by 'parallax-cli run|fly --record'. Empty: the bundled sample."));
    QLineEdit* dir = pathField("clip.dir", true, page);
    form->addRow("Folder", dir->parentWidget());
    return page;
}

QWidget* OpenSourceDialog::pairPage() {
    auto* page = new QWidget;
    auto* form = new QFormLayout(page);
    const QString images = "Images (*.png *.pgm *.ppm *.tif *.tiff *.jpg *.bmp *.pfm)";
    form->addRow("Left image", pathField("pair.left", false, page, images)->parentWidget());
    form->addRow("Right image", pathField("pair.right", false, page, images)->parentWidget());
    return page;
}

QWidget* OpenSourceDialog::sequencePage() {
    auto* page = new QWidget;
    auto* form = new QFormLayout(page);
    form->addRow("Left folder", pathField("seq.left", true, page)->parentWidget());
    form->addRow("Right folder", pathField("seq.right", true, page)->parentWidget());
    QLineEdit* times = pathField("seq.timestamps", false, page, "Frame times (*.csv *.txt);;All files (*)");
    times->setPlaceholderText("optional: a frame,time_s CSV (else the frame rate below gives the times)");
    form->addRow("Timestamps", times->parentWidget());
    m_seqFps = new QSpinBox(page);
    m_seqFps->setRange(1, 240);
    m_seqFps->setValue(10);
    m_seqFps->setSuffix(" frames/s");
    connect(m_seqFps, qOverload<int>(&QSpinBox::valueChanged), this, [this] { compose(); });
    form->addRow("Frame rate", m_seqFps);
    return page;
}

QWidget* OpenSourceDialog::videoPage() {
    auto* page = new QWidget;
    auto* form = new QFormLayout(page);
    const QString videos = "Videos (*.mkv *.avi *.mp4 *.mov)";
    form->addRow("Video", pathField("video.file", false, page, videos)->parentWidget());
    m_videoLayout = new QComboBox(page);
    m_videoLayout->addItem("side by side (left | right)", "sbs");
    m_videoLayout->addItem("top and bottom (left over right)", "tb");
    m_videoLayout->addItem("two files: the second is the right view", "two");
    connect(m_videoLayout, qOverload<int>(&QComboBox::currentIndexChanged), this, [this] { compose(); });
    form->addRow("Layout", m_videoLayout);
    form->addRow("Right video", pathField("video.right", false, page, videos)->parentWidget());
    return page;
}

QWidget* OpenSourceDialog::cameraPage() {
    auto* page = new QWidget;
    auto* v = new QVBoxLayout(page);
    auto* top = new QHBoxLayout;
    m_deviceNote = new QLabel(page);
    auto* refresh = new QPushButton("Refresh", page);
    top->addWidget(m_deviceNote, 1);
    top->addWidget(refresh);
    v->addLayout(top);
    m_deviceTree = new QTreeWidget(page);
    m_deviceTree->setHeaderLabels({"Device / format", "Details"});
    m_deviceTree->header()->setStretchLastSection(true);
    v->addWidget(m_deviceTree, 1);
    auto* form = new QFormLayout;
    m_cameraLayout = new QComboBox(page);
    m_cameraLayout->addItem("side by side in one frame", "sbs");
    m_cameraLayout->addItem("interleaved Y16 (Tara-style: left low byte, right high byte)", "y16");
    m_cameraFormat = new QComboBox(page);
    m_cameraSize = new QComboBox(page);
    m_cameraFps = new QSpinBox(page);
    m_cameraFps->setRange(0, 240);
    m_cameraFps->setSpecialValueText("as the device is set");
    m_cameraFps->setSuffix(" frames/s");
    form->addRow("Layout", m_cameraLayout);
    form->addRow("Pixel format", m_cameraFormat);
    form->addRow("Frame size", m_cameraSize);
    form->addRow("Frame rate", m_cameraFps);
    v->addLayout(form);
    connect(refresh, &QPushButton::clicked, this, &OpenSourceDialog::refreshDevices);
    connect(m_deviceTree, &QTreeWidget::currentItemChanged, this, [this] { showFormats(); });
    for (QComboBox* c : {m_cameraLayout, m_cameraFormat, m_cameraSize})
        connect(c, qOverload<int>(&QComboBox::currentIndexChanged), this, [this] { compose(); });
    connect(m_cameraFps, qOverload<int>(&QSpinBox::valueChanged), this, [this] { compose(); });
    return page;
}

QWidget* OpenSourceDialog::gstreamerPage() {
    auto* page = new QWidget;
    auto* form = new QFormLayout(page);
    auto* pipeline = new QLineEdit(page);
    pipeline->setObjectName("gst.pipeline");
    pipeline->setPlaceholderText("e.g. udpsrc port=5600 ! application/x-rtp ! rtph264depay ! avdec_h264 ! videoconvert ! appsink");
    connect(pipeline, &QLineEdit::textEdited, this, [this] { compose(); });
    form->addRow("Pipeline (ends in appsink)", pipeline);
    m_gstLayout = new QComboBox(page);
    m_gstLayout->addItem("side by side", "sbs");
    m_gstLayout->addItem("top and bottom", "tb");
    connect(m_gstLayout, qOverload<int>(&QComboBox::currentIndexChanged), this, [this] { compose(); });
    form->addRow("Layout", m_gstLayout);
    return page;
}

QWidget* OpenSourceDialog::recentPage() {
    auto* page = new QWidget;
    auto* v = new QVBoxLayout(page);
    m_recent = new QListWidget(page);
    m_recent->addItems(RecentSources::list());
    v->addWidget(m_recent);
    connect(m_recent, &QListWidget::currentTextChanged, this, [this](const QString& t) { m_uri->setText(t); });
    connect(m_recent, &QListWidget::itemDoubleClicked, this, &QDialog::accept);
    return page;
}

void OpenSourceDialog::refreshDevices() {
    m_devices.clear();
    for (auto& d : capture::v4l2::listDevices())
        if (d.canCapture) m_devices.push_back(std::move(d));
    m_deviceTree->clear();
    m_deviceNote->setText(m_devices.empty() ? "No V4L2 capture devices found (/dev/video*). Plug a camera in and press Refresh."
                                            : QString("%1 capture device(s)").arg(m_devices.size()));
    for (std::size_t i = 0; i < m_devices.size(); ++i) {
        const auto& d = m_devices[i];
        auto* item = new QTreeWidgetItem(m_deviceTree, {QString::fromStdString(d.path),
                                                        QString::fromStdString(d.card + " (" + d.driver + ", " + d.busInfo + ")")});
        item->setData(0, Qt::UserRole, static_cast<int>(i));
        for (const auto& f : d.formats) {
            QStringList sizes;
            for (const auto& s : f.sizes) sizes << QString("%1x%2").arg(s.width).arg(s.height);
            auto* child = new QTreeWidgetItem(item, {QString::fromStdString(capture::v4l2::fourccText(f.fourcc)),
                                                     QString::fromStdString(f.description) +
                                                         (capture::v4l2::isSupportedFormat(f.fourcc) ? "" : " (not supported)") +
                                                         (sizes.isEmpty() ? "" : ": " + sizes.join(" "))});
            child->setData(0, Qt::UserRole, static_cast<int>(i));
        }
        item->setExpanded(true);
    }
    if (m_deviceTree->topLevelItemCount() > 0) m_deviceTree->setCurrentItem(m_deviceTree->topLevelItem(0));
    showFormats();
}

void OpenSourceDialog::showFormats() {
    const QSignalBlocker b1(m_cameraFormat), b2(m_cameraSize);
    m_cameraFormat->clear();
    m_cameraSize->clear();
    m_cameraFormat->addItem("any supported", "");
    m_cameraSize->addItem("as the device is set", "");
    const QTreeWidgetItem* item = m_deviceTree->currentItem();
    if (item) {
        const auto& d = m_devices[static_cast<std::size_t>(item->data(0, Qt::UserRole).toInt())];
        QStringList seenSizes;
        for (const auto& f : d.formats) {
            if (!capture::v4l2::isSupportedFormat(f.fourcc)) continue;
            const QString fourcc = QString::fromStdString(capture::v4l2::fourccText(f.fourcc)).trimmed();
            m_cameraFormat->addItem(fourcc + "  " + QString::fromStdString(f.description), fourcc);
            for (const auto& s : f.sizes) {
                const QString text = QString("%1x%2").arg(s.width).arg(s.height);
                if (!seenSizes.contains(text)) seenSizes << text;
            }
        }
        for (const QString& s : seenSizes) m_cameraSize->addItem(s, s);
    }
    compose();
}

void OpenSourceDialog::compose() {
    auto text = [this](const char* name) { return field(name) ? field(name)->text().trimmed() : QString(); };
    QString uri;
    QStringList options;
    switch (m_pages->currentIndex()) {
        case 0: uri = "sample:" + text("clip.dir"); break;
        case 1:
            if (text("pair.left").isEmpty() || text("pair.right").isEmpty()) return;
            uri = "pair:" + text("pair.left") + "," + text("pair.right");
            break;
        case 2:
            if (text("seq.left").isEmpty() || text("seq.right").isEmpty()) return;
            uri = "seq:" + text("seq.left") + "," + text("seq.right");
            if (!text("seq.timestamps").isEmpty()) options << "timestamps=" + text("seq.timestamps");
            else if (m_seqFps->value() != 10) options << QString("fps=%1").arg(m_seqFps->value());
            break;
        case 3: {
            if (text("video.file").isEmpty()) return;
            const QString layout = m_videoLayout->currentData().toString();
            if (layout == "two") {
                if (text("video.right").isEmpty()) return;
                uri = "video:" + text("video.file") + "," + text("video.right");
            } else {
                uri = "video:" + text("video.file");
                options << "layout=" + layout;
            }
            break;
        }
        case 4: {
            const QTreeWidgetItem* item = m_deviceTree->currentItem();
            if (!item) return;
            uri = "v4l2:" + QString::fromStdString(m_devices[static_cast<std::size_t>(item->data(0, Qt::UserRole).toInt())].path);
            options << "layout=" + m_cameraLayout->currentData().toString();
            if (const QString f = m_cameraFormat->currentData().toString(); !f.isEmpty()) options << "format=" + f;
            if (const QString s = m_cameraSize->currentData().toString(); !s.isEmpty()) {
                const QStringList wh = s.split('x');
                options << "width=" + wh.value(0) << "height=" + wh.value(1);
            }
            if (m_cameraFps->value() > 0) options << QString("fps=%1").arg(m_cameraFps->value());
            break;
        }
        case 5:
            if (text("gst.pipeline").isEmpty()) return;
            uri = "gst:" + text("gst.pipeline");
            options << "layout=" + m_gstLayout->currentData().toString();
            break;
        default: return;  // recent: the list item is the URI
    }
    if (!m_calibration->text().trimmed().isEmpty()) options << "calibration=" + m_calibration->text().trimmed();
    if (!m_selfMask->text().trimmed().isEmpty()) options << "self_mask=" + m_selfMask->text().trimmed();
    if (!options.isEmpty()) uri += "?" + options.join("&");
    m_uri->setText(uri);
}

}  // namespace parallax::ui
