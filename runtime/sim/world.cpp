// world.cpp - ground-truth physics of the conveyor world, one period at a time.
#include "world.hpp"

#include "../world/guards.hpp"
#include "../world/rng.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace reactc_sim {

using reactc_world::Rng;

namespace {

const double kPi = 3.14159265358979323846;
const std::uint64_t kStreamSalt = 0x53545245414D4A49ull;  // "STREAMJI": the jitter's draws

// Follow `target` as fast as the limits allow, braking in time so as not to overshoot.
// A target the axis can reach this period is reached exactly: steady tracking has no lag.
void follow(Axis& axis, double target, double dt, double vmax, double amax)
{
    const double error = target - axis.position;
    if (error == 0.0 && axis.velocity == 0.0)
        return;
    const double wanted = error / dt;
    const double braking = std::max(std::sqrt(2.0 * amax * std::abs(error)), amax * dt);
    const double limit = std::min(vmax, braking);
    double v = std::clamp(wanted, -limit, limit);
    v = std::clamp(v, axis.velocity - amax * dt, axis.velocity + amax * dt);
    axis.position = v == wanted ? target : axis.position + v * dt;
    axis.velocity = v;
}

Eigen::Vector2d plane(const Eigen::Vector3d& p)
{
    return Eigen::Vector2d(p.x(), p.y());
}

}  // namespace

World::World(const Scenario& s, double period)
    : scenario_(s), period_(period), belt_(0), time_(0), opening_(0), previous_opening_(0),
      impact_(false), impact_cycle_(-1), impact_time_(0), line_(line_in_use(s)), drops_(0),
      impacts_(0)
{
    initial_.conveyor = 0;
    const double init[kRobotAxes] = {s.init_x, s.init_y, s.init_z, s.init_a, s.init_b, s.init_c};
    for (int i = 0; i < kRobotAxes; i++) {
        initial_.robot[i] = init[i];
        axes_[i] = Axis{init[i], 0.0};
    }
    initial_.gripper = s.gripper_init;
    last_ = initial_;
    opening_ = previous_opening_ = std::clamp(s.gripper_init, 0.0, s.max_opening);

    calib_ = Eigen::Translation3d(s.calib_dx, s.calib_dy, s.calib_dz) *
             Eigen::AngleAxisd(s.calib_yaw, Eigen::Vector3d::UnitZ());
    rotation_.setIdentity();
    rotation_abc_[0] = rotation_abc_[1] = rotation_abc_[2] = 0;
    pose_.setIdentity();
    pose_known_ = fingers_known_ = inverse_known_ = false;
    update_pose();

    g1_ = Beam{Eigen::Vector2d(s.x_g1, 0), Eigen::Vector2d(0, 1)};
    g2_ = Beam{Eigen::Vector2d(s.x_g1 + s.l, 0),
               Eigen::Vector2d(std::cos(s.theta), std::sin(s.theta))};

    // A stream is stream.count copies of cylinder.*, the first at cylinder.x0, each next one
    // stream.spacing (plus its jitter) behind; its own random source keeps the noise as it was.
    const bool stream = s.stream_count >= 1;
    const int n = static_cast<int>(stream ? s.stream_count : s.cylinder_count);
    Rng jitter(reactc_world::seed_bits(s.seed) ^ kStreamSalt);
    double x0 = s.cylinders[0].x0;
    cylinders_.resize(static_cast<std::size_t>(n));
    for (int k = 0; k < n; k++) {
        const CylinderSpec& spec = s.cylinders[stream ? 0 : k];
        if (stream && k > 0)
            x0 -= s.stream_spacing + (s.stream_jitter > 0 ? s.stream_jitter * jitter.uniform() : 0);
        Cylinder& c = cylinders_[static_cast<std::size_t>(k)];
        c.radius = spec.diameter / 2;
        c.height = spec.height;
        c.x0 = stream ? x0 : spec.x0;
        c.y = spec.y;
        c.base = Eigen::Vector3d(c.x0, c.y, 0);
        c.held = false;
        c.base_in_gripper.setZero();
        c.held_at_z = 0;
        c.lifted = false;
        c.axis_in_gripper = Eigen::Vector3d::UnitZ();
        c.on_belt = true;
        c.placed = false;
        c.hit = false;
    }
    max_radius_ = 0;
    min_y_ = max_y_ = cylinders_[0].y;
    for (const Cylinder& c : cylinders_) {
        max_radius_ = std::max(max_radius_, c.radius);
        min_y_ = std::min(min_y_, c.y);
        max_y_ = std::max(max_y_, c.y);
    }
    belt_order_.resize(cylinders_.size());
    for (std::size_t k = 0; k < belt_order_.size(); k++)
        belt_order_[k] = static_cast<int>(k);
    std::stable_sort(belt_order_.begin(), belt_order_.end(),
                     [this](int a, int b) { return cylinders_[a].x0 > cylinders_[b].x0; });
    belt_x0_.resize(belt_order_.size());
    for (std::size_t k = 0; k < belt_order_.size(); k++)
        belt_x0_[k] = cylinders_[static_cast<std::size_t>(belt_order_[k])].x0;
    place_barrier_windows();
    find_active();
    sense();
}

void World::advance(const Command& c, long cycle, double t)
{
    move_belt(c.conveyor, t);
    move_robot(c);
    previous_opening_ = opening_;
    opening_ = std::clamp(c.gripper, 0.0, scenario_.max_opening);
    update_pose();
    fingers_known_ = inverse_known_ = false;  // the pose or the opening may have moved
    find_active();
    for (int k : active_)
        update_cylinder(cylinders_[static_cast<std::size_t>(k)], cycle, t);
    update_belt_order();
    last_ = c;
    time_ = t + period_;
    sense();
}

long World::settle(double seconds)
{
    const long most = static_cast<long>(std::ceil(seconds / period_));
    long n = 0;
    for (; n < most; n++) {
        bool at_rest = true;
        for (int i = 0; i < kRobotAxes; i++)
            at_rest = at_rest && axes_[i].position == last_.robot[i] && axes_[i].velocity == 0.0;
        if (at_rest)
            break;
        const Command same = last_;
        advance(same, -1, time_);
    }
    return n;
}

bool World::grasped() const
{
    for (int k : held_)
        if (cylinders_[static_cast<std::size_t>(k)].held &&
            cylinders_[static_cast<std::size_t>(k)].lifted)
            return true;
    return false;
}

Cylinder World::cylinder(int k) const
{
    Cylinder c = cylinders_[static_cast<std::size_t>(k)];
    if (c.on_belt)
        c.base = Eigen::Vector3d(c.x0 + belt_, c.y, 0);
    return c;
}

// Where a belt cylinder's center can be for G1 or G2 to see it (at any y a belt cylinder
// has had): fixed by the beams and by max_radius_, min_y_ and max_y_, so computed again
// only when one of those grows.
void World::place_barrier_windows()
{
    const double dx = g2_.direction.x(), dy = g2_.direction.y();  // dy = sin(theta) > 0
    const double a = g2_.origin.x() + min_y_ * dx / dy, b = g2_.origin.x() + max_y_ * dx / dy;
    barrier_windows_[0][0] = scenario_.x_g1 - max_radius_;
    barrier_windows_[0][1] = scenario_.x_g1 + max_radius_;
    barrier_windows_[1][0] = std::min(a, b) - max_radius_ / dy;
    barrier_windows_[1][1] = std::max(a, b) + max_radius_ / dy;
    barrier_windows_finite_ = true;
    for (const auto& w : barrier_windows_)
        barrier_windows_finite_ = barrier_windows_finite_ && std::isfinite(w[0]) && std::isfinite(w[1]);
}

// The cylinders that can matter this period: on the belt within reach of G1, of G2 or of
// the gripper, and the held ones; every other one is provably out of every test of
// update_cylinder and sense. By index, as the loops always ran.
void World::find_active()
{
    active_.clear();
    const Eigen::Vector3d tip = pose_.translation();
    const double reach = max_radius_ + opening_ / 2 +
                         std::max(scenario_.finger_length, scenario_.sensor_range) + 1e-3;
    const double gripper[2] = {tip.x() - reach, tip.x() + reach};
    if (!(barrier_windows_finite_ && std::isfinite(belt_) && std::isfinite(gripper[0]) &&
          std::isfinite(gripper[1]))) {  // an infinite or NaN belt, pose or beam: test them all, as ever
        for (std::size_t k = 0; k < cylinders_.size(); k++)
            if (!cylinders_[k].placed)
                active_.push_back(static_cast<int>(k));
        return;
    }
    for (const auto& w : barrier_windows_)
        add_window(w[0], w[1]);
    add_window(gripper[0], gripper[1]);
    active_.insert(active_.end(), held_.begin(), held_.end());
    if (active_.size() > 1) {
        std::sort(active_.begin(), active_.end());
        active_.erase(std::unique(active_.begin(), active_.end()), active_.end());
    }
}

// The belt cylinders whose center x lies in [lo, hi] (widened by a micrometre), found by
// bisection over their x0, largest first.
void World::add_window(double lo, double hi)
{
    const double margin = 1e-6;
    const double top = hi - belt_ + margin, bottom = lo - belt_ - margin;
    auto it = std::lower_bound(belt_x0_.begin(), belt_x0_.end(), top,
                               [](double x0, double v) { return x0 > v; });
    for (; it != belt_x0_.end() && *it >= bottom; ++it)
        active_.push_back(belt_order_[static_cast<std::size_t>(it - belt_x0_.begin())]);
}

// After update_cylinder: a cylinder the jaws closed on leaves the belt, one released off
// the place drops back onto it (in x0 order), one placed leaves the world.
void World::update_belt_order()
{
    held_.clear();
    for (int k : active_) {
        Cylinder& c = cylinders_[static_cast<std::size_t>(k)];
        if (c.held)
            held_.push_back(k);
        if (c.held && c.on_belt) {
            const auto at = std::find(belt_order_.begin(), belt_order_.end(), k);
            belt_x0_.erase(belt_x0_.begin() + (at - belt_order_.begin()));
            belt_order_.erase(at);
            c.on_belt = false;
        } else if (!c.held && !c.on_belt && !c.placed) {
            const auto at = std::lower_bound(
                belt_order_.begin(), belt_order_.end(), k, [this](int i, int j) {
                    const double xi = cylinders_[i].x0, xj = cylinders_[j].x0;
                    return xi > xj || (xi == xj && i < j);
                });
            belt_x0_.insert(belt_x0_.begin() + (at - belt_order_.begin()), c.x0);
            belt_order_.insert(at, k);
            c.on_belt = true;
            max_radius_ = std::max(max_radius_, c.radius);
            min_y_ = std::min(min_y_, c.y);
            max_y_ = std::max(max_y_, c.y);
            place_barrier_windows();
        }
    }
}

// The belt moves by the commanded increment, less slip, modulated by the ripple.
void World::move_belt(double conveyor, double t)
{
    const double increment = conveyor - last_.conveyor;
    if (increment == 0.0)
        return;
    double factor = 1.0 - scenario_.slip;
    if (scenario_.ripple != 0.0)
        factor *= 1.0 + scenario_.ripple * std::sin(2.0 * kPi * scenario_.ripple_freq * t);
    belt_ += increment * factor;
}

void World::move_robot(const Command& c)
{
    for (int i = 0; i < kRobotAxes; i++)
        follow(axes_[i], c.robot[i], period_, scenario_.vmax, scenario_.amax);
}

// True pose = calibration error * commanded pose (Z-Y-X Euler angles a b c).
// Each part is recomputed only when what it is computed from has changed (bit for bit, so
// that a signed zero or a NaN recomputes too): an axis at rest costs nothing.
void World::update_pose()
{
    const double a = axes_[3].position, b = axes_[4].position, c = axes_[5].position;
    if (a != rotation_abc_[0] || b != rotation_abc_[1] || c != rotation_abc_[2] || !pose_known_) {
        rotation_ = (Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(b, Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(c, Eigen::Vector3d::UnitX()))
                        .toRotationMatrix();
        rotation_abc_[0] = a;
        rotation_abc_[1] = b;
        rotation_abc_[2] = c;
        pose_.linear() = calib_.linear() * rotation_;
    }
    const double believed[3] = {axes_[0].position, axes_[1].position, axes_[2].position};
    if (!pose_known_ || std::memcmp(believed, believed_, sizeof believed) != 0) {
        pose_.translation() = calib_ * Eigen::Vector3d(believed[0], believed[1], believed[2]);
        std::memcpy(believed_, believed, sizeof believed);
    }
    pose_known_ = true;
}

const Fingers& World::current_fingers()
{
    if (!fingers_known_) {
        fingers_ = fingers();
        fingers_known_ = true;
    }
    return fingers_;
}

const Eigen::Isometry3d& World::pose_inverse()
{
    if (!inverse_known_) {
        inverse_ = pose_.inverse();
        inverse_known_ = true;
    }
    return inverse_;
}

// Fingers are bars parallel to the gripper's Y axis at x = -+opening/2 (rear, front);
// robot.y is the tips' y, the bars reach back by finger_length, the sensors look ahead.
Fingers World::fingers() const
{
    const double half = opening_ / 2, back = -scenario_.finger_length;
    const double ahead = scenario_.sensor_range;
    const Eigen::Vector3d rear_tip = pose_ * Eigen::Vector3d(-half, 0, 0);
    const Eigen::Vector3d front_tip = pose_ * Eigen::Vector3d(half, 0, 0);
    const Eigen::Vector3d rear_root = pose_ * Eigen::Vector3d(-half, back, 0);
    const Eigen::Vector3d front_root = pose_ * Eigen::Vector3d(half, back, 0);
    const Eigen::Vector3d rear_end = pose_ * Eigen::Vector3d(-half, ahead, 0);
    const Eigen::Vector3d front_end = pose_ * Eigen::Vector3d(half, ahead, 0);
    Fingers f;
    f.tip_z = std::min(rear_tip.z(), front_tip.z());
    f.rear_bar = Segment{plane(rear_tip), plane(rear_root)};
    f.front_bar = Segment{plane(front_tip), plane(front_root)};
    f.rear_sight = Segment{plane(rear_tip), plane(rear_end)};
    f.front_sight = Segment{plane(front_tip), plane(front_end)};
    return f;
}

// Cheap rejection: no part of the gripper can reach the cylinder's footprint.
bool World::near_gripper(const Cylinder& cyl) const
{
    const double reach = cyl.radius + opening_ / 2 +
                         std::max(scenario_.finger_length, scenario_.sensor_range) + 1e-3;
    const Eigen::Vector2d gap = plane(cyl.base) - plane(pose_.translation());
    return gap.squaredNorm() < reach * reach;
}

// Jaws commanded to at most diameter + tolerance, the center between the fingers
// (as they stood before closing) and within their length, the tips below the top.
bool World::embraces(const Cylinder& cyl, const Fingers& f)
{
    if (opening_ > 2 * cyl.radius + scenario_.grasp_tolerance)
        return false;
    if (!(f.tip_z < cyl.base.z() + cyl.height && f.tip_z >= cyl.base.z() - 1e-9))
        return false;
    const Eigen::Vector3d at_tips(cyl.base.x(), cyl.base.y(), pose_.translation().z());
    const Eigen::Vector3d local = pose_inverse() * at_tips;
    return std::abs(local.x()) < previous_opening_ / 2 && local.y() <= 0 &&
           local.y() >= -scenario_.finger_length;
}

// Released upright with its base within place.tolerance of the place (x-y, and z).
bool World::at_place(const Cylinder& cyl) const
{
    const Scenario& s = scenario_;
    const Eigen::Vector3d axis = pose_.linear() * cyl.axis_in_gripper;
    const double off = std::hypot(cyl.base.x() - s.place_x, cyl.base.y() - s.place_y);
    return off <= s.place_tolerance && std::abs(cyl.base.z() - s.place_z) <= s.place_tolerance &&
           axis.z() >= std::cos(s.place_tilt);
}

void World::update_cylinder(Cylinder& cyl, long cycle, double t)
{
    if (cyl.placed)
        return;
    if (cyl.held)
        cyl.base = pose_ * cyl.base_in_gripper;
    else
        cyl.base = Eigen::Vector3d(cyl.x0 + belt_, cyl.y, 0);
    if (cyl.held && opening_ > 2 * cyl.radius + scenario_.grasp_tolerance) {
        cyl.held = cyl.lifted = false;
        if (line_ && at_place(cyl)) {  // a pick: the line takes it away
            cyl.placed = true;
            pick_times_.push_back(t);
            return;
        }
        drops_++;  // released elsewhere: it drops back onto the belt
        cyl.x0 = cyl.base.x() - belt_;
        cyl.y = cyl.base.y();
        cyl.base.z() = 0;
    }
    if (cyl.held) {
        if (pose_.translation().z() - cyl.held_at_z >= scenario_.grasp_lift / 2)
            cyl.lifted = true;
        return;
    }
    if (!near_gripper(cyl))
        return;
    const Fingers& f = current_fingers();
    if (embraces(cyl, f)) {
        cyl.held = true;
        cyl.base_in_gripper = pose_inverse() * cyl.base;
        cyl.held_at_z = pose_.translation().z();
        cyl.axis_in_gripper = pose_.linear().transpose() * Eigen::Vector3d::UnitZ();
        return;
    }
    const Disk disk{plane(cyl.base), cyl.radius};
    const bool below_top = f.tip_z < cyl.base.z() + cyl.height;
    const bool hit = below_top &&
                     (segment_cuts_disk(f.rear_bar, disk) || segment_cuts_disk(f.front_bar, disk));
    if (hit && !cyl.hit) {
        cyl.hit = true;
        impacts_++;
    }
    if (!impact_ && hit) {
        impact_ = true;
        impact_cycle_ = cycle;
        impact_time_ = t;
    }
}

// A cylinder is seen by D3/D4 as by G3/G4: the tips below its top and not below its base.
void World::distances(double range, double& rear, double& front) const
{
    rear = front = range;
    const double half = opening_ / 2;
    const Eigen::Vector3d rear_tip = pose_ * Eigen::Vector3d(-half, 0, 0);
    const Eigen::Vector3d front_tip = pose_ * Eigen::Vector3d(half, 0, 0);
    const Eigen::Vector3d axis = pose_.linear() * Eigen::Vector3d::UnitY();
    Eigen::Vector2d sight = plane(axis);
    if (sight.squaredNorm() == 0.0)
        return;  // the fingers point straight up or down: nothing ahead in the belt plane
    sight.normalize();
    const double tip_z = std::min(rear_tip.z(), front_tip.z());
    for (const Cylinder& cyl : cylinders_) {  // every one: D3/D4 may see farther than the gripper reaches
        if (cyl.placed || !(tip_z < cyl.base.z() + cyl.height && tip_z >= cyl.base.z()))
            continue;
        const Disk disk{plane(cyl.base), cyl.radius};
        rear = std::min(rear, ray_to_disk(plane(rear_tip), sight, disk));
        front = std::min(front, ray_to_disk(plane(front_tip), sight, disk));
    }
}

void World::sense()
{
    truth_ = SensorTruth{false, false, false, false};
    for (int k : active_) {
        const Cylinder& cyl = cylinders_[static_cast<std::size_t>(k)];
        if (cyl.placed)
            continue;
        const Disk disk{plane(cyl.base), cyl.radius};
        if (cyl.base.z() < scenario_.beam_height) {
            truth_.g1 = truth_.g1 || beam_cuts_disk(g1_, disk);
            truth_.g2 = truth_.g2 || beam_cuts_disk(g2_, disk);
        }
        if (!near_gripper(cyl))
            continue;
        const Fingers& f = current_fingers();
        if (!(f.tip_z < cyl.base.z() + cyl.height && f.tip_z >= cyl.base.z()))
            continue;
        truth_.g3 = truth_.g3 || segment_cuts_disk(f.rear_sight, disk);
        truth_.g4 = truth_.g4 || segment_cuts_disk(f.front_sight, disk);
    }
}

}  // namespace reactc_sim
