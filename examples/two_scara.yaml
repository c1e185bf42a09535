# Two SCARA arms whose straight end-effector paths cross.
#
# A RECONSTRUCTION of the example of Lee & Bien, "A Method of Collision-Free Trajectory
# Planning for Two Robot Arms": the paper's torque limits (|u1| <= 25 N m, |u2| <= 7 N m) and
# end-effector speed limits (3 m/s and 5 m/s) with robot data of our own, since the paper's
# link lengths, masses, bases and paths are not published. The geometry is chosen so that the
# straight coordination s2 = s1 collides (about 50 mm penetration) while s2 = s1**2 keeps
# about 77 mm of clearance: the story of the paper.
name: two-scara-crossing (reconstruction of Lee & Bien's example)
gravity: 0.0                  # [m/s^2] horizontal arms (SCARA)
safety_margin: 0.0            # [m] required clearance between capsule surfaces
robots:
  - name: left
    base: [0.0, 0.0]          # [m]
    base_angle: 0.0           # [rad]
    elbow: positive           # theta2 > 0
    links:                    # plausible SCARA parameters (see coordspace.robots.scara)
      - {length: 0.5, mass: 4.0, com: 0.22, inertia: 0.09, radius: 0.03}
      - {length: 0.4, mass: 2.0, com: 0.2, radius: 0.025}
    torque_limits: [25.0, 7.0]          # [N m], symmetric
    joint_velocity_limits: [6.0, 8.0]   # [rad/s]
    joint_limits: [[-2.6, 2.6], [-2.7, 2.7]]  # [rad]
    path_speed_limit: 3.0               # [m/s] along the path
    path:
      waypoints: [[0.70, 0.30], [0.51, -0.24]]   # [m], 0.572 m
  - name: right
    base: [0.95, -0.57]
    base_angle: 2.6
    elbow: positive
    links:
      - {length: 0.5, mass: 4.0, com: 0.22, inertia: 0.09, radius: 0.03}
      - {length: 0.4, mass: 2.0, com: 0.2, radius: 0.025}
    torque_limits: [25.0, 7.0]
    joint_velocity_limits: [6.0, 8.0]
    joint_limits: [[-2.6, 2.6], [-2.7, 2.7]]
    path_speed_limit: 5.0
    path:
      waypoints: [[0.85, 0.15], [0.30, -0.03]]   # [m], 0.579 m
coordination:
  curve: "s1**2"              # s2 as a function of s1
