"""Learning curves of a sweep's main rows, read back from their TensorBoard logs.

``train.py`` logs ``val/mse_mm2`` and ``val/ncs`` after every epoch (TensorBoard's scalar events,
step = optimizer steps). :func:`read_curves` finds each run's ``tensorboard/`` under a directory
(``scripts/reproduce.sh``: ``<train>/<split>/<table>/<n>_<experiment>/``) and :func:`learning_curves_figure` draws validation MSE and NCS
against optimizer steps for :data:`MAIN_ROWS`, one panel pair per garment, with each row's blind
baseline (its test MSE, from ``evaluate.py``) as a dashed line.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["MAIN_ROWS", "learning_curves_figure", "read_curves"]

MAIN_ROWS = {
    "tshirt": ("t1_gfg_full", "t1_gfg_full_compact", "t1_gfb_full", "t1_gfb_full_compact"),
    "dress": ("t2_gfg_full", "t2_gfg_full_compact"),
}
TAGS = ("val/mse_mm2", "val/ncs")


def _scalars(log_dir: Path) -> dict[str, list[tuple[int, float]]]:
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    acc = EventAccumulator(str(log_dir), size_guidance={"scalars": 0})
    acc.Reload()
    have = set(acc.Tags().get("scalars", []))
    return {t: [(e.step, e.value) for e in acc.Scalars(t)] for t in TAGS if t in have}


def _run_names(run: Path) -> tuple[str, str]:
    """(split, experiment) of a run directory: from its ``.hydra/config.yaml`` when it has one,
    else from the sweep layout ``<split>/<table>/<n>_<experiment>``."""
    import yaml

    config = run / ".hydra" / "config.yaml"
    if config.is_file():
        cfg = yaml.safe_load(config.read_text()) or {}
        return str(cfg.get("data", {}).get("split", "random")), curve_name(
            str(cfg.get("experiment_name")), str((cfg.get("model") or {}).get("head", ""))
        )
    name = run.name.split("_", 1)[1] if run.name[:1].isdigit() and "_" in run.name else run.name
    return run.parents[1].name, name


def curve_name(experiment: str, head: str) -> str:
    """A run's name in :data:`MAIN_ROWS`: ``X`` trained with the low-rank head is ``X_compact``."""
    from garmentnet.eval.seeds import COMPACT_SUFFIX  # the inverse of seeds.config_key

    compact = head == "lowrank" and not experiment.endswith(COMPACT_SUFFIX)
    return f"{experiment}{COMPACT_SUFFIX}" if compact else experiment


def read_curves(train_dir: str | Path) -> dict[tuple[str, str], dict]:
    """``{(split, experiment): {"val/mse_mm2": [(step, value)], "val/ncs": [...]}}`` for every
    run under ``train_dir`` with TensorBoard events (runs in sorted order; of several runs of
    the same split and experiment, e.g. seeds ``_s1``, ``_s2``, the first is kept)."""
    out = {}
    for events in sorted(Path(train_dir).rglob("tensorboard")):
        curves = _scalars(events)
        if curves:
            out.setdefault(_run_names(events.parent), curves)
    return out


def learning_curves_figure(curves: dict, baselines: dict[tuple[str, str], float]):
    """Validation MSE (left) and NCS (right) against optimizer steps; a row per garment of
    :data:`MAIN_ROWS`; solid lines the random split, dotted the sequence split. ``baselines``:
    ``{(split, experiment): blind test MSE}``. Returns the figure, or None without curves."""
    from garmentnet.eval.figures import _plt

    garments = [g for g, rows in MAIN_ROWS.items() if any(k[1] in rows for k in curves)]
    if not garments:
        return None
    plt = _plt()
    fig, axes = plt.subplots(len(garments), 2, figsize=(10, 3.6 * len(garments)), squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for row, garment in zip(axes, garments, strict=True):
        for i, experiment in enumerate(MAIN_ROWS[garment]):
            colour = colours[i % len(colours)]
            for split, style in (("random", "-"), ("sequence", ":")):
                c = curves.get((split, experiment))
                if not c:
                    continue
                for ax, tag in zip(row, TAGS, strict=True):
                    if tag in c:
                        steps, values = zip(*c[tag], strict=True)
                        ax.plot(steps, values, style, color=colour, label=f"{experiment} ({split})")
                blind = baselines.get((split, experiment))
                if blind is not None:
                    row[0].axhline(blind, color=colour, ls=style, lw=0.8, alpha=0.6)
        row[0].set(xlabel="optimizer steps", ylabel="validation MSE (mm²)", yscale="log")
        row[1].set(xlabel="optimizer steps", ylabel="validation NCS")
        row[0].set_title(f"{garment}: validation MSE (thin lines: blind test MSE)", fontsize=9)
        row[1].set_title(f"{garment}: validation NCS", fontsize=9)
        row[1].legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    return fig
