"""Benchmark of the full 3D FEM on bending blocks: cost per Newton iteration and per step.

    python -m experiments.bench_fem                          # ~10k .. ~500k DOFs
    python -m experiments.bench_fem --max-dofs 100000 --out experiments/results/bench_fem.json
    python -m experiments.bench_fem --steps 3                # the first 3 Table-1 steps
    python -m experiments.bench_fem --reference 1.4 --out experiments/results/fem_reference_3x20.json

Each size runs in its own child process (so its peak RSS is its own) through the same
path as ``simulate(scene, model="fem")``: ``solver.fem.simulate.scene_mesh`` ->
``build_solver`` (gel / SMP laws, clamped base) -> ``FEMSolver.solve_step`` for the
first ``--steps`` steps of Table 1 (pH 2 -> 3 -> ... at 360 K, 3600 s each).
Scene: the paper's 3 x 20 bending block (default presets: PAA gel, PLA walls) at
mesh sizes from 5 to 1.5 mm, plus a 3 x 2 block for the ~10k point.

Columns
    dofs, elems      mesh size (3 x nodes, hexes)
    setup_s          mesh + solver construction (pattern, geometry) + first assembly
    analysis_s       PARDISO symbolic analysis (METIS) + first numerical factorisation,
                     done once per mesh before the steps (timed separately so the step
                     columns are what every later Newton iteration pays)
    its              Newton iterations of the step(s) (StepStatus.iterations)
    asm/it, fac/it, sol/it   StepStatus.t_assembly_s / t_factor_s / t_solve_s divided by
                     the number of assemblies / factorisations / solves (one each per
                     Newton iteration when no line-search backtracking happens)
    step_s           wall time of the step(s) (StepStatus.wall_time_s, summed)
    rss_GiB          peak resident memory of the child process (getrusage ru_maxrss:
                     numpy arrays, numba, MKL/PARDISO, everything)
    pardiso_GiB      PARDISO's own report: max(iparm(15), iparm(16) + iparm(17)) KB,
                     i.e. peak of the analysis vs permanent + factor memory
    nnzL_M           nonzeros of the factor (iparm(18)), millions

A watchdog kills a child whose RSS passes --mem-limit-gib (default 20) and the sweep
stops there; sizes whose predicted memory (power-law fit of the measured ones)
exceeds the limit are skipped.

Measured (this machine, 2 shared cores, one Table-1 step = pH 2 -> 3 at 360 K, 2 Newton
iterations each; experiments/results/bench_fem.json; PARDISO symmetric indefinite):

          case     dofs   elems setup_s  anal_s  its  asm/it  fac/it  sol/it  step_s rss_GiB pard_GiB  nnzL_M
      3x2 s2.5     9288    2520    1.35    0.25    2   0.066   0.088   0.030    0.44    0.26     0.04     3.0
       3x20 s5    19803    5760    1.72    0.59    2   0.157   0.282   0.048    1.18    0.36     0.09     7.8
       3x20 s4    39528   11700    2.18    1.23    2   0.410   0.743   0.117    2.99    0.55     0.21    18.9
       3x20 s3    67311   20160    2.20    2.25    2   0.698   1.584   0.207    5.79    0.87     0.41    39.4
     3x20 s2.2   155439   48000    3.92    9.03    2   1.259   7.280   0.626   19.73    2.09     1.25   133.0
       3x20 s2   215736   67500    4.99   24.29    2   2.270  12.307   0.657   33.10    3.02     1.91   207.2
     3x20 s1.6   395928  124740   15.10   43.91    2   3.419  33.361   0.955   79.51    6.18     4.29   484.9
     3x20 s1.5   447111  141120   15.93   42.70    2   3.688  38.146   1.291   90.50    7.17     5.06   576.9
     3x20 s1.4   580083  184320   18.74  173.77    2   4.584 109.401   3.052  239.34    9.76     7.18   830.1
     3x20 s1.2   806355  257040   12.21  230.46    2   5.362 188.379   4.559  402.82   14.62    11.10  1304.5

The factorisation dominates from ~50k DOFs on (81 % of an iteration at 216k, 95 % at
806k) and grows ~ DOFs^1.6-2; assembly grows linearly (7-10 us per DOF). 3x20 s1.0
(1.43M DOFs) would need ~27 GiB (extrapolated) and is not run. A whole Table 1 takes
~19 Newton iterations on the 3x20 block (measured at s = 4 mm, no cuts).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time

#: (label, Lh, Lv, mesh_size_mm); DOFs measured with solver.fem.mesh (xi_t = 0.5 mm)
SIZES = [
    ("3x2 s2.5", 3, 2, 2.5),      # 9.3k
    ("3x20 s5", 3, 20, 5.0),      # 19.8k
    ("3x20 s4", 3, 20, 4.0),      # 39.5k
    ("3x20 s3", 3, 20, 3.0),      # 67k
    ("3x20 s2.2", 3, 20, 2.2),    # 155k
    ("3x20 s2", 3, 20, 2.0),      # 216k
    ("3x20 s1.6", 3, 20, 1.6),    # 396k
    ("3x20 s1.5", 3, 20, 1.5),    # 447k
    ("3x20 s1.4", 3, 20, 1.4),    # 580k
    ("3x20 s1.2", 3, 20, 1.2),    # 806k
]


def _dofs_of(Lh, Lv, s):
    from solver.fem.simulate import scene_mesh
    from solver.scenes import bending_block
    return 3 * scene_mesh(bending_block(Lh, Lv, 0.5), s).n_nodes


def worker(Lh: int, Lv: int, s: float, n_steps: int) -> dict:
    """Run in the child: build, analyse, run the first n_steps Table-1 steps."""
    import resource

    import numpy as np

    from solver.fem.simulate import (_face_quads, build_solver, perimeter_normal, plane_weights,
                                     scene_mesh, section_centroid)
    from solver.result import tip_angle_deg
    from solver.scenes import bending_block, table1

    t0 = time.perf_counter()
    sc = bending_block(Lh, Lv, 0.5)
    mesh = scene_mesh(sc, s)
    prot = table1()
    nz = sc.n_zones
    zc = sc.zone_of_cell()
    T0 = prot.steps[0].T_per_zone(nz)[zc][mesh.cell_index]
    sol = build_solver(sc, mesh, T0_K=T0)
    ctxs = sol._contexts(sol.pH, sol.T, sol.T, 0.0, 0.0)
    sol._evaluate(sol.U, sol.alpha, ctxs, np.zeros(sol.ndof))     # JIT load + first assembly
    t_setup = time.perf_counter() - t0
    t1 = time.perf_counter()
    sol._ls.factor(sol._data)              # symbolic analysis + one numerical factorisation
    t_analysis = time.perf_counter() - t1
    ls = sol._ls
    a0, f0 = sol.stats["n_assembly"], ls.n_factor
    q_top = _face_quads(mesh, Lv * sc.h_mm)
    plane = plane_weights(mesh.nodes, q_top) + (q_top,)
    steps = []
    tot = dict(its=0, asm=0.0, fac=0.0, sol=0.0, wall=0.0, cuts=0)
    for k, step in enumerate(prot.steps[:n_steps], start=1):
        st = sol.solve_step(pH_cell=step.pH_per_zone(nz)[zc], T_cell=step.T_per_zone(nz)[zc],
                            dt=step.duration_s, loads=np.zeros((mesh.n_nodes, 3)))
        x = sol.deformed_nodes()
        _, n_tip = section_centroid(x, plane)
        n_per = perimeter_normal(x, q_top)
        steps.append(dict(step=k, converged=bool(st.converged), iterations=int(st.iterations),
                          n_cuts=int(st.n_cuts), wall_s=st.wall_time_s, t_assembly_s=st.t_assembly_s,
                          t_factor_s=st.t_factor_s, t_solve_s=st.t_solve_s,
                          angle_deg=tip_angle_deg(n_tip),
                          angle_x_deg=math.degrees(math.atan2(n_tip[0], n_tip[2])),
                          perimeter_angle_x_deg=math.degrees(math.atan2(n_per[0], n_per[2]))))
        tot["its"] += st.iterations
        tot["asm"] += st.t_assembly_s
        tot["fac"] += st.t_factor_s
        tot["sol"] += st.t_solve_s
        tot["wall"] += st.wall_time_s
        tot["cuts"] += st.n_cuts
        if not st.converged:
            break
    n_asm = sol.stats["n_assembly"] - a0
    n_fac = ls.n_factor - f0
    ip = getattr(ls, "iparm", None)
    pard_kb = None if ip is None else max(int(ip[14]), int(ip[15]) + int(ip[16]))
    nnzL = None if ip is None else int(ip[17])
    rss_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return dict(Lh=Lh, Lv=Lv, mesh_size_mm=s, dofs=int(sol.ndof), elems=int(sol.n_elem),
                nnz_K=int(sol.nnz), linear_solver=ls.name, setup_s=t_setup, analysis_s=t_analysis,
                iterations=tot["its"], n_cuts=tot["cuts"], n_assembly=int(n_asm),
                n_factor=int(n_fac), asm_per_it_s=tot["asm"] / max(1, n_asm),
                fac_per_it_s=tot["fac"] / max(1, n_fac), sol_per_it_s=tot["sol"] / max(1, n_fac),
                step_s=tot["wall"], steps=steps, rss_GiB=rss_kb / 2 ** 20,
                pardiso_GiB=None if pard_kb is None else pard_kb / 2 ** 20,
                nnzL_M=None if nnzL is None else nnzL / 1e6,
                converged=all(s_["converged"] for s_ in steps))


def _rss_gib(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 2 ** 20
    except OSError:
        pass
    return 0.0


def run_child(Lh, Lv, s, n_steps, mem_limit_gib, timeout_s):
    code = ("import json, sys; from experiments.bench_fem import worker; "
            f"print('@@' + json.dumps(worker({Lh}, {Lv}, {s}, {n_steps})))")
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True,
                         cwd=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    t0, peak, killed = time.time(), 0.0, None
    while p.poll() is None:
        peak = max(peak, _rss_gib(p.pid))
        if peak > mem_limit_gib:
            p.kill()
            killed = f"killed: RSS {peak:.1f} GiB > {mem_limit_gib} GiB"
        elif time.time() - t0 > timeout_s:
            p.kill()
            killed = f"killed: over {timeout_s} s"
        time.sleep(0.5)
    out, err = p.communicate()
    if killed:
        return {"error": killed}
    for line in out.splitlines():
        if line.startswith("@@"):
            return json.loads(line[2:])
    return {"error": f"child failed (rc {p.returncode}): {err.strip().splitlines()[-1:]}"}


def _predict_mem(rows, dofs):
    """Power-law fit rss = a dofs^b on the measured rows (>= 2 needed)."""
    pts = [(r["dofs"], r["rss_GiB"]) for r in rows if "rss_GiB" in r and r["dofs"] > 3e4]
    if len(pts) < 2:
        return 0.0
    import numpy as np
    x, y = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    b, a = np.polyfit(x, y, 1)
    return float(math.exp(a) * dofs ** b)


def print_table(rows, header=True):
    hdr = (f"{'case':>10} {'dofs':>8} {'elems':>7} {'setup_s':>7} {'anal_s':>7} {'its':>4} "
           f"{'asm/it':>7} {'fac/it':>7} {'sol/it':>7} {'step_s':>7} {'rss_GiB':>7} "
           f"{'pard_GiB':>8} {'nnzL_M':>7}")
    if header:
        print(hdr)
    for r in rows:
        if "error" in r:
            print(f"{r['case']:>10} {r.get('dofs', 0):>8} {r['error']}")
            continue
        print(f"{r['case']:>10} {r['dofs']:>8} {r['elems']:>7} {r['setup_s']:>7.2f} "
              f"{r['analysis_s']:>7.2f} {r['iterations']:>4} {r['asm_per_it_s']:>7.3f} "
              f"{r['fac_per_it_s']:>7.3f} {r['sol_per_it_s']:>7.3f} {r['step_s']:>7.2f} "
              f"{r['rss_GiB']:>7.2f} {(r['pardiso_GiB'] or 0):>8.2f} {(r['nnzL_M'] or 0):>7.1f}"
              + ("" if r["converged"] else "  NOT CONVERGED"))


def reference(s: float, out=None, substeps: int = 1):
    """The fine reference: the paper's 3 x 20 bending block (default presets) through the
    whole of Table 1 at mesh size s, via simulate(); prints and returns its summary."""
    import resource

    import numpy as np

    from solver.scenes import bending_block, table1
    from solver.simulate import simulate

    sc = bending_block(3, 20, 0.5)
    t = time.perf_counter()
    r = simulate(sc, table1(), model="fem", mesh_size_mm=s, substeps=substeps)
    wall = time.perf_counter() - t
    h = r.history

    def sx(n):
        return math.degrees(math.atan2(n[0], n[2]))
    rows = [dict(step=k + 1, pH=float(np.max(h["pH"][k])), T_K=float(np.max(h["T_K"][k])),
                 angle_x_deg=sx(h["tip_tangent"][k]),
                 perimeter_angle_x_deg=sx(h["tip_tangent_perimeter"][k]),
                 tip_mm=[float(v) for v in h["tip_position_mm"][k]],
                 iterations=int(h["iterations"][k]), n_cuts=int(h["n_cuts"][k]),
                 wall_s=float(h["wall_time_s"][k]), t_assembly_s=float(h["t_assembly_s"][k]),
                 t_factor_s=float(h["t_factor_s"][k]), t_solve_s=float(h["t_solve_s"][k]))
            for k in range(len(h["time_s"]))]
    res = dict(mesh_size_mm=s, substeps=substeps, dofs=int(r.extras["n_dofs"]),
               elems=int(r.extras["n_elements"]), converged=bool(r.converged),
               message=r.message, wall_s=wall, bending_angle_deg=r.bending_angle_deg,
               angle_x_deg=sx(r.extras["tip_tangent"]),
               perimeter_angle_x_deg=sx(r.extras["tip_tangent_perimeter"]),
               tip_mm=[float(v) for v in r.tip_position_mm],
               centerline_mm=np.asarray(r.centerline_mm).tolist(), steps=rows,
               rss_GiB=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2 ** 20)
    print(f"3x20 bending block, paper presets, Table 1, mesh {s} mm: {res['dofs']} DOFs, "
          f"{res['elems']} hexes, {wall:.0f} s, peak RSS {res['rss_GiB']:.2f} GiB, "
          f"{'converged' if r.converged else r.message}")
    print(f"{'step':>4} {'pH':>4} {'T_K':>5} {'lsq deg':>10} {'perim deg':>10} {'tip z mm':>9} "
          f"{'its':>4} {'cuts':>4} {'wall_s':>7}")
    for q in rows:
        print(f"{q['step']:>4} {q['pH']:>4.0f} {q['T_K']:>5.0f} {q['angle_x_deg']:>+10.5f} "
              f"{q['perimeter_angle_x_deg']:>+10.5f} {q['tip_mm'][2]:>9.3f} {q['iterations']:>4} "
              f"{q['n_cuts']:>4} {q['wall_s']:>7.1f}")
    if out:
        os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
        with open(out, "w") as f:
            json.dump(res, f, indent=1)
    return res


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--max-dofs", type=float, default=5.0e5)
    ap.add_argument("--min-dofs", type=float, default=0.0)
    ap.add_argument("--steps", type=int, default=1, help="Table-1 steps to run (1..7)")
    ap.add_argument("--mem-limit-gib", type=float, default=20.0)
    ap.add_argument("--timeout-s", type=float, default=7200.0)
    ap.add_argument("--out", default=None, help="write the rows as JSON")
    ap.add_argument("--reference", type=float, default=None, metavar="MESH_MM",
                    help="instead of the sweep: the whole of Table 1 on the 3 x 20 block at "
                         "this mesh size (the fine reference); --out gets its JSON")
    ap.add_argument("--substeps", type=int, default=1, help="increments per step (--reference)")
    a = ap.parse_args(argv)
    if a.reference is not None:
        return reference(a.reference, a.out, a.substeps)
    rows = []
    for label, Lh, Lv, s in SIZES:
        n = _dofs_of(Lh, Lv, s)
        if n > a.max_dofs or n < a.min_dofs:
            continue
        pred = _predict_mem(rows, n)
        if pred > a.mem_limit_gib:
            rows.append({"case": label, "dofs": n,
                         "error": f"skipped: predicted {pred:.1f} GiB > {a.mem_limit_gib}"})
            break
        r = run_child(Lh, Lv, s, a.steps, a.mem_limit_gib, a.timeout_s)
        r["case"] = label
        r.setdefault("dofs", n)
        rows.append(r)
        print_table([r], header=len(rows) == 1)
        sys.stdout.flush()
        if "error" in r:
            break
    print()
    print(f"Table-1 steps run: {a.steps} (step 1 = pH 2 -> 3 at 360 K)")
    print_table(rows)
    if a.out:
        os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
        with open(a.out, "w") as f:
            json.dump({"steps": a.steps, "rows": rows}, f, indent=1)
    return rows


if __name__ == "__main__":
    main()
