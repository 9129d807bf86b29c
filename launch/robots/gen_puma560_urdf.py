#!/usr/bin/env python3
"""Generate puma560.urdf from the standard-DH table in puma560_dh.yaml.

Standard library only.  Usage (from any directory):

    python3 launch/robots/gen_puma560_urdf.py            # writes launch/robots/puma560.urdf
    python3 launch/robots/gen_puma560_urdf.py --check    # exit 1 if puma560.urdf is out of date

Frame bookkeeping (Koditschek 1987 sec. 3.1.2, standard DH):

    F_i = F_{i-1} * Rz(theta_i + q_i) * Tz(d_i) * Tx(a_i) * Rx(alpha_i),    F_0 = base_link.

Joint i turns about z of DH frame i-1.  A URDF joint turns its child link about an axis fixed in the
child frame, so the URDF link of joint i ("link<i>") is given the frame

    L_i = F_{i-1} * Rz(theta_i) * Rz(q_i)            (i.e. DH frame i-1 turned by the joint),

which makes every URDF axis "0 0 1".  Then F_i = L_i * A_i with the constant A_i = Tz(d_i) Tx(a_i)
Rx(alpha_i), and therefore

    origin of joint 1 (in base_link)  = Rz(theta_1)
    origin of joint i (in link<i-1>)  = A_{i-1} * Rz(theta_i)        for i = 2..n
    origin of fixed joint to "tool"   = A_n                          (tool frame == DH frame n)

The table gives each link's centre of mass c_i and inertia I_i (about the COM) in DH frame i.  In
the URDF link frame L_i they become

    p_i = A_i * c_i   = (a_i + cx,  cos(al) cy - sin(al) cz,  d_i + sin(al) cy + cos(al) cz)
    I_i' = Rx(al) I_i Rx(al)^T,

written with rpy = "0 0 0" as URDF's <inertial> expects when the tensor is expressed in link axes.
Numbers are printed with repr() (17 significant digits); |x| < 1e-12 (e.g. cos(pi/2)) is written 0.

Collision shapes (rough envelopes, boxes/cylinders/spheres only) are not in the DH table; they are
listed below in link-frame coordinates and are approximations chosen for this project, not data.
"""

import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
DH_FILE = os.path.join(HERE, "puma560_dh.yaml")
URDF_FILE = os.path.join(HERE, "puma560.urdf")

# --------------------------------------------------------------------------------------------------
# Rough collision envelopes in the URDF link frames L_i (see module docstring).  (kind, params, xyz)
#   box: (sx, sy, sz); cylinder: (radius, length) along the frame's z; sphere: (radius,)
# Geometry notes: L_1 has z vertical with the shoulder (joint-2) axis at z = 0.672 along -y;
# L_2 has x along the upper arm and z along the joint-2 axis (the upper arm sits ~0.23 m out along
# +z, cf. its COM); L_3 has the forearm along +y at z = 0.150 (the d_3 shoulder offset); L_4 and L_5
# contain the wrist centre (L_4 at z = 0.4318, L_5 at its origin); L_6 has the tool axis along z.
# Adjacent links overlap at their joints, as real housings do: exclude adjacent pairs from
# self-collision checks.
COLLISION = {
    "base_link": [("cylinder", (0.12, 0.50), (0.0, 0.0, 0.25))],       # pedestal
    "link1": [("cylinder", (0.12, 0.28), (0.0, 0.0, 0.64))],          # rotating trunk / shoulder housing
    "link2": [("box", (0.62, 0.14, 0.10), (0.19, 0.0, 0.24))],        # upper arm incl. rear counterweight/motors
    "link3": [("box", (0.10, 0.43, 0.07), (0.02, 0.125, 0.15))],      # forearm
    "link4": [("cylinder", (0.045, 0.06), (0.0, 0.0, 0.37))],         # wrist housing (joint-4 side; ends 3 cm before the wrist centre, which link5 covers)
    "link5": [("sphere", (0.045,), (0.0, 0.0, 0.0))],                 # wrist centre
    "link6": [("cylinder", (0.03, 0.03), (0.0, 0.0, 0.04))],          # flange (ends 56 mm from the wrist centre)
}

# --------------------------------------------------------------------------------------------------
# Minimal reader for the simple YAML used by puma560_dh.yaml (scalars, inline lists, a list of maps).


def _strip_comment(line):
    out = []
    for ch in line:
        if ch == "#":
            break
        out.append(ch)
    return "".join(out).rstrip()


def _scalar(text):
    text = text.strip()
    if text.startswith("[") and text.endswith("]"):
        inner = text[1:-1].strip()
        return [_scalar(t) for t in inner.split(",")] if inner else []
    if len(text) >= 2 and text[0] == text[-1] and text[0] in "\"'":
        return text[1:-1]
    try:
        return float(text)
    except ValueError:
        return text


def read_dh_yaml(path):
    top = {}
    joints = None
    current = None
    with open(path, encoding="utf-8") as fh:
        for raw in fh:
            line = _strip_comment(raw)
            if not line.strip():
                continue
            indent = len(line) - len(line.lstrip(" "))
            body = line.strip()
            if indent == 0:
                key, _, val = body.partition(":")
                if key == "joints":
                    joints = []
                    top["joints"] = joints
                else:
                    top[key] = _scalar(val)
                continue
            if joints is None:
                raise ValueError("unexpected indented line before 'joints:': %r" % raw)
            if body.startswith("- "):
                current = {}
                joints.append(current)
                body = body[2:].strip()
            key, _, val = body.partition(":")
            current[key.strip()] = _scalar(val)
    for j in joints:
        for k in ("a", "alpha", "d", "theta", "lower", "upper", "velocity", "effort", "mass"):
            j[k] = float(j[k])
        j["com"] = [float(x) for x in j["com"]]
        j["inertia"] = [float(x) for x in j["inertia"]]
        if j.get("type", "revolute") != "revolute":
            raise ValueError("only revolute joints are supported, got %r" % j["type"])
    return top, joints


# --------------------------------------------------------------------------------------------------
# 3x3 / 4x4 helpers (lists of lists)


def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(len(b))) for j in range(len(b[0]))] for i in range(len(a))]


def transpose(a):
    return [list(r) for r in zip(*a)]


def rot_x(t):
    c, s = math.cos(t), math.sin(t)
    return [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]


def rot_z(t):
    c, s = math.cos(t), math.sin(t)
    return [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]


def rpy_from_matrix(r):
    """URDF convention: R = Rz(yaw) * Ry(pitch) * Rx(roll)."""
    pitch = math.atan2(-r[2][0], math.hypot(r[0][0], r[1][0]))
    if abs(math.cos(pitch)) > 1e-12:
        roll = math.atan2(r[2][1], r[2][2])
        yaw = math.atan2(r[1][0], r[0][0])
    else:  # gimbal lock: put everything in yaw
        roll = 0.0
        yaw = math.atan2(-r[0][1], r[1][1])
    return roll, pitch, yaw


def fmt(x):
    if abs(x) < 1e-12:
        x = 0.0
    return repr(float(x))


def fmt3(v):
    return " ".join(fmt(x) for x in v)


# --------------------------------------------------------------------------------------------------


def link_inertial(j):
    """COM and inertia of link i expressed in the URDF link frame L_i."""
    a, al, d = j["a"], j["alpha"], j["d"]
    cx, cy, cz = j["com"]
    ca, sa = math.cos(al), math.sin(al)
    p = (a + cx, ca * cy - sa * cz, d + sa * cy + ca * cz)
    ixx, iyy, izz, ixy, ixz, iyz = j["inertia"]
    i_dh = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]
    r = rot_x(al)
    i_l = matmul(matmul(r, i_dh), transpose(r))
    return p, i_l


def fixed_part(j):
    """A = Tz(d) Tx(a) Rx(alpha): translation and rotation."""
    return (j["a"], 0.0, j["d"]), rot_x(j["alpha"])


def geometry_xml(kind, params):
    if kind == "box":
        return '<box size="%s"/>' % fmt3(params)
    if kind == "cylinder":
        return '<cylinder radius="%s" length="%s"/>' % (fmt(params[0]), fmt(params[1]))
    if kind == "sphere":
        return '<sphere radius="%s"/>' % fmt(params[0])
    raise ValueError(kind)


def collision_xml(link, indent="    "):
    out = []
    for kind, params, xyz in COLLISION.get(link, []):
        out.append(indent + "<collision>")
        out.append(indent + '  <origin xyz="%s" rpy="0 0 0"/>' % fmt3(xyz))
        out.append(indent + "  <geometry>" + geometry_xml(kind, params) + "</geometry>")
        out.append(indent + "</collision>")
    return out


def build_urdf(joints):
    n = len(joints)
    lines = [
        '<?xml version="1.0"?>',
        "<!-- GENERATED by gen_puma560_urdf.py from puma560_dh.yaml. Do not edit by hand: edit the DH",
        "     table and re-run the script.",
        "     Unimation PUMA 560. Kinematics and inertial parameters: Armstrong, Khatib & Burdick,",
        "     ICRA 1986, as re-tabulated in standard DH form by P. Corke, Robotics Toolbox for Python",
        "     (roboticstoolbox/models/DH/Puma560.py); link-1 mass and the Ixx/Izz of link 1 and Ixx of",
        "     link 3 are assumed/corrected, see puma560_dh.yaml. Limits: see puma560_dh.yaml.",
        "     Frames: link<i> is DH frame i-1 turned by q_i (all axes z); tool == DH frame 6 (wrist",
        "     centre). Units SI (m, kg, kg m^2, rad, rad/s, N m).",
        "     Collision shapes are ROUGH ENVELOPES (boxes/cylinders/spheres) chosen for this project,",
        "     not measured geometry; adjacent links overlap at the joints. -->",
        '<robot name="puma560">',
        '  <link name="base_link">',
        "    <!-- fixed base (DH frame 0, on the mounting surface); no inertial: it never moves -->",
    ]
    lines += collision_xml("base_link")
    lines.append("  </link>")
    for i, j in enumerate(joints, start=1):
        parent = "base_link" if i == 1 else "link%d" % (i - 1)
        if i == 1:
            trans, rot = (0.0, 0.0, 0.0), [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
        else:
            trans, rot = fixed_part(joints[i - 2])
        rot = matmul(rot, rot_z(j["theta"]))
        rpy = rpy_from_matrix(rot)
        lines += [
            '  <joint name="%s" type="revolute">' % j["name"],
            '    <parent link="%s"/>' % parent,
            '    <child link="link%d"/>' % i,
            '    <origin xyz="%s" rpy="%s"/>' % (fmt3(trans), fmt3(rpy)),
            '    <axis xyz="0 0 1"/>',
            '    <limit lower="%s" upper="%s" velocity="%s" effort="%s"/>'
            % (fmt(j["lower"]), fmt(j["upper"]), fmt(j["velocity"]), fmt(j["effort"])),
            "  </joint>",
        ]
        p, inert = link_inertial(j)
        lines += [
            '  <link name="link%d">' % i,
            "    <inertial>",
            '      <origin xyz="%s" rpy="0 0 0"/>' % fmt3(p),
            '      <mass value="%s"/>' % fmt(j["mass"]),
            '      <inertia ixx="%s" ixy="%s" ixz="%s" iyy="%s" iyz="%s" izz="%s"/>'
            % (fmt(inert[0][0]), fmt(inert[0][1]), fmt(inert[0][2]), fmt(inert[1][1]), fmt(inert[1][2]), fmt(inert[2][2])),
            "    </inertial>",
        ]
        lines += collision_xml("link%d" % i)
        lines.append("  </link>")
    trans, rot = fixed_part(joints[n - 1])
    lines += [
        '  <joint name="tool_joint" type="fixed">',
        "    <!-- tool frame = DH frame %d (wrist centre); a real flange would add Tz(0.05625) -->" % n,
        '    <parent link="link%d"/>' % n,
        '    <child link="tool"/>',
        '    <origin xyz="%s" rpy="%s"/>' % (fmt3(trans), fmt3(rpy_from_matrix(rot))),
        "  </joint>",
        '  <link name="tool"/>',
        "</robot>",
        "",
    ]
    return "\n".join(lines)


def main(argv):
    _, joints = read_dh_yaml(DH_FILE)
    text = build_urdf(joints)
    if "--check" in argv:
        with open(URDF_FILE, encoding="utf-8") as fh:
            if fh.read() != text:
                sys.stderr.write("puma560.urdf is out of date; run gen_puma560_urdf.py\n")
                return 1
        return 0
    with open(URDF_FILE, "w", encoding="utf-8") as fh:
        fh.write(text)
    print("wrote %s (%d joints)" % (URDF_FILE, len(joints)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
