# Two UR5e arms facing each other over one table; their tool paths cross above its middle.
#
# Left robot at the origin, right robot 1.0 m away along x, turned by pi about z. The tools
# point down (roll pi) and cross over the middle of the table in an X, 0.13 m apart in
# height: timed together the wrists meet over the crossing; at their ends they stand apart.
name: two-ur5e-crossing
gravity: 9.81                  # [m/s^2] along -z of the world
safety_margin: 0.02            # [m] between capsule surfaces
robots:
  - name: left
    model: ur5e
    base: {xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
    configuration: {shoulder: left, elbow: up, wrist: noflip}
    path_speed_limit: 1.0      # [m/s] of the tool point
    path:
      orientation: {rpy: [3.141592653589793, 0.0, 0.0]}
      waypoints: [[0.38, -0.35, 0.15], [0.62, 0.35, 0.15]]
  - name: right
    model: ur5e
    base: {xyz: [1.0, 0.0, 0.0], rpy: [0.0, 0.0, 3.141592653589793]}
    configuration: {shoulder: left, elbow: up, wrist: noflip}
    path_speed_limit: 1.0
    path:
      orientation: {rpy: [3.141592653589793, 0.0, 0.0]}
      waypoints: [[0.38, 0.35, 0.28], [0.62, -0.35, 0.28]]
