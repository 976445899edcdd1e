"""Fig. 3 of the paper: gel swelling vs pH (3a) and SMP modulus vs temperature (3b).

Run:  python -m experiments.fig3_materials [--out-dir experiments/results]
Writes fig3a_swelling.png/.csv, fig3b_smp_modulus.png/.csv and prints both tables.
"""
from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

from solver.materials import PAA_PAPER, fig3a_validation, free_swelling_J_of

NV_SET = (0.06, 0.10, 0.15)


def swelling_table(pH: np.ndarray) -> dict[str, np.ndarray]:
    cols = {"pH": pH}
    for nv in NV_SET:
        J = np.array([free_swelling_J_of(x, fig3a_validation(nv)) for x in pH])
        cols[f"lambda_Nv{nv:.2f}"] = J ** (1 / 3)
        cols[f"J_Nv{nv:.2f}"] = J
    J = np.array([free_swelling_J_of(x, PAA_PAPER) for x in pH])
    cols["lambda_paper_main"] = J ** (1 / 3)
    cols["J_paper_main"] = J
    return cols


def modulus_table(T: np.ndarray) -> dict[str, np.ndarray]:
    from solver.materials.smp import modulus_curve
    cols = {"T_K": T}
    for name in ("pla", "liu", "qi"):
        cols[f"E_MPa_{name}"] = modulus_curve(name, T)
    return cols


def write_csv(path: Path, cols: dict[str, np.ndarray]) -> None:
    keys = list(cols)
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(keys)
        for row in zip(*(cols[k] for k in keys)):
            w.writerow([f"{v:.6g}" for v in row])


def print_table(title: str, cols: dict[str, np.ndarray], every: int) -> None:
    keys = [k for k in cols if not k.startswith("J_")]
    print(title)
    print("  ".join(f"{k:>18s}" for k in keys))
    n = len(cols[keys[0]])
    for i in list(range(0, n, every)) + ([n - 1] if (n - 1) % every else []):
        print("  ".join(f"{cols[k][i]:18.5g}" for k in keys))


def plot(sw, em, out_dir: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for nv in NV_SET:
        ax[0].plot(sw["pH"], sw[f"lambda_Nv{nv:.2f}"], label=f"validation set, Nv = {nv:.2f}")
    ax[0].plot(sw["pH"], sw["lambda_paper_main"], "k--", label="paper main set (Nv = 0.001)")
    ax[0].set(xlabel="bath pH", ylabel="free linear stretch λ (dry reference)",
              title="Fig. 3a: PAA gel free swelling")
    ax[0].legend(fontsize=8)
    r = sw["J_Nv0.10"] / sw["J_Nv0.10"][0]
    ax0b = ax[0].inset_axes([0.62, 0.44, 0.34, 0.22])
    ax0b.plot(sw["pH"], r, "C1")
    ax0b.set_title("J / J(pH 2), Nv 0.10", fontsize=7)
    ax0b.tick_params(labelsize=6)
    if em is not None:
        for name in ("pla", "liu", "qi"):
            ax[1].semilogy(em["T_K"], em[f"E_MPa_{name}"], label=name)
        ax[1].set(xlabel="temperature T (K)", ylabel="effective modulus E (MPa)",
                  title="Fig. 3b: SMP modulus (Prony + WLF)")
        ax[1].axvspan(295, 360, color="0.9", zorder=0)
        ax[1].legend()
    fig.tight_layout()
    fig.savefig(out_dir / "fig3_materials.png", dpi=120)
    plt.close(fig)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out-dir", default="experiments/results")
    args = ap.parse_args(argv)
    out = Path(args.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    sw = swelling_table(np.linspace(0.0, 14.0, 141))
    write_csv(out / "fig3a_swelling.csv", sw)
    print_table("Fig. 3a  free linear stretch vs pH", sw, every=10)
    em = modulus_table(np.linspace(280.0, 380.0, 101))
    write_csv(out / "fig3b_smp_modulus.csv", em)
    print_table("Fig. 3b  effective modulus (MPa) vs T", em, every=10)
    plot(sw, em, out)
    print(f"wrote {out / 'fig3_materials.png'} and CSVs")


if __name__ == "__main__":
    main()
