#pragma once
/// OpenSourceDialog: composes a source URI the engine opens (the same URIs parallax-cli takes) from a
/// form per kind of source: recorded clip, image pair, image sequence, video (one file with a layout, or
/// two), a V4L2 camera picked from the devices present with the formats and sizes each offers, a
/// GStreamer pipeline, or a recent source. The URI stays visible and editable, so nothing is hidden.
#include <QDialog>
#include <QStringList>

#include "capture/v4l2/device.hpp"

class QComboBox;
class QLineEdit;
class QListWidget;
class QSpinBox;
class QTabWidget;
class QTreeWidget;
class QLabel;

namespace parallax::ui {

/// Recently opened sources, newest first, kept in the user's settings (at most kMaxRecent).
class RecentSources {
public:
    static constexpr int kMaxRecent = 10;
    static QStringList list();
    static void add(const QString& uri);
};

class OpenSourceDialog : public QDialog {
    Q_OBJECT
public:
    explicit OpenSourceDialog(const QString& current, QWidget* parent = nullptr);

    /// The URI as composed (or typed) in the dialog.
    QString uri() const;
    /// Re-reads the V4L2 devices present (also done when the dialog opens).
    void refreshDevices();
    /// The devices listed on the camera page.
    const std::vector<capture::v4l2::DeviceInfo>& devices() const { return m_devices; }

    // The form's fields, for tests and for callers that pre-fill them.
    QTabWidget* pages() const { return m_pages; }
    QLineEdit* field(const QString& name) const;

private:
    QWidget* clipPage();
    QWidget* pairPage();
    QWidget* sequencePage();
    QWidget* videoPage();
    QWidget* cameraPage();
    QWidget* gstreamerPage();
    QWidget* recentPage();
    QLineEdit* pathField(const QString& name, bool directory, QWidget* page, const QString& filter = {});
    void compose();
    void prefill(const QString& current);
    void showFormats();

    QTabWidget* m_pages = nullptr;
    QLineEdit* m_uri = nullptr;
    QLineEdit* m_calibration = nullptr;
    QLineEdit* m_selfMask = nullptr;
    QSpinBox* m_seqFps = nullptr;
    QComboBox* m_videoLayout = nullptr;
    QTreeWidget* m_deviceTree = nullptr;
    QLabel* m_deviceNote = nullptr;
    QComboBox* m_cameraLayout = nullptr;
    QComboBox* m_cameraFormat = nullptr;
    QComboBox* m_cameraSize = nullptr;
    QSpinBox* m_cameraFps = nullptr;
    QComboBox* m_gstLayout = nullptr;
    QListWidget* m_recent = nullptr;
    std::vector<capture::v4l2::DeviceInfo> m_devices;
};

}  // namespace parallax::ui
