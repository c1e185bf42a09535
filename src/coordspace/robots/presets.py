"""Ready-made arms with plausible real-world parameters.

These are *plausible* parameters, not a vendor's data sheet: a 0.9 m-reach SCARA arm of the
size of common industrial models (550–900 mm reach, 2–4 kg links, aluminium castings), with
the torque limits of the Lee & Bien example (|u1| ≤ 25 N m, |u2| ≤ 7 N m).
"""

from __future__ import annotations

from coordspace.robots.arm import Elbow, Link, PlanarArm

__all__ = ["scara"]


def scara(
    *,
    base: tuple[float, float] = (0.0, 0.0),
    base_angle: float = 0.0,
    elbow: Elbow = "positive",
    name: str = "scara",
) -> PlanarArm:
    """A horizontal two-link SCARA arm (no gravity in the plane of motion).

    Link 1: 0.5 m, 4.0 kg, centre of mass at 0.22 m (the shoulder casting is heavier), inertia
    0.09 kg m², capsule radius 0.03 m. Link 2 (with the quill and a light tool): 0.4 m,
    2.0 kg, centre of mass at 0.2 m, uniform-rod inertia, capsule radius 0.025 m. Torque limits
    ±25 N m and ±7 N m at the joints (after the gearing), joint speed limits ±6 and ±8 rad/s,
    joint ranges ±2.6 rad and ±2.7 rad, light viscous friction.

    Args:
        base: Base position [m].
        base_angle: Base rotation [rad].
        elbow: Inverse-kinematics branch.
        name: Robot name.
    """
    return PlanarArm(
        links=(
            Link(length=0.5, mass=4.0, com=0.22, inertia=0.09, radius=0.03),
            Link(length=0.4, mass=2.0, com=0.2, radius=0.025),
        ),
        torque_limits=(25.0, 7.0),
        base=base,
        base_angle=base_angle,
        elbow=elbow,
        joint_limits=((-2.6, 2.6), (-2.7, 2.7)),
        joint_velocity_limits=(6.0, 8.0),
        viscous_friction=(0.05, 0.02),
        name=name,
    )
