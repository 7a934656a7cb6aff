#!/usr/bin/env python3
"""Iterations of sturdy (and optionally IPOPT) from starts moved at the level of rounding.

An interior-point method's iteration count can depend on rounding: a different order of
summation, or a start moved by 1e-12, can send the line search or the barrier update another
way. One run shows one draw. This script solves a task COUNT times with the value of one joint
of its guess (every `"JOINT": VALUE` of the task's `guess`) moved by k * STEP, k = 0..COUNT-1,
and prints the iterations of every stage per run; with --ipopt it also solves each run's
exported NLP of one stage (`sturdy solve --export-nlp`) with CasADi + IPOPT (casadi_ipopt.py), so that
both solvers see the same problems.

    cargo build --release
    python3 crates/sturdy-transcription/benches/perturbed_starts.py tasks/walk_2m_5steps.ron base_z
    python3 crates/sturdy-transcription/benches/perturbed_starts.py tasks/stand_shift_robust.ron \
        base_z --stage robust --python target/casadi-venv/bin/python \
        --ipopt '{"print_level":0,"bound_push":1e-6,"bound_frac":1e-6,"mu_strategy":"adaptive","mu_oracle":"probing","mu_init":1.0,"constr_mult_init_max":0}'
"""
import argparse
import glob
import json
import os
import re
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("task")
    ap.add_argument("joint", help="the guess's joint whose value is moved")
    ap.add_argument("--count", type=int, default=12)
    ap.add_argument("--step", type=float, default=1e-12)
    ap.add_argument("--sturdy", default="target/release/sturdy")
    ap.add_argument("--ipopt", help="IPOPT options (JSON): also solve each run's exported NLP")
    ap.add_argument("--stage", default="trajectory", help="the stage whose NLP IPOPT solves")
    ap.add_argument("--python", default=sys.executable, help="a Python with casadi")
    args = ap.parse_args()

    task_dir = os.path.dirname(os.path.abspath(args.task))
    text = open(args.task).read()
    # The copies live elsewhere: the robot's path, relative to the task file, made absolute.
    text = re.sub(
        r'urdf:\s*"([^"]+)"',
        lambda m: 'urdf: "%s"' % os.path.normpath(os.path.join(task_dir, m.group(1))),
        text,
    )
    pattern = re.compile(r'("%s":\s*)(-?[0-9.]+(?:e-?[0-9]+)?)' % re.escape(args.joint))
    if not pattern.search(text):
        sys.exit("%s: no \"%s\": VALUE in the task" % (args.task, args.joint))
    counts = {"sturdy": [], "ipopt": []}
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.count):
            moved = pattern.sub(lambda m: m.group(1) + repr(float(m.group(2)) + k * args.step), text)
            task = os.path.join(tmp, "run%d.ron" % k)
            open(task, "w").write(moved)
            export = os.path.join(tmp, "export%d" % k)
            os.makedirs(export)
            command = [args.sturdy, "solve", task, "--no-plots", "--out", os.path.join(tmp, "out%d" % k)]
            if args.ipopt:
                command += ["--export-nlp", export]
            out = subprocess.run(command, capture_output=True, text=True).stdout
            stages = re.findall(r"\[(\w[\w-]*)\]: (\w+) after (\d+) iterations", out)
            line = "k=%2d sturdy %s" % (k, " + ".join("%s %s (%s)" % (n, i, s) for n, s, i in stages))
            counts["sturdy"].append([int(i) for _, _, i in stages])
            if args.ipopt:
                nlp = glob.glob(os.path.join(export, "*_%s.nlp.json" % args.stage))
                if nlp:
                    r = subprocess.run(
                        [args.python, os.path.join(HERE, "casadi_ipopt.py"), nlp[0], args.ipopt],
                        capture_output=True, text=True,
                    ).stdout.strip().splitlines()
                    m = re.search(r"(\w+) after (\d+) iterations", r[-1] if r else "")
                    if m:
                        counts["ipopt"].append(int(m.group(2)))
                        line += "; IPOPT %s stage %s (%s)" % (args.stage, m.group(2), m.group(1))
            print(line, flush=True)
    print(json.dumps(counts))


if __name__ == "__main__":
    main()
