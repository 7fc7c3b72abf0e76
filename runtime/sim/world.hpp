// world.hpp - the conveyor/robot world: belt, cylinders, IR barriers, gripper, outcomes.
#ifndef REACTC_SIM_WORLD_HPP
#define REACTC_SIM_WORLD_HPP

#include "geometry.hpp"
#include "scenario.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <vector>

namespace reactc_sim {

constexpr int kRobotAxes = 6;  // x y z a b c

// The effector values the controller sent in one period (absolute, not increments).
struct Command {
    double conveyor;
    double robot[kRobotAxes];  // pose in the conveyor frame the controller believes in
    double gripper;            // jaw opening
};

// One robot axis: where it is and how fast it moves.
struct Axis {
    double position;
    double velocity;
};

// A cylinder standing on the belt, or held by the gripper.
struct Cylinder {
    double radius, height;
    double x0, y;          // on the belt: center x = x0 + belt position, lateral y
    Eigen::Vector3d base;  // center of its bottom face, conveyor frame (ground truth)
    bool held;             // the jaws closed around it
    Eigen::Vector3d base_in_gripper;  // while held: `base` in the gripper frame
    double held_at_z;                 // gripper height when the jaws closed
    bool lifted;                      // held and raised by half the lift threshold
    Eigen::Vector3d axis_in_gripper;  // while held: its axis (up) in the gripper frame
    bool on_belt;                     // riding the belt (not held, not placed)
    bool placed;                      // released upright at the place: taken away
    bool hit;                         // a finger has hit it (each cylinder counts once)
};

// What the four real sensors would read this period, before noise.
struct SensorTruth {
    bool g1, g2, g3, g4;
};

// The finger tips and bars of the gripper, projected on the belt plane.
struct Fingers {
    double tip_z;                  // height of the finger tips (their lower ends)
    Segment rear_bar, front_bar;   // tip back to the finger root
    Segment rear_sight, front_sight;  // tip forward by the sensor range
};

class World {
public:
    World(const Scenario& s, double period);

    // The effector values the world starts with (the controller's initial outputs).
    const Command& initial_command() const { return initial_; }

    // Apply period `cycle`'s command (sent at time t) and advance the world by one period.
    void advance(const Command& c, long cycle, double t);

    // After a halt: keep the last command until the robot has stopped, at most `seconds`.
    long settle(double seconds);

    const SensorTruth& truth() const { return truth_; }
    bool impact() const { return impact_; }
    long impact_cycle() const { return impact_cycle_; }
    double impact_time() const { return impact_time_; }
    bool grasped() const;
    double belt_position() const { return belt_; }
    double opening() const { return opening_; }
    const Eigen::Isometry3d& gripper_pose() const { return pose_; }
    int cylinder_count() const { return static_cast<int>(cylinders_.size()); }
    // Cylinder k as it stands now (a cylinder on the belt is kept up to date only near the
    // barriers and the gripper; this computes its position).
    Cylinder cylinder(int k) const;
    Fingers fingers() const;
    // What D3 (rear) and D4 (front) would read before noise: from each finger tip along
    // the gripper's +Y to the nearest cylinder it can see, at most `range`.
    void distances(double range, double& rear, double& front) const;

    // The production line (line_in_use): releases at the place, elsewhere, and hits.
    bool line() const { return line_; }
    long picks() const { return static_cast<long>(pick_times_.size()); }
    const std::vector<double>& pick_times() const { return pick_times_; }
    long drops() const { return drops_; }
    long impacts() const { return impacts_; }

private:
    void move_belt(double conveyor, double t);
    void move_robot(const Command& c);
    void update_pose();
    bool near_gripper(const Cylinder& cyl) const;
    bool embraces(const Cylinder& cyl, const Fingers& f);
    // This period's fingers and the pose's inverse, computed once when first needed.
    const Fingers& current_fingers();
    const Eigen::Isometry3d& pose_inverse();
    bool at_place(const Cylinder& cyl) const;
    void update_cylinder(Cylinder& cyl, long cycle, double t);
    void find_active();
    void place_barrier_windows();
    void add_window(double lo, double hi);
    void update_belt_order();
    void sense();

    Scenario scenario_;
    double period_;
    Command initial_, last_;
    double belt_, time_;
    Axis axes_[kRobotAxes];
    double opening_, previous_opening_;
    Eigen::Isometry3d calib_;
    Eigen::Matrix3d rotation_;  // of the commanded a b c, cached
    double rotation_abc_[3];
    Eigen::Isometry3d pose_;  // true gripper pose in the conveyor frame
    double believed_[3];      // the x y z its translation was computed from
    bool pose_known_;         // pose_ has been computed once
    Fingers fingers_;         // of pose_ and opening_, when fingers_known_
    Eigen::Isometry3d inverse_;  // pose_.inverse(), when inverse_known_
    bool fingers_known_, inverse_known_;
    Beam g1_, g2_;
    std::vector<Cylinder> cylinders_;
    // The cylinders on the belt by x0, largest first (ties by index): those near a barrier
    // or the gripper are found by bisection, so a long stream costs no more per period.
    std::vector<int> belt_order_;
    std::vector<double> belt_x0_;  // their x0, in the same order (the bisection's keys)
    double barrier_windows_[2][2];  // the x range of a belt cylinder's center G1, G2 can see
    bool barrier_windows_finite_;
    std::vector<int> held_;    // indices of the held cylinders
    std::vector<int> active_;  // this period's cylinders that can matter, by index
    double max_radius_, min_y_, max_y_;  // over every cylinder that rode the belt
    SensorTruth truth_;
    bool impact_;
    long impact_cycle_;
    double impact_time_;
    bool line_;
    std::vector<double> pick_times_;
    long drops_, impacts_;
};

}  // namespace reactc_sim

#endif
