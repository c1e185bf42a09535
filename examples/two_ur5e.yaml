# Two UR5e arms facing each other over one table; their tool paths cross above its middle.
#
# Left robot at the origin, right robot 1.0 m away along x, turned by pi about z. The tools
# point down (roll pi) and run straight lines 0.30 m apart in x at their ends, crossing at
# (0.5, 0.0): timed independently the wrists would meet over the crossing.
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
      waypoints: [[0.35, -0.30, 0.20], [0.65, 0.30, 0.20]]
  - name: right
    model: ur5e
    base: {xyz: [1.0, 0.0, 0.0], rpy: [0.0, 0.0, 3.141592653589793]}
    configuration: {shoulder: left, elbow: up, wrist: noflip}
    path_speed_limit: 1.0
    path:
      orientation: {rpy: [3.141592653589793, 0.0, 0.0]}
      waypoints: [[0.65, -0.30, 0.25], [0.35, 0.30, 0.25]]
