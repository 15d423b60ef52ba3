#!/usr/bin/env python3
"""Mutation campaign of every eyeinhand subcommand.

Makes valid inputs with the CLI itself (render -> detect -> calibrate, zeros -> IDENTIFY.json, the
report's camera/pose/target; DATA.json from fuzz/corpus, X.json by handeye; two unsynchronised pose
streams of a simulated hand-eye, checked by handeye's csv mode), then runs each
subcommand on mutated copies of its input files and on extreme option values, and classifies every
run:

  ok        exit 0, 2 or 3, at most one line on stderr, and on exit 0 no nan/inf in stdout
  crash     killed by a signal, or exit 1 (internal error), or any sanitizer report on stderr
  hang      no exit within --timeout seconds
  bad-exit  another exit code, or several lines on stderr
  nan       exit 0 with nan/inf in stdout or in a written JSON file
  lost      an input file changed

Usage: scripts/mutate_cli.py --cli build/bin/eyeinhand [--runs N] [--seed S] [--timeout T] [--keep DIR]
Prints one line per finding and a summary table; exit 1 when anything but `ok` occurred.
"""
import argparse
import json
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile

NUMBER = re.compile(rb"-?\d+(\.\d+)?([eE][-+]?\d+)?")
EXTREME_NUMBERS = [b"0", b"-0", b"1e308", b"-1e308", b"1e-308", b"1e400", b"NaN", b"-1", b"1e19", b"2147483648",
                   b"4294967297", b"0.001", b"1e-300", b"32768", b"\"1.5\"", b"null", b"true", b"[]", b"{}"]


def mutate(data: bytes, rng: random.Random) -> bytes:
    kind = rng.randrange(9)
    b = bytearray(data)
    if kind == 0 and b:  # byte flips
        for _ in range(rng.randint(1, 8)):
            i = rng.randrange(len(b))
            b[i] ^= 1 << rng.randrange(8)
        return bytes(b)
    if kind == 1 and b:  # truncation
        return bytes(b[: rng.randrange(len(b))])
    if kind in (2, 3):  # a number replaced by an extreme value
        spans = [m.span() for m in NUMBER.finditer(data)]
        if spans:
            for _ in range(rng.randint(1, 3)):
                s, e = rng.choice(spans)
                data = data[:s] + rng.choice(EXTREME_NUMBERS) + data[e:]
                spans = [m.span() for m in NUMBER.finditer(data)]
                if not spans:
                    break
        return data
    try:
        j = json.loads(data)
    except Exception:
        return data + b"\0garbage"
    if kind == 4:  # a duplicate or misspelt key
        text = data.decode("utf-8", "replace")
        keys = re.findall(r'"([A-Za-z_0-9]+)":', text)
        if keys:
            k = rng.choice(keys)
            new = rng.choice([k.upper(), k + "_", k[:-1] if len(k) > 1 else k + "x"])
            if rng.random() < 0.5:
                text = text.replace('"%s":' % k, '"%s": 1, "%s":' % (k, k), 1)
            else:
                text = text.replace('"%s":' % k, '"%s":' % new, 1)
        return text.encode()
    if kind == 5:  # deep nesting
        depth = rng.choice([100, 10000, 200000])
        return b"[" * depth + b"]" * depth
    if kind == 6:  # a huge array somewhere
        def grow(x):
            if isinstance(x, list) and x:
                return x * rng.choice([100, 1000])
            if isinstance(x, dict):
                k = rng.choice(list(x)) if x else None
                if k is not None:
                    x[k] = grow(x[k])
            return x
        return json.dumps(grow(j)).encode()
    if kind == 7:  # a wrong type
        def wrong(x):
            if isinstance(x, dict) and x:
                k = rng.choice(list(x))
                x[k] = rng.choice([None, "x", True, [], {}, 1e308, -1]) if rng.random() < 0.4 else wrong(x[k])
            elif isinstance(x, list) and x:
                i = rng.randrange(len(x))
                x[i] = wrong(x[i])
            return x
        return json.dumps(wrong(j)).encode()
    return data.replace(b"}", b"}\0", 1)  # NUL byte


def run(cli, args, timeout, cwd):
    try:
        p = subprocess.run([cli] + args, cwd=cwd, capture_output=True, timeout=timeout, stdin=subprocess.DEVNULL)
        return p.returncode, p.stdout, p.stderr
    except subprocess.TimeoutExpired:
        return None, b"", b""


def qmul(a, b):
    """Hamilton product of quaternions (x, y, z, w)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)


def qrot(q, v):
    x, y, z, _ = qmul(qmul(q, (v[0], v[1], v[2], 0.0)), (-q[0], -q[1], -q[2], q[3]))
    return (x, y, z)


def qexp(r):
    import math
    th = math.sqrt(sum(c * c for c in r))
    s = math.sin(th / 2) / th if th > 1e-12 else 0.5
    return (r[0] * s, r[1] * s, r[2] * s, math.cos(th / 2))


def compose(a, b):
    """(q, t) of a * b."""
    return qmul(a[0], b[0]), tuple(x + y for x, y in zip(qrot(a[0], b[1]), a[1]))


def inverse(a):
    q = (-a[0][0], -a[0][1], -a[0][2], a[0][3])
    return q, tuple(-c for c in qrot(q, a[1]))


def write_streams(robot_csv, camera_csv):
    """A robot stream at 100 Hz and a camera stream (the camera's pose in the target) at 30 Hz whose
    clock reads 0.05 s late, over 20 s, for a rigid hand-eye: `handeye --poses-format csv`'s input."""
    import math
    wrist_from_cam = (qexp((0.1, -0.2, 0.3)), (10.0, 20.0, 30.0))
    base_from_object = (qexp((0.0, 0.0, 0.5)), (700.0, 0.0, 0.0))

    def base_from_wrist(t):
        w = (0.5 * math.sin(0.7 * t), 0.4 * math.cos(1.1 * t), 0.3 * math.sin(0.4 * t + 1.0))
        return qexp(w), (500 + 100 * math.sin(0.5 * t), 50 * math.cos(0.3 * t), 400 + 20 * math.sin(t))

    with open(robot_csv, "w") as f:
        f.write("# t, x, y, z, qx, qy, qz, qw\n")
        for k in range(2000):
            q, t = base_from_wrist(0.01 * k)
            f.write(", ".join("%.9g" % v for v in (0.01 * k, *t, *q)) + "\n")
    with open(camera_csv, "w") as f:
        for k in range(1, 590):
            t = k / 30.0
            q, p = compose(inverse(base_from_object), compose(base_from_wrist(t), wrist_from_cam))
            f.write(", ".join("%.9g" % v for v in (t - 0.05, *p, *q)) + "\n")


def classify(code, out, err, outputs):
    if code is None:
        return "hang"
    if code < 0 or code == 1 or b"Sanitizer" in err or b"runtime error" in err:
        return "crash"
    if code not in (0, 2, 3) or err.count(b"\n") > 1:
        return "bad-exit"
    if code == 0:
        bad = re.compile(rb"\b(nan|inf|-nan|-inf)\b", re.I)
        if bad.search(out):
            return "nan"
        for o in outputs:
            if os.path.isfile(o) and o.endswith(".json") and bad.search(open(o, "rb").read()):
                return "nan"
    return "ok"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cli", default="build/bin/eyeinhand")
    ap.add_argument("--runs", type=int, default=300, help="mutated runs per subcommand")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--keep", help="copy the inputs of every finding here")
    a = ap.parse_args()
    cli = os.path.abspath(a.cli)
    rng = random.Random(a.seed)
    work = tempfile.mkdtemp(prefix="eyeinhand_mutate_")
    w = lambda n: os.path.join(work, n)
    open(w("cam.json"), "w").write(
        '{"model": "rr0994", "fx": 400, "fy": 500, "cx": 121, "cy": 141, "kd": 0, "image_size": [256, 256]}')
    open(w("cam_cv.json"), "w").write('{"model": "opencv", "fx": 400, "fy": 500, "cx": 121, "cy": 141, "k1": -0.1, '
                                      '"k2": 0.01, "p1": 0, "p2": 0, "k3": 0, "image_size": [256, 256]}')
    open(w("pose.json"), "w").write('{"rotation_vector_deg": [14.912, 16.920, 31.362], "translation": [-100, -120, 500]}')
    open(w("target.json"), "w").write('{"rows": 6, "cols": 8, "pitch": 32, "radius": 8, "origin": [0, 0], '
                                      '"stage_z": [0, 50, 100, 150, 200], "units": "mm"}')
    setup = [["render", "--camera", w("cam.json"), "--pose", w("pose.json"), "--stage", str(s), "--out", w("s%d.png" % s)]
             for s in range(5)]
    setup += [["detect"] + [w("s%d.png" % s) for s in range(5)] + ["--stages", "0,1,2,3,4", "--merge", "r", "--out",
                                                                   w("obs.json")],
              ["calibrate", w("obs.json"), "--out", w("result.json")],
              ["zeros", "--simulate", "--configurations", "10", "--write-identify-data", w("ident.json")]]
    for s in setup:
        code, _, err = run(cli, s, 600, work)
        if code != 0:
            sys.exit("setup failed: %s: %s" % (" ".join(s), err.decode()))
    # Hand-eye inputs: a simulated DATA.json of the repository's seed corpus and the X.json handeye makes.
    here = os.path.dirname(os.path.abspath(__file__))
    shutil.copy(os.path.join(here, "..", "fuzz", "corpus", "handeye_data", "poses.json"), w("data.json"))
    code, _, _ = run(cli, ["handeye", w("data.json"), "--method", "tsai", "--out", w("x.json")], 600, work)
    if code != 0:
        shutil.copy(os.path.join(here, "..", "fuzz", "corpus", "handeye_result", "x.json"), w("x.json"))
    robot = json.load(open(w("ident.json")))["robot"]
    json.dump(robot, open(w("robot.json"), "w"))
    shutil.copy(os.path.join(here, "..", "tests", "data", "panda_on_rail.urdf"), w("robot.urdf"))
    write_streams(w("robot.csv"), w("camera.csv"))
    streams = ["handeye", "--poses-format", "csv", "--robot-poses", w("robot.csv"), "--camera-poses",
               w("camera.csv"), "--method", "park"]
    code, _, err = run(cli, streams, 600, work)
    if code != 0:
        sys.exit("setup failed: %s: %s" % (" ".join(streams), err.decode()))
    # subcommand -> (argument template with {NAME} for mutated files, the files mutated)
    cases = {
        "calibrate": (["calibrate", "{obs.json}", "--out", "OUT.json"], ["obs.json"]),
        "calibrate-opencv": (["calibrate", "{obs.json}", "--model", "opencv", "--out", "OUT.json"], ["obs.json"]),
        "calibrate-rational": (["calibrate", "{obs.json}", "--model", "opencv-rational", "--out", "OUT.json"],
                               ["obs.json"]),
        "calibrate-fisheye": (["calibrate", "{obs.json}", "--model", "fisheye", "--out", "OUT.json"], ["obs.json"]),
        "pose": (["pose", "--camera", "{cam_cv.json}", "{obs.json}", "--out", "OUT.json"], ["cam_cv.json", "obs.json"]),
        "render": (["render", "--camera", "{cam.json}", "--pose", "{pose.json}", "--target", "{target.json}",
                    "--out", "OUT.png"], ["cam.json", "pose.json", "target.json"]),
        "detect": (["detect", "{s0.png}", "--target", "{target.json}", "--out", "OUT.json"], ["s0.png", "target.json"]),
        "handeye": (["handeye", "{data.json}", "--out", "OUT.json"], ["data.json"]),
        "validate": (["validate", "{data.json}", "--handeye", "{x.json}", "--out", "OUT.json"], ["data.json", "x.json"]),
        "handeye-eye-to-hand": (["handeye", "{data.json}", "--mount", "eye-to-hand", "--robot-rotation-model",
                                 "vertical", "--out", "OUT.json"], ["data.json"]),
        "handeye-streams": (["handeye", "--poses-format", "csv", "--robot-poses", "{robot.csv}", "--camera-poses",
                             "{camera.csv}", "--method", "park", "--out", "OUT.json"], ["robot.csv", "camera.csv"]),
        "identify": (["identify", "{ident.json}", "--out", "OUT.json"], ["ident.json"]),
        "robot-ik": (["robot", "ik", "--robot", "{robot.json}", "--pose", "500,0,800,10,20,30"], ["robot.json"]),
        "robot-fk": (["robot", "fk", "--robot", "{robot.json}", "--joints-deg", "10,20,30,40,50,60"], ["robot.json"]),
        "robot-fk-urdf": (["robot", "fk", "--robot", "{robot.urdf}", "--base-link", "world", "--tip-link",
                           "panda_hand_tcp", "--joints-deg", "1,10,20,30,-40,50,60,70"], ["robot.urdf"]),
        "diff": (["diff", "{result.json}", "{cam_cv.json}", "--out", "OUT.json"], ["result.json", "cam_cv.json"]),
        "report": (["report", "{result.json}", "{x.json}", "--out", "OUT.html"], ["result.json", "x.json"]),
    }
    option_cases = [
        ["zeros", "--simulate", "--configurations", "10", "--noise", "{X}"],
        ["simulate", "--table", "3.3", "--trials", "3", "--pitch", "{X}"],
        ["render", "--camera", w("cam.json"), "--pose", w("pose.json"), "--width", "{X}", "--height", "{X}", "--out", "OUT.png"],
        ["render", "--camera", w("cam.json"), "--pose", w("pose.json"), "--blur", "{X}", "--out", "OUT.png"],
        ["robot", "ik", "--pose", "500,0,800,0,{X},0"],
        ["robot", "fk", "--joints-deg", "{X},0,0,0,0,0"],
        ["demo", "--quiet", "--poses", "{X}"],
        ["handeye", "--poses-format", "csv", "--robot-poses", w("robot.csv"), "--camera-poses", w("camera.csv"),
         "--time-offset", "{X}", "--out", "OUT.json"],
        ["handeye", "--poses-format", "csv", "--robot-poses", w("robot.csv"), "--camera-poses", w("camera.csv"),
         "--max-gap", "{X}", "--out", "OUT.json"],
    ]
    option_values = ["0", "-1", "1e-300", "1e308", "nan", "inf", "32768", "0.001", "1e19", "7", "100000"]
    counts = {}
    findings = []
    for name, (template, files) in cases.items():
        for i in range(a.runs):
            d = os.path.join(work, "run")
            shutil.rmtree(d, ignore_errors=True)
            os.makedirs(d)
            args = []
            for t in template:
                m = re.fullmatch(r"\{(.+)\}", t)
                args.append(os.path.join(d, m.group(1)) if m else t)
            target = rng.choice(files)
            for f in files:
                data = open(w(f), "rb").read()
                open(os.path.join(d, f), "wb").write(mutate(data, rng) if f == target else data)
            before = {f: open(os.path.join(d, f), "rb").read() for f in files}
            code, out, err = run(cli, args, a.timeout, d)
            c = classify(code, out, err, [os.path.join(d, "OUT.json")])
            if any(open(os.path.join(d, f), "rb").read() != before[f] for f in files):
                c = "lost"
            counts.setdefault(name, {}).setdefault(c, 0)
            counts[name][c] += 1
            if c != "ok":
                findings.append((name, c, code, err.decode("utf-8", "replace").strip()[:200]))
                print("%-16s %-8s exit %s: %s" % findings[-1], flush=True)
                if a.keep:
                    dst = os.path.join(a.keep, "%s_%d" % (name, i))
                    shutil.copytree(d, dst)
    for template in option_cases:
        name = "opt:" + template[0] + ":" + next(t for t in template if t.startswith("--") and "{X}" in
                                                  template[template.index(t) + 1])
        for v in option_values:
            d = os.path.join(work, "run")
            shutil.rmtree(d, ignore_errors=True)
            os.makedirs(d)
            args = [t.replace("{X}", v) for t in template]
            code, out, err = run(cli, args, a.timeout, d)
            c = classify(code, out, err, [os.path.join(d, "OUT.json")])
            counts.setdefault(name, {}).setdefault(c, 0)
            counts[name][c] += 1
            if c != "ok":
                findings.append((name, c, code, err.decode("utf-8", "replace").strip()[:200]))
                print("%-16s %-8s exit %s: %s (value %s)" % (findings[-1] + (v,)), flush=True)
    kinds = ["ok", "crash", "hang", "bad-exit", "nan", "lost"]
    print("\n%-36s " % "subcommand" + " ".join("%8s" % k for k in kinds))
    total = {k: 0 for k in kinds}
    for name, c in counts.items():
        print("%-36s " % name + " ".join("%8d" % c.get(k, 0) for k in kinds))
        for k in kinds:
            total[k] += c.get(k, 0)
    print("%-36s " % "total" + " ".join("%8d" % total[k] for k in kinds))
    shutil.rmtree(work, ignore_errors=True)
    sys.exit(1 if findings else 0)


if __name__ == "__main__":
    main()
