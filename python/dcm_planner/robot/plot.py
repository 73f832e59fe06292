"""The walk's plot (PNG, matplotlib): CoM and DCM, planned and measured; the planned eCMP
and the measured CoP; the CoM's height; the largest torque ratio."""

from __future__ import annotations

import numpy as np


def plot(log, path: str, plan) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cols = {c: i for i, c in enumerate(log.columns)}
    rows = log.rows

    def col(name):
        return np.array([r[cols[name]] for r in rows], float)

    t = col("t")
    fig, ax = plt.subplots(4, 1, figsize=(9, 11), sharex=True)
    for a, axis in zip(ax[:2], "xy"):
        a.plot(t, col(f"dcm_ref_{axis}"), "C0--", label="DCM planned")
        a.plot(t, col(f"dcm_{axis}"), "C0", label="DCM measured")
        a.plot(t, col(f"com_ref_{axis}"), "C1--", label="CoM planned")
        a.plot(t, col(f"com_{axis}"), "C1", label="CoM measured")
        a.plot(t, col(f"ecmp_ref_{axis}"), "C2--", lw=0.8, label="eCMP planned")
        a.plot(t, col(f"cop_{axis}"), "C3", lw=0.6, label="CoP measured")
        a.set_ylabel(f"{axis} (m)")
    ax[0].legend(ncol=3, fontsize=8)
    ax[0].set_title(f"iCub walking {plan.name}")
    ax[2].plot(t, col("com_ref_z"), "C1--", label="CoM height planned")
    ax[2].plot(t, col("com_z"), "C1", label="CoM height measured")
    ax[2].set_ylabel("z (m)")
    ax[2].legend(fontsize=8)
    ax[3].plot(t, col("torque_ratio"), "C4")
    ax[3].axhline(1.0, color="k", lw=0.5)
    ax[3].set_ylabel("largest |τ| / limit")
    ax[3].set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
