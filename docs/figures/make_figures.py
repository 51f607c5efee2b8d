#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Draws the figures of docs/frames.md as SVG (standard library only).

    python3 docs/figures/make_figures.py           # (re)writes docs/figures/*.svg
    python3 docs/figures/make_figures.py --check   # exit 1 if a committed SVG is stale

The gripper figure takes its numbers from the defaults in
core/include/gads/core/gripper.h and the hemisphere figure its centre height and
phi_max from core/include/gads/core/hemisphere.h / planner.h, so the pictures
follow the code; the test docs.figures_up_to_date runs --check.
"""
import math
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))

RED, GREEN, BLUE = "#d62728", "#2ca02c", "#1f77b4"  # x, y, z axes
GREY, DARK, ORANGE, PURPLE = "#888888", "#333333", "#ff7f0e", "#9467bd"


def cpp_default(header, field):
    """The default value of `double field = VALUE;` in a header of core/."""
    path = os.path.join(ROOT, "core", "include", "gads", "core", header)
    with open(path) as f:
        text = f.read()
    m = re.search(r"\b" + re.escape(field) + r"\s*=\s*([^;]+);", text)
    if not m:
        raise SystemExit(f"make_figures: {path}: no default for '{field}'")
    value = m.group(1).strip()
    value = value.replace("M_PI", repr(math.pi))
    if not re.fullmatch(r"[0-9eE.+\-*/ ()]+", value):
        raise SystemExit(f"make_figures: {path}: '{field} = {value}' is not a number")
    return float(eval(value))  # digits and operators only (checked above)


class Svg:
    """A tiny SVG writer: y grows downward, as in SVG."""

    def __init__(self, width, height):
        self.w, self.h = width, height
        self.items = []

    def line(self, x1, y1, x2, y2, color=DARK, width=1.5, dash=None, arrow=False):
        extra = f' stroke-dasharray="{dash}"' if dash else ""
        if arrow:
            extra += f' marker-end="url(#arrow-{color[1:]})"'
        self.items.append(f'<line x1="{x1:.1f}" y1="{y1:.1f}" x2="{x2:.1f}" y2="{y2:.1f}" '
                          f'stroke="{color}" stroke-width="{width}"{extra}/>')

    def rect(self, x, y, w, h, fill="#dddddd", stroke=DARK, dash=None):
        extra = f' stroke-dasharray="{dash}"' if dash else ""
        self.items.append(f'<rect x="{x:.1f}" y="{y:.1f}" width="{w:.1f}" height="{h:.1f}" '
                          f'fill="{fill}" stroke="{stroke}" stroke-width="1"{extra}/>')

    def circle(self, x, y, r, fill="none", stroke=DARK, dash=None, width=1.2):
        extra = f' stroke-dasharray="{dash}"' if dash else ""
        self.items.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="{r:.1f}" fill="{fill}" '
                          f'stroke="{stroke}" stroke-width="{width}"{extra}/>')

    def path(self, d, color=DARK, width=1.5, dash=None, fill="none"):
        extra = f' stroke-dasharray="{dash}"' if dash else ""
        self.items.append(f'<path d="{d}" fill="{fill}" stroke="{color}" stroke-width="{width}"{extra}/>')

    def text(self, x, y, s, size=13, color=DARK, anchor="start", italic=False):
        style = ' font-style="italic"' if italic else ""
        s = s.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
        self.items.append(f'<text x="{x:.1f}" y="{y:.1f}" font-family="DejaVu Sans, sans-serif" '
                          f'font-size="{size}" fill="{color}" text-anchor="{anchor}"{style}>{s}</text>')

    def arrow(self, x1, y1, x2, y2, color, label=None, dx=4, dy=-4, width=2):
        self.line(x1, y1, x2, y2, color, width, arrow=True)
        if label:
            self.text(x2 + dx, y2 + dy, label, 13, color)

    def dimension(self, x1, y1, x2, y2, label, offset=(0, 0), anchor="middle"):
        """A measured distance: a thin line with arrows at both ends and its label."""
        self.line(x1, y1, x2, y2, PURPLE, 1, arrow=True)
        self.line(x2, y2, x1, y1, PURPLE, 1, arrow=True)
        self.text((x1 + x2) / 2 + offset[0], (y1 + y2) / 2 + offset[1], label, 12, PURPLE, anchor)

    def render(self):
        colors = {RED, GREEN, BLUE, GREY, DARK, ORANGE, PURPLE}
        markers = "".join(
            f'<marker id="arrow-{c[1:]}" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="7" '
            f'markerHeight="7" orient="auto-start-reverse"><path d="M 0 0 L 10 5 L 0 10 z" fill="{c}"/></marker>'
            for c in sorted(colors))
        body = "\n".join(self.items)
        return ('<!-- SPDX-License-Identifier: BSD-3-Clause -->\n'
                f'<svg xmlns="http://www.w3.org/2000/svg" width="{self.w}" height="{self.h}" '
                f'viewBox="0 0 {self.w} {self.h}">\n<defs>{markers}</defs>\n'
                f'<rect width="100%" height="100%" fill="white"/>\n{body}\n</svg>\n')


def hemisphere_figure():
    """Side view (the theta = 0 plane) and top view of T, C, V, c and the hemisphere."""
    d = cpp_default("hemisphere.h", "center_height")
    phi_max = cpp_default("planner.h", "phi_max")
    s = Svg(860, 460)
    scale = 400.0  # px per metre
    ox, oy = 300.0, 400.0  # T origin in the side view

    def P(x, z):  # table coordinates (x_T, z_T) -> pixels
        return ox + x * scale, oy - z * scale

    r = 0.6
    s.text(20, 24, "Side view: the plane theta = 0 (x_T to the right, z_T up, y_T out of the page)", 14)
    # Table and objects.
    s.rect(40, oy, 520, 14, fill="#c8b89a", stroke="#8c7b5e")
    s.text(48, oy + 36, "table plane (fitted); T lies where the input camera's optical axis meets it", 12)
    for x0, w, h in ((-0.14, 0.05, 0.07), (0.05, 0.06, 0.1), (0.5, 0.04, 0.05)):
        x, y = P(x0, h)
        s.rect(x, y, w * scale, h * scale, fill="#e8e8e8", stroke=GREY)
    cx, cy = P(0, d)
    # Hemisphere: the whole arc dashed, the viewpoints phi <= phi_max solid.
    a0, a1 = P(-r, d), P(r, d)
    s.path(f"M {a0[0]:.1f} {a0[1]:.1f} A {r * scale:.1f} {r * scale:.1f} 0 0 1 {a1[0]:.1f} {a1[1]:.1f}",
           GREY, 1, dash="5,4")
    b0 = P(-r * math.sin(phi_max), d + r * math.cos(phi_max))
    b1 = P(r * math.sin(phi_max), d + r * math.cos(phi_max))
    s.path(f"M {b0[0]:.1f} {b0[1]:.1f} A {r * scale:.1f} {r * scale:.1f} 0 0 1 {b1[0]:.1f} {b1[1]:.1f}",
           ORANGE, 4)
    s.text(cx, b1[1] - r * scale * (1 - math.cos(phi_max)) - 12,
           f"viewpoints: phi <= phi_max = pi/{math.pi / phi_max:.0f}", 12, ORANGE, "middle")
    s.circle(cx, cy, 4, fill=DARK)
    s.text(cx + 8, cy + 16, f"c = (0, 0, d), d = center_height = {d:g} m", 12)
    s.dimension(cx - 6, oy, cx - 6, cy, "d", offset=(-10, 4))
    # T's axes.
    tx, ty = P(0, 0)
    s.arrow(tx, ty, tx + 90, ty, RED, "x_T", 4, 16)
    s.arrow(tx, ty, tx, ty - 90 - d * scale, BLUE, "z_T", -36, 4)
    s.circle(tx, ty, 5, fill="white", stroke=GREEN)
    s.circle(tx, ty, 1.5, fill=GREEN, stroke=GREEN)
    s.text(tx - 34, ty + 18, "T, y_T", 12, GREEN)
    # The input camera C, on the hemisphere (its radius is |p_TC - c|), looking at T.
    phi_c = -0.75
    Cx, Cy = P(r * math.sin(phi_c), d + r * math.cos(phi_c))
    s.rect(Cx - 14, Cy - 10, 28, 20, fill="#f4f4f4")
    s.text(Cx - 20, Cy - 16, "C (input camera)", 13, DARK, "end")
    zx, zy = tx - Cx, ty - Cy
    n = math.hypot(zx, zy)
    s.arrow(Cx, Cy, Cx + 70 * zx / n, Cy + 70 * zy / n, BLUE, "z_C", -40, 8)
    s.line(Cx, Cy, tx, ty, BLUE, 0.8, dash="3,3")
    rx, ry = P(r * math.sin(-0.25), d + r * math.cos(-0.25))
    s.dimension(cx, cy, rx, ry, "r = |p_TC - c|", offset=(-22, -60), anchor="end")
    # The virtual camera V at v = (0, phi), looking at c, and the approach.
    phi = phi_max
    Vx, Vy = P(r * math.sin(phi), d + r * math.cos(phi))
    s.rect(Vx - 14, Vy - 10, 28, 20, fill="#fff1e0", stroke=ORANGE)
    s.text(Vx + 20, Vy + 4, "V at c + r u(v)", 13, ORANGE)
    ux, uy = cx - Vx, cy - Vy
    n = math.hypot(ux, uy)
    s.arrow(Vx, Vy, Vx + 75 * ux / n, Vy + 75 * uy / n, BLUE, "z_V = -u(v)", 8, 6)
    s.line(Vx, Vy, cx, cy, ORANGE, 0.8, dash="3,3")
    s.line(cx, cy, cx, cy - r * scale * 0.55, GREY, 0.8, dash="2,3")
    rr = 70
    s.path(f"M {cx:.1f} {cy - rr:.1f} A {rr} {rr} 0 0 1 {cx + rr * math.sin(phi):.1f} "
           f"{cy - rr * math.cos(phi):.1f}", DARK, 1.2)
    s.text(cx + 10, cy - rr - 6, "phi", 13, DARK, italic=True)
    # The gripper approaches along -u(v): z_G parallel to z_V.
    gx, gy = P(0.08, 0.1)
    s.arrow(gx - 45 * ux / n, gy - 45 * uy / n, gx, gy, DARK, "approach z_G", 6, 4)

    # Top view: theta on the disk of directions.
    qx, qy, R = 710.0, 220.0, 90.0
    s.text(610, 70, "Top view (looking down z_T)", 14)
    s.circle(qx, qy, R, stroke=ORANGE, width=2)
    s.text(qx, qy + R + 22, "phi = phi_max", 12, ORANGE, "middle")
    s.arrow(qx, qy, qx + R + 22, qy, RED, "x_T", -6, 18)
    s.arrow(qx, qy, qx, qy - R - 22, GREEN, "y_T", 6, 6)
    theta = 0.9
    px_, py_ = qx + 0.75 * R * math.cos(theta), qy - 0.75 * R * math.sin(theta)
    s.line(qx, qy, px_, py_, DARK, 1.2)
    s.circle(px_, py_, 5, fill=ORANGE, stroke=ORANGE)
    s.text(px_ - 8, py_ - 8, "v = (theta, phi)", 12, DARK, "end")
    s.path(f"M {qx + 40:.1f} {qy:.1f} A 40 40 0 0 0 {qx + 40 * math.cos(theta):.1f} "
           f"{qy - 40 * math.sin(theta):.1f}", DARK, 1.2)
    s.text(qx + 44, qy - 14, "theta", 12, DARK, italic=True)
    s.text(610, 370, "radius: phi (0 at the centre)", 12)
    s.text(610, 388, "theta: from x_T toward y_T, [0, 2 pi)", 12)
    s.text(610, 406, "u(v) = (sin phi cos theta,", 12)
    s.text(610, 424, "        sin phi sin theta, cos phi)", 12)
    return s.render()


def gripper_figure():
    """The gripper frame G and the GripperConfig dimensions along x_G, y_G, z_G."""
    g = {k: cpp_default("gripper.h", k) for k in (
        "max_opening", "finger_width", "finger_thickness", "finger_length", "palm_width",
        "palm_depth", "palm_height", "pregrasp_distance")}
    s = Svg(900, 490)
    k = 1800.0  # px per metre
    s.text(20, 24, "Gripper frame G and GripperConfig (defaults of core/include/gads/core/gripper.h)", 14)

    def front(ox, oy):  # x_G to the right, z_G down (approach into the scene)
        half = g["max_opening"] / 2
        t, fl = g["finger_thickness"], g["finger_length"]
        pw, ph = g["palm_width"], g["palm_height"]
        X = lambda x: ox + x * k
        Z = lambda z: oy + z * k
        s.text(ox, 90, "front: x_G right, z_G down", 13, DARK, "middle")
        s.rect(X(-pw / 2), Z(-fl - ph), pw * k, ph * k, fill="#d8d8e8")
        s.text(ox, Z(-fl - ph / 2) + 4, "palm", 12, DARK, "middle")
        for side in (-1, 1):
            x_in = side * half
            x_out = side * (half + t)
            s.rect(X(min(x_in, x_out)), Z(-fl), t * k, fl * k, fill="#b8c8d8")
        # Pre-grasp: G this far back along -z_G, then the approach along +z_G.
        s.dimension(X(-pw / 2) - 26, Z(0), X(-pw / 2) - 26, Z(-g["pregrasp_distance"]),
                    f"pregrasp_distance {g['pregrasp_distance']:g}", offset=(-8, 0), anchor="end")
        s.text(X(-pw / 2) - 34, Z(-g["pregrasp_distance"] / 2) + 16, "(G at the pre-grasp pose", 11, GREY, "end")
        s.text(X(-pw / 2) - 34, Z(-g["pregrasp_distance"] / 2) + 30, "is this far back along -z_G)", 11, GREY, "end")
        s.dimension(X(-half), Z(0) + 30, X(half), Z(0) + 30, f"max_opening {g['max_opening']:g}",
                    offset=(-8, 18), anchor="end")
        s.dimension(X(half), Z(0) + 12, X(half + t), Z(0) + 12, "", offset=(0, 0))
        s.text(X(half + t) + 4, Z(0) + 16, f"finger_thickness {t:g}", 12, PURPLE)
        s.dimension(X(half + t) + 16, Z(0), X(half + t) + 16, Z(-fl), f"finger_length {fl:g}",
                    offset=(8, 4), anchor="start")
        s.dimension(X(-pw / 2), Z(-fl - ph) - 12, X(pw / 2), Z(-fl - ph) - 12, f"palm_width {pw:g}",
                    offset=(0, -6))
        s.dimension(X(pw / 2) + 16, Z(-fl), X(pw / 2) + 16, Z(-fl - ph), f"palm_height {ph:g}",
                    offset=(8, 4), anchor="start")
        s.circle(X(0), Z(0), 4, fill=DARK)
        s.arrow(X(0), Z(0), X(0) + 50, Z(0), RED, "x_G (closing)", -40, -10)
        s.arrow(X(0), Z(0), X(0), Z(0) + 60, BLUE, "z_G (approach)", 6, 20)
        s.text(X(0) - 8, Z(0) - 8, "G", 13, DARK, "end")

    def side(ox, oy):  # y_G to the right, z_G down
        fw, fl = g["finger_width"], g["finger_length"]
        pd, ph = g["palm_depth"], g["palm_height"]
        Y = lambda y: ox + y * k
        Z = lambda z: oy + z * k
        s.text(ox, 90, "side: y_G right, z_G down", 13, DARK, "middle")
        s.rect(Y(-pd / 2), Z(-fl - ph), pd * k, ph * k, fill="#d8d8e8")
        s.rect(Y(-fw / 2), Z(-fl), fw * k, fl * k, fill="#b8c8d8")
        s.dimension(Y(-fw / 2), Z(0) + 30, Y(fw / 2), Z(0) + 30, f"finger_width {fw:g}", offset=(0, 18))
        s.dimension(Y(-pd / 2), Z(-fl - ph) - 12, Y(pd / 2), Z(-fl - ph) - 12, f"palm_depth {pd:g}",
                    offset=(0, -6))
        s.circle(Y(0), Z(0), 4, fill=DARK)
        s.arrow(Y(0), Z(0), Y(0) + 60, Z(0), GREEN, "y_G = z_G x x_G", 2, -6)
        s.arrow(Y(0), Z(0), Y(0), Z(0) + 60, BLUE, "z_G", 6, 4)

    front(350, 330)
    side(720, 330)
    s.text(20, 450, "G: the grasp point, midway between the two fingertips (the tips of the inner pad faces);", 12)
    s.text(20, 468, "fingers at x_G = +-width/2 over z_G in [-finger_length, 0], the palm behind them; metres.", 12)
    return s.render()


def robot_figure():
    """The transforms between a robot and GADS: base/world, flange, TCP, camera, viewpoint."""
    s = Svg(900, 470)
    s.text(20, 24, "Connecting a robot: which transform comes from where", 14)
    nodes = {
        "W": (120, 220, "W: world = robot base", "the frame of X_WC"),
        "E": (450, 90, "E: flange", "end of the arm"),
        "C": (770, 90, "C: camera on the hand", "depth frames come from it"),
        "G": (450, 330, "G: gripper frame (TCP)", "grasp point, z_G = approach"),
        "V": (770, 330, "V: second-sight viewpoint", "where C must go"),
    }
    for x, y, title, sub in nodes.values():
        s.rect(x - 100, y - 26, 200, 52, fill="#f6f6f6")
        s.text(x, y - 4, title, 13, DARK, "middle")
        s.text(x, y + 14, sub, 11, GREY, "middle")

    def edge(a, b, label, color, at, dash=None, anchor="middle"):
        (x1, y1, *_), (x2, y2, *_) = nodes[a], nodes[b]
        dx, dy = x2 - x1, y2 - y1
        t = min(100 / abs(dx) if dx else 1e9, 26 / abs(dy) if dy else 1e9)
        s.line(x1 + dx * t, y1 + dy * t, x2 - dx * t, y2 - dy * t, color, 2, dash=dash, arrow=True)
        for i, part in enumerate(label.split("\n")):
            s.text(at[0], at[1] + 15 * i, part, 12, color, anchor)

    edge("W", "E", "X_WE: the robot's forward\nkinematics (joint angles)", DARK, (150, 120))
    edge("E", "C", "X_EC: hand-eye\ncalibration", BLUE, (610, 60))
    edge("E", "G", "X_EG: TCP offset\n(flange to G)", ORANGE, (460, 200), anchor="start")
    edge("W", "G", "X_WG: plan JSON grasp", RED, (205, 305))
    edge("W", "V", "X_WV: plan JSON viewpoint", PURPLE, (600, 250))
    edge("C", "V", "move: C onto V", GREY, (780, 210), dash="5,4", anchor="start")
    lines = [
        "Camera to the second-sight viewpoint:  command the flange to  X_WE = X_WV * X_EC^-1.",
        "Gripper to the grasp:  X_WE = X_WG * X_EG^-1;  pre-grasp: the same with X_WG * Translation(0, 0, -pregrasp_distance),",
        "then move along +z_G.   The camera pose sent with a frame:  X_WC = X_WE (at capture) * X_EC.",
    ]
    for i, line in enumerate(lines):
        s.text(20, 405 + 18 * i, line, 12)
    return s.render()


FIGURES = {
    "frames-hemisphere.svg": hemisphere_figure,
    "gripper.svg": gripper_figure,
    "robot-frames.svg": robot_figure,
}


def main(argv):
    check = "--check" in argv
    stale = []
    for name, draw in FIGURES.items():
        path = os.path.join(HERE, name)
        text = draw()
        if check:
            try:
                with open(path) as f:
                    if f.read() != text:
                        stale.append(name)
            except FileNotFoundError:
                stale.append(name)
        else:
            with open(path, "w") as f:
                f.write(text)
            print(f"wrote {path}")
    if stale:
        print("make_figures: stale (run python3 docs/figures/make_figures.py): " + ", ".join(stale))
        return 1
    if check:
        print(f"make_figures: {len(FIGURES)} figures up to date")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
