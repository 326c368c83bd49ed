#pragma once
/// The sphere obstacle path: disparity -> 3D points and depth -> look-ahead threshold -> connected
/// components -> spheres in metres, with ids kept across frames.
#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "obstacle/obstacle_params.hpp"

namespace parallax::obstacle {

/// 3D points (CV_32FC3, left rectified camera frame: x right, y down, z forward, m) from Q exactly as
/// cv::reprojectImageTo3D computes them, and depth = Euclidean distance from the camera centre
/// (CV_32FC1); both +inf where the disparity is invalid or not positive.
void reproject(const cv::Mat& disparity, const cv::Mat& valid, const cv::Mat& Q, cv::Mat& points, cv::Mat& depth);

struct Obstacle {
    int id = 0;
    cv::Point2d center2d;   ///< px, mean of the member pixels
    double radius2d = 0;    ///< px, to the farthest member
    cv::Vec3d centerM;      ///< m, camera frame: on the ray through the visible surface, a narrower half-extent behind it
    double radiusM = 0;     ///< m, farthest member's distance from the centre
    double nearestM = 0;    ///< m, nearest member
    double ttcS = 0;        ///< nearest / speed; +inf when not moving
    int pixels = 0;
    cv::Rect bbox;
};

/// Binary mask of valid pixels nearer than lookaheadM.
cv::Mat thresholdDepth(const cv::Mat& depth, double lookaheadM);

/// Labels the mask (8-connectivity; labels CV_32S, 0 = background) and models each component of at
/// least minAreaPx pixels as a sphere. Ids are the component labels; ObstacleTracker renumbers them.
/// silhouetteMarginPx: how far window-based matching spreads an object's disparity beyond its outline
/// (the matcher's window radius); the sphere's extent is measured that far inside the component and the
/// margin (converted with focalPx at the object's depth) added back to the radius and to the half-extent that
/// places the centre behind the near surface, less the spread measured against the grey image's edges
/// (outlineSpreadPx) when `guide` is given.
std::vector<Obstacle> detectObstacles(const cv::Mat& mask, const cv::Mat& points, const cv::Mat& depth, const DetectParams& params,
                                      double speedMps, cv::Mat& labels, int silhouetteMarginPx = 0, double focalPx = 0,
                                      const cv::Mat& guide = cv::Mat());

/// How far (px) a component's outline lies outside the image edges of the object: per row and column of the
/// component, the distance from its outermost member inwards to the strongest grey-level step within
/// searchPx, median over all of them. The spread a window matcher adds at a low-texture outline.
double outlineSpreadPx(const std::vector<cv::Point>& members, const cv::Rect& bbox, const cv::Mat& guide, int searchPx);

/// Keeps ids stable: each obstacle takes the id of the nearest one of the previous frame (predicted
/// forward by the camera's motion) within the gate, nearest pairs first; the others get new ids.
class ObstacleTracker {
public:
    void assign(std::vector<Obstacle>& obstacles, double gateM, double forwardMotionM);
    void reset() {
        m_previous.clear();
        m_nextId = 1;
    }

private:
    std::vector<Obstacle> m_previous;
    int m_nextId = 1;
};

}  // namespace parallax::obstacle
