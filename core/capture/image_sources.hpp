#pragma once
/// Sources backed by image files: one pair, or two naturally sorted sequences.
#include <istream>
#include <memory>
#include <string>
#include <vector>

#include "capture/stereo_source.hpp"

namespace parallax::capture {

/// Lists the images of a folder, or the matches of a glob pattern, in natural order.
Result<std::vector<std::string>> listImages(const std::string& folderOrGlob);

/// Reads an image as stored (8/16-bit, grey or colour); the error names the file.
Result<cv::Mat> readImage(const std::string& path);

class ImageSequenceSource : public StereoSource {
public:
    /// Both lists must be non-empty and equally long.
    static Result<std::unique_ptr<ImageSequenceSource>> create(std::vector<std::string> left, std::vector<std::string> right,
                                                               SourceInfo info);
    Result<std::optional<StereoFrame>> read() override;
    Status seek(std::int64_t index) override;
    const SourceInfo& info() const override { return m_info; }
    /// Frame times instead of index / fps, from a CSV `frame,time_s` (a recorded clip's frames.csv, one row per
    /// pair) or EuRoC's `#timestamp [ns],filename` camN/data.csv (a row per left image, by its file name); errors
    /// name the file and line.
    Status loadTimestamps(const std::string& csvPath);

private:
    ImageSequenceSource() = default;
    /// The EuRoC form, after its header line.
    Status loadEurocTimestamps(const std::string& csvPath, std::istream& rows);
    /// Takes the frames' times, and their mean rate as the source's frame rate.
    void useTimes(std::vector<double> times);
    std::vector<std::string> m_left, m_right;
    std::vector<double> m_times;  ///< empty: index / fps
    SourceInfo m_info;
    std::int64_t m_next = 0;
};

}  // namespace parallax::capture
