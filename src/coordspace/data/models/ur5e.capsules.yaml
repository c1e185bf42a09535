# Collision capsules of the UR5e (coordspace/data/models/ur5e.urdf), one list entry each:
#   {link: <URDF link>, a: [x, y, z], b: [x, y, z], radius: r}, segment a-b in the link's
#   frame [m]. Link frames are those of ur5e.urdf: link i's frame is DH frame i-1 turned by
#   theta_i (origin on joint i's axis, z along it).
# APPROXIMATE geometry, our own estimates, not manufacturer collision data: the base is
# 149 mm across (UR5e data sheet, footprint Ø149 mm); the tube and joint-housing radii
# (0.06 m for the size-3 joints and upper arm, 0.05 m for the forearm, 0.045 m for the
# size-1 wrist joints) are estimated from the UR5e dimension drawing and cover the housings.
# The DH model omits the real lateral offsets of the upper arm (+0.138 m along the shoulder
# axis) and the forearm (0.007 m); the capsules put them back (offsets "measured from model"
# in Universal Robots' ROS 2 description, config/ur5e/physical_parameters.yaml).
# Self-collision is out of scope: only robot-versus-robot distance uses these capsules.
- {link: base_link,      a: [0.0, 0.0, 0.0],     b: [0.0, 0.0, 0.09],      radius: 0.075}
- {link: shoulder_link,  a: [0.0, 0.0, 0.09],    b: [0.0, 0.0, 0.1625],    radius: 0.06}
- {link: upper_arm_link, a: [0.0, 0.0, 0.0],     b: [0.0, 0.0, 0.138],     radius: 0.06}
- {link: upper_arm_link, a: [0.0, 0.0, 0.138],   b: [-0.425, 0.0, 0.138],  radius: 0.06}
- {link: forearm_link,   a: [0.0, 0.0, 0.007],   b: [0.0, 0.0, 0.138],     radius: 0.06}
- {link: forearm_link,   a: [0.0, 0.0, 0.007],   b: [-0.3922, 0.0, 0.007], radius: 0.05}
- {link: wrist_1_link,   a: [0.0, 0.0, 0.0],     b: [0.0, 0.0, 0.1333],    radius: 0.045}
- {link: wrist_2_link,   a: [0.0, 0.0, 0.0],     b: [0.0, 0.0, 0.0997],    radius: 0.045}
- {link: wrist_3_link,   a: [0.0, 0.0, 0.0],     b: [0.0, 0.0, 0.0996],    radius: 0.045}
