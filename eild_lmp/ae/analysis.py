"""The AE analyzer of a run directory.

>>> a = AEAnalysis("runs/small", lam=3.0).run()       # doctest: +SKIP
>>> a.results.events.head(); a.results.summary["b_value"]   # doctest: +SKIP
>>> a.save()   # ae_events.csv, ae_summary.json, ae_magnitudes.png, ae_map.png

It reads what the run recorded (``ae/``, ``breaks.csv``, ``bonds.csv``,
``load.csv``, ``summary.json``) and needs no simulation: any ``lambda`` up to
the run's ``lambda_max``, with or without clustering, in natural order (see
:mod:`eild_lmp.ae.tables`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from eild_lmp.errors import InputError, OutputExistsError
from eild_lmp.rundir import RunDirectory
from eild_lmp._io import write_csv, write_json
from eild_lmp.ae import stats
from eild_lmp.ae.events import detect_events, magnitude
from eild_lmp.ae.replay import events_frame
from eild_lmp.ae.tables import EnergyTable, TableView

EVENT_COLUMNS = ["event_id", "step_start", "step_end", "time_s", "x_m", "y_m", "z_m", "n_breaks", "delta_e_J",
                 "magnitude", "load_fraction", "pre_peak", "load_fraction_smoothed", "event_number",
                 "original_bond"]


@dataclass
class Results:
    events: pd.DataFrame = field(default_factory=pd.DataFrame)
    summary: dict = field(default_factory=dict)


class AEAnalysis:
    """Clustered AE events and their statistics for one run directory.

    Parameters
    ----------
    run_dir
        A finished run with ``[ae] enabled``.
    lam
        Spatial window factor lambda (<= the run's ``lambda_max``).
    cluster
        Cluster nearby breaks into events.
    log_base
        Magnitude logarithm: ``"ln"`` (Yade) or ``"log10"`` (Scholz).
    rupture_breaks
        Events with at least this many breaks count as rupture events.
    """

    def __init__(self, run_dir, lam: float = 3.0, cluster: bool = True, log_base: str = "ln",
                 rupture_breaks: int = 10, b_min_events: int = 50):
        self.rd = RunDirectory(run_dir)
        if log_base not in ("ln", "log10"):
            raise InputError(f"log_base (--log) must be 'ln' or 'log10', got {log_base!r}")
        if not lam > 0:
            raise InputError(f"lam (--lambda) must be > 0, got {lam}")
        if int(b_min_events) < 2:
            raise InputError(f"b_min_events (--b-min-events) must be >= 2, got {b_min_events}")
        self.lam, self.cluster, self.log_base, self.rupture_breaks = float(lam), bool(cluster), log_base, int(rupture_breaks)
        self.b_min_events = int(b_min_events)
        self.results = Results()

    # ------------------------------------------------------------------ stages
    def _prepare(self) -> None:
        rd = self.rd
        self.run_summary = rd.read_summary()
        rec_p = rd.ae / "recording.json"
        if not rec_p.is_file():
            raise InputError(f"{rd.path} has no AE records (ae/recording.json): was [ae] enabled = false?")
        self.recording = json.loads(rec_p.read_text())
        self.load = pd.read_csv(rd.load)
        if self.recording.get("mode") == "online":
            rec = self.recording
            if abs(self.lam - rec["lambda"]) > 1e-12 or self.cluster != rec["clustered"]:
                raise InputError(
                    f"{rd.path} detected its AE events during the run ([ae] mode = \"online\") with lambda "
                    f"{rec['lambda']}, {'clustered' if rec['clustered'] else 'not clustered'}; other settings "
                    "need a run with [ae] mode = \"record\""
                )
            self.view = None
            self.online_events = pd.read_csv(rd.ae / "online_events.csv")
            self.n_breaks = int(len(pd.read_csv(rd.breaks, usecols=["bond_id"])))
            return
        if self.lam > self.recording["lambda_max"] + 1e-12:
            raise InputError(
                f"lambda {self.lam} exceeds the lambda_max = {self.recording['lambda_max']} this run recorded; "
                "rerun the simulation with a larger [ae] lambda_max"
            )
        bonds = pd.read_csv(rd.bonds)
        brk = pd.read_csv(rd.breaks)
        brk["radius_sum_m"] = (bonds["r1_m"] + bonds["r2_m"]).to_numpy()[brk["bond_id"].to_numpy(np.int64)]
        near = np.load(rd.ae / "nearby.npz")
        nearby = pd.DataFrame({"break_bond": near["break_bond"], "bond_id": near["bond"],
                               "x_m": near["cp"][:, 0], "y_m": near["cp"][:, 1], "z_m": near["cp"][:, 2]})
        chunks = sorted(rd.ae.glob("energy_*.npz"))
        self.view = TableView(brk, nearby, EnergyTable.from_chunks(chunks))
        self.n_breaks = int(len(brk))

    def _conclude(self, ev: pd.DataFrame, started: int) -> None:
        s = self.run_summary
        steps = self.load["step"].to_numpy(float)
        load = self.load["load_N"].to_numpy(float)
        from eild_lmp.loadings.base import trailing_mean

        smooth = trailing_mean(load, int(s["plan"]["smooth_records"]))
        peak, step_peak = float(s["peak_load_N"]), int(s["step_at_peak"])
        at = ev["step_start"].to_numpy(float)
        ev["load_fraction"] = np.interp(at, steps, load) / peak
        ev["pre_peak"] = ev["step_start"] <= step_peak
        ev["load_fraction_smoothed"] = np.interp(at, steps, smooth) / float(s["peak_load_smoothed_N"])
        ev = ev[EVENT_COLUMNS]
        m = ev["magnitude"].to_numpy()
        summary = {
            "lambda": self.lam,
            "clustered": self.cluster,
            "order": "natural",
            "magnitude_log": self.log_base,
            "magnitude_formula": f"M = (2/3) {'ln' if self.log_base == 'ln' else 'log10'}(dE_max [J]) - 3.2",
            "n_events": int(len(ev)),
            "n_events_started": int(started),
            "n_breaks": self.n_breaks,
            "detected": self.recording.get("mode", "record"),
            "magnitude_min": float(m.min()) if len(m) else None,
            "magnitude_mean": float(m.mean()) if len(m) else None,
            "magnitude_max": float(m.max()) if len(m) else None,
        }
        if 0 < len(m) < self.b_min_events:
            summary["b_value"] = {"skipped": f"{len(m)} events, fewer than the {self.b_min_events} a b-value needs "
                                             "([ae] b_value_min_events, eild-lmp ae --b-min-events)",
                                  "min_events": self.b_min_events}
        elif len(m):
            t = ev["time_s"].to_numpy(float)
            m_ln = np.array([magnitude(x, "ln") for x in ev["delta_e_J"]])
            summary["b_value"] = {meth: stats.b_value(m_ln, meth, self.log_base, times=t) for meth in stats.B_METHODS}
            summary["b_value"]["note"] = (
                f"magnitudes in {self.log_base} units binned to {stats.DELTA_M}; aki_utsu and lsq over M >= Mc "
                "(maximum curvature + 0.2), b_positive over the whole catalogue in time order, aki_utsu_mc_min "
                "with Mc = min(M) as the Yade reference's analyze_3pb.py (eild_lmp.ae.stats.b_value)")
        pre = ev["pre_peak"].to_numpy()
        summary.update(stats.load_window_fractions(ev["load_fraction"], pre))
        summary["load_windows_smoothed"] = stats.load_window_fractions(ev["load_fraction_smoothed"], pre)
        summary["load_windows_note"] = (
            "frac_* use the raw (oscillating) load at the event's first break, as the paper and the Yade "
            "reference; load_windows_smoothed uses the smoothed load"
        )
        summary.update(stats.ipz_width(ev["x_m"], ev["load_fraction"], pre))
        summary["rupture"] = stats.rupture_fit(m, ev["n_breaks"], self.rupture_breaks)
        summary["n_rupture_events"] = summary["rupture"]["n_rupture_events"]
        summary["run"] = str(self.rd.path)
        self.results = Results(events=ev.reset_index(drop=True), summary=summary)

    def run(self) -> "AEAnalysis":
        """Detect the events and compute their statistics."""
        self._prepare()
        dt = float(self.recording["dt_s"])
        if self.view is None:  # detected during the run
            ev = self.online_events.copy()
            ev["magnitude"] = [magnitude(x, self.log_base) for x in ev["delta_e_J"]]
            self._conclude(ev, int(self.recording["n_events_started"]))
            return self
        cat = detect_events(self.view, self.lam, float(self.recording["vp_m_s"]), dt, self.cluster, self.log_base)
        self._conclude(events_frame(cat, dt), cat.started)
        return self

    # ------------------------------------------------------------------ output
    def options(self) -> dict:
        return {"lambda": self.lam, "clustered": self.cluster, "magnitude_log": self.log_base,
                "rupture_min_breaks": self.rupture_breaks}

    def save(self, suffix: str = "", force: bool = False) -> dict[str, Path]:
        """Write ``ae_events{suffix}.csv`` and ``ae_summary{suffix}.json``.

        An earlier analysis made with other options is not replaced unless
        ``force`` is set (use a ``suffix`` to keep both). The figures are
        :func:`eild_lmp.viz.plots.write_ae_figures`'s.
        """
        tag = f"_{suffix}" if suffix else ""
        paths = {"events": self.rd / f"ae_events{tag}.csv", "summary": self.rd / f"ae_summary{tag}.json"}
        old = paths["summary"]
        if old.is_file() and not force:
            prev = json.loads(old.read_text())
            prev_opts = {k: prev.get(k) for k in ("lambda", "clustered", "magnitude_log")}
            prev_opts["rupture_min_breaks"] = prev.get("rupture", {}).get("rupture_min_breaks")
            if prev_opts != self.options():
                raise OutputExistsError(
                    f"{old} holds an analysis with other options {prev_opts}; give a suffix (--suffix NAME) to keep "
                    "both, or force=True (--force) to replace it"
                )
        write_csv(paths["events"], self.results.events)
        write_json(paths["summary"], self.results.summary)
        return paths
