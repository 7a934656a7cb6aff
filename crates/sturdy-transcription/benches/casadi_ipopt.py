#!/usr/bin/env python3
"""Solves an NLP exported by `sturdy check TASK.ron --export nlp.json` with CasADi + IPOPT
(MUMPS), rebuilding every term from its expression graph: the very NLP sturdy solves, so that
IPOPT serves as an oracle (same optimum?) and as the benchmark anchor (iterations, time).

    python3 -m venv target/casadi-venv && target/casadi-venv/bin/pip install casadi==3.8.2
    cargo run --release -- check tasks/stand_shift.ron --export target/stand_shift.nlp.json
    target/casadi-venv/bin/python crates/sturdy-transcription/benches/casadi_ipopt.py target/stand_shift.nlp.json

An optional second argument is a JSON object of IPOPT options. Prints IPOPT's log, then one
summary line: status, iterations, objective, set-up and solve time.
"""
import json
import re
import sys
import time

import casadi as ca
import numpy as np


def num(x, inf):
    return inf if x is None else x


def term_function(t):
    x = ca.SX.sym("x", t["n_in"])
    p = ca.SX.sym("p", t["n_params"])
    nodes = []
    for node in t["nodes"]:
        kind = node[0]
        if kind == "input":
            v = x[node[1]]
        elif kind == "param":
            v = p[node[1]]
        elif kind == "const":
            v = ca.SX(num(node[1], float("nan")))
        elif kind in ("add", "sub", "mul", "div", "atan2"):
            a, b = nodes[node[1]], nodes[node[2]]
            v = {"add": a + b, "sub": a - b, "mul": a * b, "div": a / b, "atan2": ca.atan2(a, b)}[kind]
        elif kind == "neg":
            v = -nodes[node[1]]
        elif kind == "powi":
            v = nodes[node[1]] ** node[2]
        else:
            v = getattr(ca, kind)(nodes[node[1]])
        nodes.append(v)
    out = ca.vertcat(*[nodes[o] for o in t["outputs"]])
    # CasADi's function names are identifiers: "q_defect[l_heel.x]" becomes "q_defect_l_heel_x".
    name = re.sub(r"_+", "_", re.sub(r"[^A-Za-z0-9]", "_", t["name"])).strip("_")
    return ca.Function(name, [x, p], [out])


def instances(z, fun, s):
    count = len(s["idx"])
    idx = np.array(s["idx"]).T  # n_in x count
    xs = ca.reshape(z[idx.flatten(order="F").tolist()], idx.shape[0], count)
    params = np.array(s["params"], dtype=float).reshape(count, -1).T
    return fun.map(count)(xs, ca.DM(params) if params.size else ca.DM.zeros(0, count))


def main():
    t0 = time.perf_counter()
    with open(sys.argv[1]) as f:
        nlp = json.load(f)
    n = nlp["n"]
    z = ca.MX.sym("z", n)
    funs = [term_function(t) for t in nlp["terms"]]
    g, gl, gu = [], [], []
    for s in nlp["constraints"]:
        g.append(ca.vec(instances(z, funs[s["term"]], s)))
        gl += [num(v, -ca.inf) for v in s["g_lower"]]
        gu += [num(v, ca.inf) for v in s["g_upper"]]
    f = 0
    for s in nlp["costs"]:
        out = instances(z, funs[s["term"]], s)
        f = f + ca.dot(ca.vec(out), ca.DM(s["scale"]))
    g = ca.vertcat(*g)
    prob = {"x": z, "f": f, "g": g}
    options = {"ipopt": {"tol": 1e-8, "print_level": 5}, "print_time": False}
    if len(sys.argv) > 2:
        options["ipopt"].update(json.loads(sys.argv[2]))
    solver = ca.nlpsol("solver", "ipopt", prob, options)
    setup = time.perf_counter() - t0
    xl = [num(v, -ca.inf) for v in nlp["x_lower"]]
    xu = [num(v, ca.inf) for v in nlp["x_upper"]]
    t1 = time.perf_counter()
    sol = solver(x0=nlp["x0"], lbx=xl, ubx=xu, lbg=gl, ubg=gu)
    solve = time.perf_counter() - t1
    stats = solver.stats()
    print(
        f"casadi {ca.__version__} ipopt: {stats['return_status']} after {stats['iter_count']} iterations, "
        f"objective {float(sol['f']):.10e}; set-up {setup:.2f} s, solve {solve:.3f} s; "
        f"{n} variables, {g.shape[0]} constraints"
    )


if __name__ == "__main__":
    main()
