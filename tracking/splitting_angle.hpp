#pragma once
// The splitting angle (Metzger et al., II.A and Fig. 6a inset): α is the angle at the origin
// between the lines to the left and right leading edges; y_h is the mean vertical distance both
// edges have travelled.
#include <opencv2/core/types.hpp>

namespace gd::tracking {

// Angle at `origin` between the rays to `left` and `right`, in degrees, 0..180.
double splitting_angle_deg(cv::Point2d origin, cv::Point2d left, cv::Point2d right);

// Bottom-centre origin: midway between the initial leading edges, at their mean height, so α
// starts at 180° (Fig. 6a). The paper's "centre of the initial position" is the other choice,
// the centroid of the initial droplet.
cv::Point2d bottom_centre_origin(cv::Point2d left0, cv::Point2d right0);

// Mean downward travel (image y grows downwards) of both edges since their first positions.
double mean_travel(cv::Point2d left0, cv::Point2d right0, cv::Point2d left, cv::Point2d right);

}  // namespace gd::tracking
