# Collision capsules of the demo SCARA (scara.urdf): each link a capsule from its joint to
# the next joint (or the tool point), radii as in coordspace/data/two_scara.yaml, so that the
# capsules equal PlanarArm's link capsules. Segment ends in the link's frame [m].
# Self-collision is out of scope: only robot-versus-robot distance uses these capsules.
- {link: link1, a: [0.0, 0.0, 0.0], b: [0.5, 0.0, 0.0], radius: 0.03}
- {link: link2, a: [0.0, 0.0, 0.0], b: [0.4, 0.0, 0.0], radius: 0.025}
