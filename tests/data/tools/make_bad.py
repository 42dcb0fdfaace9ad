#!/usr/bin/env python3
"""Generates the test fixtures: tests/data/good/*.json (small valid scenes and a curve) and
tests/data/bad/*.json (one defect each, mutations of the good ones).
Usage: make_bad.py DATA_DIR (i.e. tests/data). tests/scene_test.cpp lists, per bad file, the JSON
path and the words its error message must contain."""
import copy
import json
import sys

SQUARE = [[-0.3, -0.2], [0, -0.25], [0.3, -0.2], [0.35, 0], [0.3, 0.2], [0, 0.25], [-0.3, 0.2], [-0.35, 0]]


def periodic(points):
    pts = points + points[:3]
    return {"degree": 3, "knots": list(range(len(pts) + 4)), "points": pts, "closed": True}


BASE = {
    "format": "kcontact-scene/1",
    "robot": {"kind": "parametric-blend", "curves": [periodic(SQUARE), periodic(SQUARE)], "t_star": 0},
    "obstacles": [{"degree": 3, "knots": [0, 0, 0, 0, 1, 2, 2, 2, 2],
                   "points": [[-2, -1], [-1, -1.2], [0, -0.8], [1, -1.2], [2, -1]], "closed": False}],
    "start": {"x": -1, "y": 0, "theta": 0, "t": 0},
}

IMPLICIT = {
    "format": "kcontact-scene/1",
    "robot": {"kind": "implicit-blend", "t_star": 0.5, "box": [-1, -1, 1, 1],
              "polys": [{"monomials": [[2, 0, 1], [0, 2, 1], [0, 0, "-1/4"]]},
                        {"monomials": [[2, 0, 1], [0, 2, 4], [0, 0, "-1/4"]]}]},
    "obstacles": [],
}


SURFACE = {
    "format": "kcontact-scene/1",
    "robot": {"kind": "parametric-surface", "t_star": 0,
              "surface": {"degree": [3, 1], "knots": [list(range(15)), [0, 0, 1, 1]],
                          "points": [[p, [1.5 * p[0], 1.5 * p[1]]] for p in SQUARE + SQUARE[:3]]}},
    "obstacles": [],
}

# The exact rational quadratic unit circle (see scenes/ and tests/data/tools/make_scenes.py).
CIRCLE = {"degree": 2, "knots": [0, 0, 0, 4, 4, 7, 7, 11, 11, 14, 14, 14],
          "points": [["3/5", "-4/5"], ["5/3", 0], ["3/5", "4/5"], [0, "5/4"], ["-3/5", "4/5"], ["-5/3", 0],
                     ["-3/5", "-4/5"], [0, "-5/4"], ["3/5", "-4/5"]],
          "weights": [1, "3/5", 1, "4/5", 1, "3/5", 1, "4/5", 1], "closed": True}


def mutate(base, fn):
    s = copy.deepcopy(base)
    fn(s)
    return s


def setp(path, value):
    def f(s):
        o = s
        for k in path[:-1]:
            o = o[k]
        o[path[-1]] = value
    return f


def delp(path):
    def f(s):
        o = s
        for k in path[:-1]:
            o = o[k]
        del o[path[-1]]
    return f


def main():
    data = sys.argv[1]
    for name, obj in {"small": BASE, "small_implicit": IMPLICIT, "small_surface": SURFACE,
                      "circle_curve": CIRCLE}.items():
        with open(f"{data}/good/{name}.json", "w") as f:
            json.dump(obj, f, indent=1)
            f.write("\n")
    out = f"{data}/bad"
    cases = {
        "nonmonotone_knots": mutate(BASE, setp(["robot", "curves", 0, "knots", 5], 3)),
        "knot_count": mutate(BASE, lambda s: s["robot"]["curves"][1]["knots"].pop()),
        "zero_weight": mutate(BASE, setp(["obstacles", 0, "weights"], [1, 1, 0, 1, 1])),
        "negative_weight": mutate(BASE, setp(["obstacles", 0, "weights"], [1, -0.5, 1, 1, 1])),
        "wrong_type": mutate(BASE, setp(["robot", "curves", 0, "degree"], "3")),
        "missing_field": mutate(BASE, delp(["robot", "curves", 1, "points"])),
        "unknown_format": mutate(BASE, setp(["format"], "kcontact-scene/2")),
        "unknown_kind": mutate(BASE, setp(["robot", "kind"], "rigid")),
        "nan_string": mutate(BASE, setp(["obstacles", 0, "points", 2, 1], "NaN")),
        "inf_string": mutate(BASE, setp(["robot", "curves", 0, "knots", 2], "-Infinity")),
        "huge_coordinate": mutate(BASE, setp(["obstacles", 0, "points", 1, 0], 1e200)),
        "degree_one": mutate(BASE, setp(["obstacles", 0], {"degree": 1, "knots": [0, 0, 1, 2, 2],
                                                             "points": [[0, 0], [1, 0], [1, 1]]})),
        "kink": mutate(BASE, setp(["obstacles", 0], {"degree": 2, "knots": [0, 0, 0, 1, 1, 2, 2, 2],
                                                       "points": [[0, 0], [1, 0], [2, 0], [2, 1], [2, 2]]})),
        "open_marked_closed": mutate(BASE, setp(["obstacles", 0, "closed"], True)),
        "robot_open": mutate(BASE, setp(["robot", "curves", 0, "closed"], False)),
        "clockwise_robot": mutate(BASE, setp(["robot", "curves", 1], periodic(list(reversed(SQUARE))))),
        "t_star_range": mutate(BASE, setp(["robot", "t_star"], [0, 1.5])),
        "t_star_empty": mutate(BASE, setp(["robot", "t_star"], [])),
        "start_t_range": mutate(BASE, setp(["start", "t"], 2)),
        "negative_exponent": mutate(IMPLICIT, setp(["robot", "polys", 1, "monomials", 0, 0], -2)),
        "box_inverted": mutate(IMPLICIT, setp(["robot", "box"], [1, -1, -1, 1])),
        "box_not_bounding": mutate(IMPLICIT, setp(["robot", "box"], [-0.4, -0.1, 0.4, 0.1])),
        "robot_empty": mutate(IMPLICIT, setp(["robot", "polys", 0, "monomials", 2, 2], "1/4")),
    }
    for name, s in cases.items():
        with open(f"{out}/{name}.json", "w") as f:
            json.dump(s, f, indent=1)
            f.write("\n")
    with open(f"{out}/malformed.json", "w") as f:
        f.write('{"format": "kcontact-scene/1",\n "robot": {"kind": "parametric-blend", "t_star": 0,,}\n}\n')
    with open(f"{out}/nan_literal.json", "w") as f:
        f.write('{"format": "kcontact-scene/1", "robot": {"kind": "parametric-blend", "t_star": NaN}}\n')
    with open(f"{out}/overflow_literal.json", "w") as f:
        f.write('{"format": "kcontact-scene/1",\n "robot": {"kind": "parametric-blend", "t_star": 1e400}}\n')


if __name__ == "__main__":
    main()
