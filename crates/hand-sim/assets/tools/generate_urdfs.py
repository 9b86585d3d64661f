#!/usr/bin/env python3
"""Writes hand-sim's assets/allegro_right.urdf and assets/screwdriver.urdf from the
published dimensions gathered in shared/REFERENCE.md. Run from the repository root:
    python3 crates/hand-sim/assets/tools/generate_urdfs.py
The URDFs are committed; this script documents where every number comes from."""
import math
import os

PI = math.pi


def fmt(*v):
    return " ".join(f"{x:.10g}" for x in v)


def box_inertia(m, x, y, z):
    return (m / 12 * (y * y + z * z), m / 12 * (x * x + z * z), m / 12 * (x * x + y * y))


def cyl_inertia_z(m, r, h):
    ixx = m / 12 * (3 * r * r + h * h)
    return (ixx, ixx, m / 2 * r * r)


def sphere_inertia(m, r):
    i = 2 / 5 * m * r * r
    return (i, i, i)


def inertial(m, xyz, diag):
    return (f'    <inertial>\n      <origin xyz="{fmt(*xyz)}" rpy="0 0 0"/>\n'
            f'      <mass value="{m:.6g}"/>\n'
            f'      <inertia ixx="{diag[0]:.6e}" ixy="0" ixz="0" iyy="{diag[1]:.6e}" iyz="0" izz="{diag[2]:.6e}"/>\n'
            f'    </inertial>\n')


def collision(name, xyz, rpy, geometry):
    return (f'    <collision name="{name}">\n      <origin xyz="{fmt(*xyz)}" rpy="{fmt(*rpy)}"/>\n'
            f'      <geometry>{geometry}</geometry>\n    </collision>\n')


def visual(xyz, rpy, geometry):
    return (f'    <visual>\n      <origin xyz="{fmt(*xyz)}" rpy="{fmt(*rpy)}"/>\n'
            f'      <geometry>{geometry}</geometry>\n    </visual>\n')


def link(name, body=""):
    return f'  <link name="{name}">\n{body}  </link>\n'


def joint(name, kind, parent, child, xyz, rpy, axis=None, limit=None, damping=None):
    s = f'  <joint name="{name}" type="{kind}">\n    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
    s += f'    <origin xyz="{fmt(*xyz)}" rpy="{fmt(*rpy)}"/>\n'
    if axis is not None:
        s += f'    <axis xyz="{fmt(*axis)}"/>\n'
    if limit is not None:
        lo, hi, effort, vel = limit
        s += f'    <limit lower="{lo:.6g}" upper="{hi:.6g}" effort="{effort:.6g}" velocity="{vel:.6g}"/>\n'
    if damping is not None:
        s += f'    <dynamics damping="{damping:.6g}" friction="0"/>\n'
    return s + '  </joint>\n'


def box_link(name, mass, size, length_axis_offset):
    """A finger segment: a box of `size` whose centre is `length_axis_offset` along z."""
    xyz = (0, 0, length_axis_offset)
    g = f'<box size="{fmt(*size)}"/>'
    return link(name, inertial(mass, xyz, box_inertia(mass, *size)) + visual(xyz, (0, 0, 0), g)
                + collision(name + "_collision", xyz, (0, 0, 0), g))


FINGERTIP_RADIUS = 0.0137
EFFORT, VELOCITY = 10.0, 0.5
FINGER_LIMITS = [(-0.47, 0.47), (-0.196, 1.61), (-0.174, 1.709), (-0.227, 1.618)]
THUMB_LIMITS = [(0.263, 1.5), (-0.105, 1.163), (-0.189, 1.644), (-0.162, 1.719)]
# Finger segment masses (kg). The reference's 0.809 kg for the second segment is a typo for
# tens of grams; the real hand's proximal segment weighs about 65 g.
FINGER_MASSES = [0.0127, 0.065, 0.0447, 0.0404]
FINGER_OFFSETS = [0.0204, 0.054, 0.0384]  # j0->j1, j1->j2, j2->j3 along the finger's z
BOX_XY = (0.0196, 0.0275)


def fingertip(prefix, parent, tip_xyz):
    """Tip frame (rpy pi/2, 0, pi/2 from the distal link) and the contact point 0.03 m along
    its y, carrying the fingertip sphere."""
    s = joint(f"{prefix}_tip_joint", "fixed", parent, f"{prefix}_tip", tip_xyz, (PI / 2, 0, PI / 2))
    s += link(f"{prefix}_tip")
    s += joint(f"{prefix}_ee_joint", "fixed", f"{prefix}_tip", f"{prefix}_ee", (0, 0.03, 0), (0, 0, 0))
    g = f'<sphere radius="{FINGERTIP_RADIUS}"/>'
    s += link(f"{prefix}_ee", inertial(0.0404, (0, 0, 0), sphere_inertia(0.0404, FINGERTIP_RADIUS))
              + visual((0, 0, 0), (0, 0, 0), g) + collision(f"{prefix}_ee_collision", (0, 0, 0), (0, 0, 0), g))
    return s


def finger(prefix, first, base_xyz, base_rpy):
    s = ""
    # The distal box runs to the tip frame (0.016 m); the fingertip sphere covers the end.
    lengths = [0.0164, FINGER_OFFSETS[1], FINGER_OFFSETS[2], 0.016]
    parent = "palm_link"
    origins = [(base_xyz, base_rpy), ((0, 0, FINGER_OFFSETS[0]), (0, 0, 0)),
               ((0, 0, FINGER_OFFSETS[1]), (0, 0, 0)), ((0, 0, FINGER_OFFSETS[2]), (0, 0, 0))]
    axes = [(0, 0, 1), (0, 1, 0), (0, 1, 0), (0, 1, 0)]
    for k in range(4):
        child = f"link_{first + k}.0"
        lo, hi = FINGER_LIMITS[k]
        s += joint(f"joint_{first + k}.0", "revolute", parent, child, origins[k][0], origins[k][1],
                   axes[k], (lo, hi, EFFORT, VELOCITY))
        s += box_link(child, FINGER_MASSES[k], (*BOX_XY, lengths[k]), lengths[k] / 2)
        parent = child
    return s + fingertip(prefix, parent, (-0.013, 0, 0.016))


def thumb():
    s = ""
    first = 12
    origins = [((-0.0182, 0.019333, -0.045987), (0, -1.6581, -1.5708)), ((-0.027, 0.005, 0.0399), (0, 0, 0)),
               ((0, 0, 0.0177), (0, 0, 0)), ((0, 0, 0.0514), (0, 0, 0))]
    axes = [(-1, 0, 0), (0, 0, 1), (0, 1, 0), (0, 1, 0)]
    lengths = [0.0179, 0.0177, 0.0514, 0.0423]
    masses = [0.0176, 0.0119, 0.038, 0.0388]
    parent = "palm_link"
    for k in range(4):
        child = f"link_{first + k}.0"
        lo, hi = THUMB_LIMITS[k]
        s += joint(f"joint_{first + k}.0", "revolute", parent, child, origins[k][0], origins[k][1],
                   axes[k], (lo, hi, EFFORT, VELOCITY))
        s += box_link(child, masses[k], (*BOX_XY, lengths[k]), lengths[k] / 2)
        parent = child
    return s + fingertip("thumb", parent, (-0.013, 0, 0.0315))


def allegro():
    palm_size = (0.0408, 0.1130, 0.095)
    palm_xyz = (-0.0093, 0, -0.0475)
    g = f'<box size="{fmt(*palm_size)}"/>'
    s = '<?xml version="1.0"?>\n<!-- Allegro right hand, written from published dimensions '
    s += '(shared/REFERENCE.md) by assets/tools/generate_urdfs.py. Joint order 0-3 index, 4-7 middle, '
    s += '8-11 ring, 12-15 thumb. Each fingertip carries a sphere on its contact frame *_ee. -->\n'
    s += '<robot name="allegro_right">\n'
    s += link("palm_link", inertial(0.415, palm_xyz, box_inertia(0.415, *palm_size))
              + visual(palm_xyz, (0, 0, 0), g) + collision("palm_collision", palm_xyz, (0, 0, 0), g))
    s += finger("index", 0, (0, 0.0435, -0.001542), (-0.0873, 0, 0))
    s += finger("middle", 4, (0, 0, 0.0007), (0, 0, 0))
    s += finger("ring", 8, (0, -0.0435, -0.001542), (0.0873, 0, 0))
    s += thumb()
    return s + "</robot>\n"


def screwdriver():
    s = '<?xml version="1.0"?>\n<!-- Screwdriver of shared/REFERENCE.md, written by '
    s += 'assets/tools/generate_urdfs.py. The root link is the tip on the table; roll (x), pitch (y) '
    s += 'and yaw (z) turn about the tip; the cap turns freely about the handle axis. -->\n'
    s += '<robot name="screwdriver">\n'
    s += link("screwdriver_base")
    tiny = inertial(1e-4, (0, 0, 0), (1e-9, 1e-9, 1e-9))
    s += joint("screwdriver_roll", "revolute", "screwdriver_base", "roll_link", (0, 0, 0), (0, 0, 0),
               (1, 0, 0), (-1.57, 1.57, 100, 10), 2.5)
    s += link("roll_link", tiny)
    s += joint("screwdriver_pitch", "revolute", "roll_link", "pitch_link", (0, 0, 0), (0, 0, 0),
               (0, 1, 0), (-1.57, 1.57, 100, 10), 2.5)
    s += link("pitch_link", tiny)
    s += joint("screwdriver_yaw", "continuous", "pitch_link", "screwdriver_body", (0, 0, 0), (0, 0, 0),
               (0, 0, 1), (0, 0, 100, 10), 0.1)
    shaft = ('<cylinder radius="0.005" length="0.1"/>', 0.05, (0, 0, 0.05), cyl_inertia_z(0.05, 0.005, 0.1))
    handle = ('<cylinder radius="0.02" length="0.1"/>', 0.30, (0, 0, 0.15), cyl_inertia_z(0.30, 0.02, 0.1))
    # The nub: a bar along x through the axis at the bottom of the handle.
    nub_m = 0.01
    nub_i = cyl_inertia_z(nub_m, 0.005, 0.1)
    nub = ('<cylinder radius="0.005" length="0.1"/>', nub_m, (0, 0, 0.1), (nub_i[2], nub_i[0], nub_i[0]))
    m = shaft[1] + handle[1] + nub[1]
    com = tuple(sum(p[1] * p[2][k] for p in (shaft, handle, nub)) / m for k in range(3))
    diag = [0.0, 0.0, 0.0]
    for p in (shaft, handle, nub):
        d = [p[2][k] - com[k] for k in range(3)]
        for k in range(3):
            diag[k] += p[3][k] + p[1] * (sum(x * x for x in d) - d[k] * d[k])
    body = inertial(m, com, diag)
    for name, part, rpy in (("shaft", shaft, (0, 0, 0)), ("handle", handle, (0, 0, 0)), ("nub", nub, (0, PI / 2, 0))):
        body += visual(part[2], rpy, part[0]) + collision(name, part[2], rpy, part[0])
    s += link("screwdriver_body", body)
    s += joint("screwdriver_cap", "continuous", "screwdriver_body", "cap_link", (0, 0, 0.2), (0, 0, 0),
               (0, 0, 1), (0, 0, 100, 10), 0.0)
    cap = '<cylinder radius="0.02" length="0.001"/>'
    s += link("cap_link", inertial(0.005, (0, 0, 0.0005), cyl_inertia_z(0.005, 0.02, 0.001))
              + visual((0, 0, 0.0005), (0, 0, 0), cap) + collision("cap", (0, 0, 0.0005), (0, 0, 0), cap))
    return s + "</robot>\n"


if __name__ == "__main__":
    here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    with open(os.path.join(here, "allegro_right.urdf"), "w") as f:
        f.write(allegro())
    with open(os.path.join(here, "screwdriver.urdf"), "w") as f:
        f.write(screwdriver())
