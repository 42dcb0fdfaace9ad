#!/usr/bin/env python3
"""Generates the shipped scenes (scenes/*.json) of kcontact.

Usage: make_scenes.py IRIT_EXAMPLES.json OUT_DIR
Writes raw JSON; pass each file through `kcontact validate RAW -o OUT` to get the canonical
layout (the CTest suite checks that every shipped scene validates and renders).

Exact data: coordinates that are not doubles are written as exact strings "p/q".
"""
import json
import sys
from fractions import Fraction as F


def num(q):
    """A Fraction as a JSON number when it is an integer or a dyadic double, else "p/q"."""
    q = F(q)
    if q.denominator == 1:
        return int(q)
    if float(q) == q:
        return float(q)
    return f"{q.numerator}/{q.denominator}"


def periodic_cubic(points):
    """IRIT kv_periodic: uniform knots, control polygon wrapped (n points -> n + 3)."""
    pts = [list(p) for p in points] + [list(p) for p in points[:3]]
    n = len(pts)
    return {"degree": 3, "knots": list(range(n + 4)), "points": pts, "closed": True}


def clamped(points, degree=3, closed=False):
    """IRIT kv_open: clamped ends, uniform interior knots."""
    n = len(points)
    interior = list(range(1, n - degree))
    end = n - degree
    knots = [0] * (degree + 1) + interior + [end] * (degree + 1)
    return {"degree": degree, "knots": knots, "points": [list(p) for p in points], "closed": closed}


def reverse_polygon(points):
    return list(reversed(points))


# The exact rational quadratic circle: four arcs between the rational points (+-3/5, +-4/5);
# the arcs through (+-1, 0) span 2 atan(4/3) with middle weight cos(atan(4/3)) = 3/5 and middle
# control point (+-5/3, 0); the others have weight 4/5 and (0, +-5/4). Knot spans 4 and 3 make
# the curve C^1 parametrically (w_Q |P - Q| / h is the same on both sides of every joint).
CIRCLE_POINTS = [(F(3, 5), F(-4, 5)), (F(5, 3), 0), (F(3, 5), F(4, 5)), (0, F(5, 4)), (F(-3, 5), F(4, 5)),
                 (F(-5, 3), 0), (F(-3, 5), F(-4, 5)), (0, F(-5, 4)), (F(3, 5), F(-4, 5))]
CIRCLE_WEIGHTS = [1, F(3, 5), 1, F(4, 5), 1, F(3, 5), 1, F(4, 5), 1]
CIRCLE_KNOTS = [0, 0, 0, 4, 4, 7, 7, 11, 11, 14, 14, 14]


def ellipse(a, b, cx=0, cy=0, clockwise=False):
    pts = [[num(cx + F(a) * x), num(cy + F(b) * y)] for x, y in CIRCLE_POINTS]
    w = list(CIRCLE_WEIGHTS)
    knots = list(CIRCLE_KNOTS)
    if clockwise:
        pts.reverse()
        w.reverse()
        knots = [14 - k for k in reversed(knots)]
    return {"degree": 2, "knots": knots, "points": pts, "weights": [num(x) for x in w], "closed": True}


def scene(robot, obstacles, description, start=None, goal=None):
    s = {"format": "kcontact-scene/1", "description": description, "robot": robot, "obstacles": obstacles}
    if start:
        s["start"] = dict(zip(["x", "y", "theta", "t"], start))
    if goal:
        s["goal"] = dict(zip(["x", "y", "theta", "t"], goal))
    return s


def irit_scenes(path):
    data = json.load(open(path))
    out = {}
    for k, ex in enumerate(data["examples"], start=1):
        r, o = ex["robot"], ex["obstacle"]
        desc = [f"IRIT 11 scripts/2contact.irt, example {k} (rigid 2-contact motion analysis, Elber and Kim 2014): "
                "cubic B-splines; the rigid robot is a parametric blend of one curve with itself, t_star 0",
                f"IRIT tolerances (step, subdivision, numeric): {ex['tolerances']}"]
        if r["periodic"]:
            rc = periodic_cubic(r["points"])
            desc.append("robot: periodic (uniform knots, control polygon wrapped), counter-clockwise as given")
        else:
            # Example 3: an open (clamped) robot whose ends nearly meet: (-0.33, 0.349) and (-0.33, 0.348),
            # end tangents (-0.117, 0.094) and (-0.118, 0.094). Closed C^1 exactly by moving the last point onto
            # the first and the second-to-last to 2 P0 - P1 (changes of 0.001).
            pts = [list(p) for p in r["points"]]
            p0, p1 = pts[0], pts[1]
            pts[-1] = list(p0)
            pts[-2] = [round(2 * p0[0] - p1[0], 12), round(2 * p0[1] - p1[1], 12)]
            rc = clamped(pts, closed=True)
            desc.append("robot: IRIT's curve is open (clamped) with ends 0.001 apart; closed here with C^1 continuity "
                        f"by setting the last control point to the first {p0} and the second-to-last to 2 P0 - P1 = "
                        f"{pts[-2]} (was {r['points'][-2]}); counter-clockwise as given")
        if o["periodic"]:
            oc = periodic_cubic(o["points"])
        else:
            oc = clamped(o["points"])
        desc.append("obstacle: " + ("periodic (closed)" if o["periodic"] else "open (clamped), solid on its left")
                    + ", orientation as given (no curve was flipped)")
        robot = {"kind": "parametric-blend", "curves": [rc, rc], "t_star": 0}
        out[f"irit-example-{k}"] = scene(robot, [oc], desc)
    return out


def dumbbell_wall():
    """Two rooms joined by a straight corridor of height 0.4 (|y| <= 0.2 for |x| <= 0.5), CW."""
    h = 0.2
    ccw = [(-3.2, -1.2), (-2.1, -1.2), (-1, -1.2), (-1, -0.6), (-1, -h), (-0.5, -h), (0, -h), (0.5, -h), (1, -h),
           (1, -0.6), (1, -1.2), (2.1, -1.2), (3.2, -1.2), (3.2, 0), (3.2, 1.2), (2.1, 1.2), (1, 1.2), (1, 0.6),
           (1, h), (0.5, h), (0, h), (-0.5, h), (-1, h), (-1, 0.6), (-1, 1.2), (-2.1, 1.2), (-3.2, 1.2), (-3.2, 0)]
    return periodic_cubic(reverse_polygon(ccw))


def deformable_corridor():
    c0 = ellipse(F(1, 2), F(3, 10))
    c1 = ellipse(F(7, 10), F(3, 25))
    robot = {"kind": "parametric-blend", "curves": [c0, c1], "t_star": [0, 1]}
    desc = ["A deformable robot in two rooms joined by a narrow corridor (height 0.4): an exact rational quadratic "
            "ellipse (semi-axes 0.5 x 0.3 at t = 0) blends into a thinner one (0.7 x 0.12 at t = 1). Rigid at t = 0 it "
            "cannot pass (its smallest width is 0.6); at t = 1 it can.",
            "The wall is one closed clockwise cubic B-spline (solid outside)."]
    return scene(robot, [dumbbell_wall()], desc, start=[-2.2, 0, 0, 0], goal=[2.2, 0.3, 1.5707963267948966, 0])


def implicit_blend():
    # P1: ellipse x^2 + 4 y^2 - 9/25 (semi-axes 0.6, 0.3). P2 = 10 ((x-2/5)^2 + y^2 - 9/100)((x+2/5)^2 + y^2 - 9/100):
    # two disjoint discs of radius 0.3 around (+-0.4, 0) (negative inside exactly one of them).
    p1 = {"monomials": [[2, 0, 1], [0, 2, 4], [0, 0, "-9/25"]]}
    p2 = {"monomials": [[4, 0, 10], [2, 2, 20], [0, 4, 10], [2, 0, -5], [0, 2, "7/5"], [0, 0, "49/1000"]]}
    robot = {"kind": "implicit-blend", "polys": [p1, p2], "box": [-1, "-3/5", 1, "3/5"], "t_star": 0.5}
    obstacles = [ellipse(F(1, 2), F(1, 2), 0, F(3, 2)), ellipse(F(1, 2), F(1, 2), 0, F(-3, 2)),
                 ellipse(F(3, 10), F(3, 10), F(5, 2), F(7, 10))]
    desc = ["An implicit-blend robot that changes topology (paper, Fig. 2): the ellipse x^2 + 4 y^2 = 0.36 at t = 0 "
            "splits into two discs of radius 0.3 at t = 1; obstacles are exact rational quadratic circles."]
    return scene(robot, obstacles, desc, start=[-2, 0, 0, 0], goal=[2, -0.5, 0.5, 1])


def parametric_surface():
    import math
    # u: periodic cubic (8 points wrapped to 11, knots 0..14); t: one quadratic Bezier span on [0, 1].
    def ring(radii_x, radii_y, dent=0.0):
        pts = []
        for i in range(8):
            a = 2 * math.pi * i / 8
            x, y = radii_x * math.cos(a), radii_y * math.sin(a)
            if i == 2:
                y -= dent
            pts.append([round(x, 6), round(y, 6)])
        return pts + pts[:3]
    cols = [ring(0.45, 0.45), ring(0.55, 0.4, dent=0.3), ring(0.7, 0.22)]
    points = [[cols[j][i] for j in range(3)] for i in range(11)]
    surface = {"degree": [3, 2], "knots": [list(range(15)), [0, 0, 0, 1, 1, 1]], "points": points}
    robot = {"kind": "parametric-surface", "surface": surface, "t_star": [0, 0.5]}
    floor = clamped([(3, -0.5), (1.5, -0.9), (0.5, -0.4), (-0.5, -0.4), (-1.5, -0.9), (-3, -0.5)], degree=2)
    ceiling = clamped([(-3, 0.9), (-1.5, 1.2), (-0.5, 0.55), (0.5, 0.55), (1.5, 1.2), (3, 0.9)], degree=2)
    desc = ["A parametric-surface robot S(u, t) (cubic periodic in u, quadratic in t): a disc at t = 0 that dents "
            "on top at t = 1/2 and flattens into a long thin shape at t = 1, between an open floor and ceiling "
            "(each solid on its left: the floor runs right to left, the ceiling left to right)."]
    return scene(robot, [floor, ceiling], desc, start=[-2.2, 0.1, 0, 0], goal=[2.2, 0.1, 0, 1])


def implicit_volume():
    # V = x^2 + y^2 + 8 t y^2 - 1/4 + t x^3 / 2: a disc of radius 0.5 at t = 0 squeezed into an egg at t = 1.
    poly = {"monomials": [[2, 0, 0, 1], [0, 2, 0, 1], [0, 2, 1, 8], [0, 0, 0, "-1/4"], [3, 0, 1, "1/2"]]}
    robot = {"kind": "implicit-volume", "poly": poly, "box": ["-3/4", "-3/4", "3/4", "3/4"], "t_star": [0, 0.5]}
    obstacles = [ellipse(2, F(3, 2), clockwise=True), ellipse(F(1, 4), F(1, 4), F(1, 2), F(1, 2)),
                 ellipse(F(1, 5), F(1, 5), F(-3, 4), F(-3, 5))]
    desc = ["An implicit-volume robot V(x, y, t) = x^2 + (1 + 8t) y^2 - 1/4 + t x^3 / 2 (a disc at t = 0 squeezed "
            "into an egg at t = 1) inside an elliptic wall (clockwise: solid outside) with two round blobs."]
    return scene(robot, obstacles, desc, start=[-1.1, 0.3, 0, 0], goal=[1.2, -0.2, 0.8, 1])


def main():
    src, out_dir = sys.argv[1], sys.argv[2]
    scenes = irit_scenes(src)
    scenes["deformable-corridor"] = deformable_corridor()
    scenes["implicit-blend-split"] = implicit_blend()
    scenes["parametric-surface-channel"] = parametric_surface()
    scenes["implicit-volume-room"] = implicit_volume()
    for name, s in scenes.items():
        with open(f"{out_dir}/{name}.json", "w") as f:
            json.dump(s, f, indent=1)
            f.write("\n")


if __name__ == "__main__":
    main()
