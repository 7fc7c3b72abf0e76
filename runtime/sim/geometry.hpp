// geometry.hpp - exact plane geometry of beams, finger bars and cylinders seen from above.
#ifndef REACTC_SIM_GEOMETRY_HPP
#define REACTC_SIM_GEOMETRY_HPP

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>

namespace reactc_sim {

// A cylinder's footprint on the belt plane.
struct Disk {
    Eigen::Vector2d center;
    double radius;
};

// A straight piece of a finger or of a sensor's line of sight, projected on the belt plane.
struct Segment {
    Eigen::Vector2d from;
    Eigen::Vector2d to;
};

// An IR beam: a line through `origin` along the unit vector `direction`.
struct Beam {
    Eigen::Vector2d origin;
    Eigen::Vector2d direction;
};

// Distance from p to the nearest point of segment s.
inline double distance_to_segment(const Eigen::Vector2d& p, const Segment& s)
{
    const Eigen::Vector2d along = s.to - s.from;
    const double length2 = along.squaredNorm();
    double u = length2 > 0.0 ? (p - s.from).dot(along) / length2 : 0.0;
    u = std::clamp(u, 0.0, 1.0);
    const Eigen::Vector2d nearest = s.from + u * along;
    return (p - nearest).norm();
}

// True when the segment has a point strictly inside the disk.
inline bool segment_cuts_disk(const Segment& s, const Disk& d)
{
    return distance_to_segment(d.center, s) < d.radius;
}

// True when the beam's line passes strictly inside the disk.
inline bool beam_cuts_disk(const Beam& b, const Disk& d)
{
    const Eigen::Vector2d r = d.center - b.origin;
    const double across = r.x() * b.direction.y() - r.y() * b.direction.x();
    return std::abs(across) < d.radius;
}

// How far from `origin` along the unit vector `direction` the ray first meets the disk:
// 0 when origin lies inside it, +inf when the ray passes it by (or it lies behind).
inline double ray_to_disk(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction,
                          const Disk& d)
{
    const Eigen::Vector2d r = d.center - origin;
    const double r2 = d.radius * d.radius;
    if (r.squaredNorm() < r2)
        return 0.0;
    const double along = r.x() * direction.x() + r.y() * direction.y();
    const double across = r.x() * direction.y() - r.y() * direction.x();
    if (along <= 0.0 || std::abs(across) >= d.radius)
        return std::numeric_limits<double>::infinity();
    return along - std::sqrt(r2 - across * across);
}

}  // namespace reactc_sim

#endif
