#!/usr/bin/python3
"""The contact laws side by side with LIGGGHTS 3.8 on single contacts (issue 22 item 1).

  liggghts_laws.py write DIR    writes, per law and case, LAW_CASE.in (LIGGGHTS) and LAW_CASE.toml
                                (granudrop) describing the same deterministic collision
  liggghts_laws.py compare DIR  reads LAW_CASE.txt (LIGGGHTS fix print, every step) and
                                gd_LAW_CASE.h5 (granudrop snapshots, every step) and prints a table

Cases (TABLE I bulk spheres, d 1.7 mm, rho 2500, E 5 MPa, nu 0.2, e 0.88, mu 0.47, dt 1e-5 s, walls
of the bulk type, no gravity): a head-on pair at 1 m/s; b1 an oblique pair with spin that slides;
b2 a nearly central pair with spin that sticks and slips; c1 an oblique floor impact, sliding; c2
a steep floor impact with spin. Laws: LIGGGHTS `gran model N tangential T` for N in hertz, hooke
and T in history, no_history, and hooke with tangential_damping off; hooke's characteristic
velocity is 0.3 m/s."""
import os
import sys

import h5py
import numpy as np

D, RHO, E, NU, REST, MU = 1.7e-3, 2500.0, 5e6, 0.2, 0.88, 0.47
V_CHAR = 0.3
BOX = 0.1
WALLS = [("floor", "y", 0.0), ("left", "x", 0.0), ("right", "x", BOX), ("back", "z", 0.0),
         ("front", "z", BOX), ("lid", "y", BOX)]
# name: (particles as (position, velocity, angular velocity), steps)
CASES = {
    "a": ([((0.049, 0.05, 0.05), (0.5, 0.0, 0.0), (0.0, 0.0, 0.0)),
           ((0.051, 0.05, 0.05), (-0.5, 0.0, 0.0), (0.0, 0.0, 0.0))], 400),
    "b1": ([((0.049, 0.0494, 0.0497), (0.4, 0.05, 0.03), (10.0, -50.0, 200.0)),
            ((0.051, 0.0506, 0.0503), (-0.4, -0.1, 0.02), (-30.0, 80.0, -100.0))], 400),
    "b2": ([((0.049, 0.0499, 0.04995), (0.4, 0.01, -0.02), (15.0, 25.0, -40.0)),
            ((0.051, 0.0501, 0.05005), (-0.4, 0.0, 0.01), (-20.0, 10.0, 30.0))], 400),
    "c1": ([((0.05, 0.00095, 0.05), (0.3, -0.5, 0.2), (20.0, -10.0, 50.0))], 300),
    "c2": ([((0.05, 0.00095, 0.05), (0.05, -0.5, -0.03), (100.0, 0.0, -150.0))], 300),
}
# law tag: (LIGGGHTS normal, tangential, tangential_damping, granudrop [contact] lines)
LAWS = {
    "hertz_history": ("hertz", "history", True, []),
    "hertz_no_history": ("hertz", "no_history", True, ['model = "hertz"', 'tangential = "no_history"']),
    "hooke_history": ("hooke", "history", True,
                      ['model = "hooke"', f"characteristic_velocity = {V_CHAR!r}"]),
    "hooke_no_history": ("hooke", "no_history", True,
                         ['model = "hooke"', f"characteristic_velocity = {V_CHAR!r}",
                          'tangential = "no_history"']),
    "hooke_history_no_damping": ("hooke", "history", False,
                                 ['model = "hooke"', f"characteristic_velocity = {V_CHAR!r}",
                                  "tangential_damping = false"]),
}
FIELDS = ["x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz"]


def liggghts_input(tag, law, parts, steps):
    normal, tangential, damping, _ = law
    model = f"model {normal} tangential {tangential}"
    off = "" if damping else " tangential_damping off"
    out = ["atom_style granular", "atom_modify map array", "boundary f f f", "newton off",
           "communicate single vel yes", "units si",
           f"region reg block -0.001 {BOX + 0.001} -0.001 {BOX + 0.001} -0.001 {BOX + 0.001} units box",
           "create_box 1 reg", "neighbor 0.00034 bin", "neigh_modify delay 0",
           f"fix m1 all property/global youngsModulus peratomtype {E}",
           f"fix m2 all property/global poissonsRatio peratomtype {NU}",
           f"fix m3 all property/global coefficientRestitution peratomtypepair 1 {REST}",
           f"fix m4 all property/global coefficientFriction peratomtypepair 1 {MU}",
           f"fix m5 all property/global characteristicVelocity scalar {V_CHAR}",
           f"pair_style gran {model}{off}", "pair_coeff * *", "timestep 1e-5"]
    for pos, _, _ in parts:
        out.append(f"create_atoms 1 single {pos[0]!r} {pos[1]!r} {pos[2]!r} units box")
    out.append(f"set group all diameter {D} density {RHO}")
    for k, (_, v, w) in enumerate(parts):
        out.append(f"set atom {k + 1} vx {v[0]!r} vy {v[1]!r} vz {v[2]!r} "
                   f"omegax {w[0]!r} omegay {w[1]!r} omegaz {w[2]!r}")
    for name, dim, at in WALLS:  # LIGGGHTS takes the wall's settings after the primitive
        out.append(f"fix w_{name} all wall/gran {model} primitive type 1 {dim}plane {at!r}{off}")
    out.append("fix integr all nve/sphere")
    cols = []
    for k in range(len(parts)):
        for q in FIELDS:
            out.append(f"variable {q}_{k + 1} equal {q}[{k + 1}]")
            cols.append("${" + f"{q}_{k + 1}" + "}")
    out.append("variable t equal step")
    out.append(f'fix pr all print 1 "${{t}} {" ".join(cols)}" file {tag}.txt screen no')
    out.append(f"run {steps}")
    return "\n".join(out) + "\n"


def granudrop_scenario(law, parts, steps):
    out = [f"[run]\nduration = {steps * 1e-5!r}\ndt = 1e-5",
           f"[box]\nwidth = {BOX!r}\nheight = {BOX!r}\nthickness = {BOX!r}\nlid = true",
           "[gravity]\ng = 0.0", "[vibration]\namplitude = 0.0\nfrequency = 0.0",
           "[contact]\nskin = 0.00034", *law[3], '[packing]\nmethod = "particles"',
           "[output]\nsnapshot_interval = 1e-05\ncheckpoint_interval = 0\n"
           "double_precision = true"]
    for pos, v, w in parts:
        out.append(f'[[particles]]\ntype = "bulk"\nposition = [{pos[0]!r}, {pos[1]!r}, {pos[2]!r}]\n'
                   f"velocity = [{v[0]!r}, {v[1]!r}, {v[2]!r}]\n"
                   f"angular_velocity = [{w[0]!r}, {w[1]!r}, {w[2]!r}]")
    return "\n".join(out) + "\n"


def write(folder):
    for lt, law in LAWS.items():
        for case, (parts, steps) in CASES.items():
            tag = f"{lt}_{case}"
            with open(os.path.join(folder, tag + ".in"), "w") as f:
                f.write(liggghts_input(tag, law, parts, steps))
            with open(os.path.join(folder, tag + ".toml"), "w") as f:
                f.write(granudrop_scenario(law, parts, steps))
    print(" ".join(f"{lt}_{c}" for lt in LAWS for c in CASES))


def granudrop_rows(path, n):
    rows = {}
    with h5py.File(path, "r") as f:
        for key, g in f["snapshots"].items():
            if not key.isdigit():
                continue
            ids = g["id"][()] if "id" in g else np.arange(n)
            order = np.argsort(ids)
            state = np.concatenate([g["x"][()][order], g["v"][()][order], g["omega"][()][order]],
                                   axis=1)  # (n, 9): x, v, omega per particle
            rows[int(np.ravel(g.attrs["step"])[0])] = state
    return rows


def normal_restitution(x, v):
    """e_n of the first contact episode from (steps, n, 3) positions and velocities."""
    r = 0.5 * D
    if x.shape[1] == 2:
        touch = np.linalg.norm(x[:, 0] - x[:, 1], axis=1) < 2 * r * (1 - 1e-9)
    else:
        touch = x[:, 0, 1] < r * (1 - 1e-9)
    idx = np.flatnonzero(touch)
    i0, i1 = idx[0] - 1, idx[-1] + 1
    if x.shape[1] == 2:
        n0 = x[i0, 0] - x[i0, 1]
        n1 = x[i1, 0] - x[i1, 1]
        vn0 = np.dot(v[i0, 0] - v[i0, 1], n0 / np.linalg.norm(n0))
        vn1 = np.dot(v[i1, 0] - v[i1, 1], n1 / np.linalg.norm(n1))
    else:
        vn0, vn1 = v[i0, 0, 1], v[i1, 0, 1]
    return -vn1 / vn0, len(idx)


def compare(folder):
    print("| law | case | contact steps (LIGGGHTS, granudrop) | e_n LIGGGHTS | e_n granudrop | "
          "max \\|Δv\\|/\\|v\\|max | max \\|Δω\\|/\\|ω\\|max | final v rel. diff | final ω rel. diff |")
    print("|---|---|---|---|---|---|---|---|---|")
    worst = 0.0
    for lt in LAWS:
        for case, (parts, _) in CASES.items():
            tag = f"{lt}_{case}"
            n = len(parts)
            lig = np.loadtxt(os.path.join(folder, tag + ".txt"), comments="#", ndmin=2)
            gd = granudrop_rows(os.path.join(folder, f"gd_{tag}.h5"), n)
            steps = [int(s) for s in lig[:, 0] if int(s) in gd]
            L = np.array([lig[lig[:, 0] == s][0, 1:].reshape(n, 9) for s in steps])
            G = np.array([gd[s] for s in steps])
            out = []
            for q in (1, 2):  # v, omega
                a, b = L[:, :, 3 * q:3 * q + 3], G[:, :, 3 * q:3 * q + 3]
                scale = np.max(np.linalg.norm(a, axis=2))
                diff = np.max(np.linalg.norm(a - b, axis=2)) / scale if scale > 0 else 0.0
                fin = np.linalg.norm(a[-1] - b[-1]) / max(np.linalg.norm(a[-1]), 1e-300)
                out.append((diff, fin if np.linalg.norm(a[-1]) > 0 else 0.0))
            el, cl = normal_restitution(L[:, :, 0:3], L[:, :, 3:6])
            eg, cg = normal_restitution(G[:, :, 0:3], G[:, :, 3:6])
            worst = max(worst, out[0][0], out[1][0])
            print(f"| {lt} | {case} | {cl}, {cg} | {el:.12f} | {eg:.12f} | {out[0][0]:.2e} | "
                  f"{out[1][0]:.2e} | {out[0][1]:.2e} | {out[1][1]:.2e} |")
    print(f"worst_relative_difference={worst:.3g}")
    return worst


if __name__ == "__main__":
    if len(sys.argv) != 3 or sys.argv[1] not in ("write", "compare"):
        sys.exit("usage: liggghts_laws.py write|compare DIR")
    if sys.argv[1] == "write":
        write(sys.argv[2])
    else:
        sys.exit(0 if compare(sys.argv[2]) < 1e-12 else 1)
