#pragma once
/// QImages of the pipeline's stages for the image views (drawing only; the data come from the FrameResult).
#include <QFont>
#include <QImage>
#include <QPolygonF>
#include <vector>

#include "config/pipeline_config.hpp"
#include "pipeline/frame_result.hpp"
#include "views2d/image_view.hpp"

namespace parallax::ui {

QColor idColour(int id);
/// Connected components of the obstacle mask, one colour per obstacle id, over a dimmed left view.
QImage labelImage(const pipeline::FrameResult& r);
/// Sphere circles over an image of the left view's geometry.
QImage withObstacles(QImage image, const pipeline::FrameResult& r);
/// Each sphere's id and nearest distance, above its circle (drawn by the image view at the screen's scale).
std::vector<ImageAnnotations::Label> obstacleLabels(const pipeline::FrameResult& r);
/// The band along the bottom of the left view: each grid the ground path reports blocked, coloured by its distance
/// (red near, yellow at z_f) with the distance in metres; unknown grids hatched. Shows what lies beyond the look-ahead.
std::vector<ImageAnnotations::BandCell> gridBand(const pipeline::FrameResult& r, double farthestM);
/// Class map over the grey left view: road green, obstacle red, obstacle above the flight level violet (left out of
/// the sectors by regions.flight_band, its horizon dashed), free as is.
QImage classImage(const pipeline::FrameResult& r);
/// V-disparity (log counts) with the fitted road line, or a note that none was found; flattestSlope is the bound the
/// fit used (ground::flattestGroundSlope: T_s, or B / the highest camera).
QImage vDisparityImage(const pipeline::FrameResult& r, double flattestSlope);
/// U-disparity (log counts per image column and disparity, near at the bottom) with the look-ahead
/// distance's disparity as a line: obstacles are the bright horizontal segments below it.
QImage uDisparityImage(const pipeline::FrameResult& r);
/// Colour legend of the disparity view: the same colormap over the matcher's range, ticks in px and the
/// depth in m each stands for (depth = focal * baseline / disparity), the labels in `font`; null below 80 px.
QImage disparityLegend(const pipeline::FrameResult& r, int width, const QFont& font);
/// Horizontal lines every `spacing` rows: after rectification a point lies on the same row in both views.
QImage withEpipolarLines(QImage image, int spacing);
/// The vehicle's own parts (a rectified self mask, non-zero = the vehicle) hatched in blue; the image as it was when the
/// mask is empty.
QImage withSelfMask(QImage image, const cv::Mat& mask);
/// A self mask being drawn (image px): closed polygons filled orange and outlined, the open one as a line through its
/// points, each point a dot.
QImage withDrawnPolygons(QImage image, const std::vector<QPolygonF>& closed, const QPolygonF& open);
/// Range-sensor cones (as circles of their half-angle) over the left view, for the sensors that gave a reading.
QImage withSensorCones(QImage image, const pipeline::FrameResult& r, const config::PipelineConfig& cfg);
/// Each cone's sensor, reading and status, under it.
std::vector<ImageAnnotations::Label> sensorConeLabels(const pipeline::FrameResult& r, const config::PipelineConfig& cfg);

}  // namespace parallax::ui
