# The demo (data/two_scara.yaml) with each arm the bundled SCARA URDF along the same paths in
# the plane z = 0: the 3-D pipeline must give the planar durations.
name: two-scara-urdf
gravity: 0.0
safety_margin: 0.0
robots:
  - name: left
    model: scara
    base: {xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
    initial: [-0.0906, 1.1318]    # near the planar model's elbow-up start
    torque_limits: [25.0, 7.0]
    joint_velocity_limits: [6.0, 8.0]
    joint_limits: [[-2.6, 2.6], [-2.7, 2.7]]
    path_speed_limit: 3.0
    path:
      waypoints: [[0.70, 0.30, 0.0], [0.51, -0.24, 0.0]]
  - name: right
    model: scara
    base: {xyz: [0.95, -0.57, 0.0], rpy: [0.0, 0.0, 2.6]}
    initial: [-1.4446, 1.2703]
    torque_limits: [25.0, 7.0]
    joint_velocity_limits: [6.0, 8.0]
    joint_limits: [[-2.6, 2.6], [-2.7, 2.7]]
    path_speed_limit: 5.0
    path:
      waypoints: [[0.85, 0.15, 0.0], [0.30, -0.03, 0.0]]
