"""01 — An arm, its kinematics, inverse kinematics and dynamics.

Run: python examples/01_arm_kinematics.py
"""

import numpy as np

import coordspace as cs

arm = cs.scara(name="left")  # 0.5 m + 0.4 m SCARA, |τ| ≤ 25 N m and 7 N m
q = np.array([0.3, 1.2])  # joint angles [rad]
points = arm.forward_kinematics(q)  # base, elbow, end effector [m], shape (3, 2)
print("end effector [m]:", points[-1])
print("back by inverse kinematics [rad]:", arm.inverse_kinematics(points[-1]))
print("Jacobian [m/rad]:\n", arm.jacobian(q))

dq = np.array([1.0, -2.0])  # [rad/s]
ddq = np.array([5.0, 3.0])  # [rad/s²]
print("torques for this motion [N m]:", arm.inverse_dynamics(q, dq, ddq))

# a straight end-effector path, and the joint path that follows it exactly
path = cs.CartesianPath.from_waypoints([[0.7, 0.3], [0.51, -0.24]])  # [m]
joint_path = cs.JointPath(arm, path)
s = np.linspace(0.0, 1.0, 5)
sample = joint_path.evaluate(s)  # θ(s), θ'(s), θ''(s) [rad]
print("θ(s) [rad]:\n", sample.q)
print("min |sin θ2| along the path:", joint_path.singularity_margin[0])
