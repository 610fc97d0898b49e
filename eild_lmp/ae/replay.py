"""Replaying Yade's per-step bond records through the AE algorithm.

A replay folder (see ``../shared/reference/yade/replay/README.md``) holds
``replay.npz`` (every JCFpm interaction at every iteration: contact point,
strain energy, |Fn|, |Fs|, kn, ks, flags, loop position), ``meta.json`` and
the ``moments_<scene>.txt`` Yade wrote. Two views of the records:

* :class:`YadeOrderView` (``--order yade``): Yade's interaction-loop order.
  Processing interaction k at iteration n, an interaction j already processed
  in this iteration (``loopPos_j <= loopPos_k``) shows this iteration's
  contact point and strain energy, the others last iteration's; breaks and
  event updates happen in loop order. This reproduces Yade's events exactly.
* :class:`NaturalView` (``--order natural``): everything from one consistent
  step, as eild-lmp's own runs are analysed: at iteration n the strain energy
  of the forces of iteration n (frozen at the last value for broken bonds),
  this iteration's contact points, breaks first (in bond order), then all
  open events.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from eild_lmp._arrays import PairIndex
from eild_lmp.errors import InputError
from eild_lmp.ae.events import Event, EventCatalogue, View, detect_events


@dataclass
class ReplayData:
    """Dense (iteration x bond) arrays of a replay folder."""

    name: str
    iters: np.ndarray
    id1: np.ndarray
    id2: np.ndarray
    r1: np.ndarray
    r2: np.ndarray
    kn: np.ndarray
    ks: np.ndarray
    loop: np.ndarray  # loop position of each bond
    cp: np.ndarray  # (n_iter, n_bonds, 3)
    se: np.ndarray  # (n_iter, n_bonds)
    fn: np.ndarray
    fs: np.ndarray
    break_iter: np.ndarray  # first iteration with momentBroken, or a huge number
    dt: float
    vp: float
    lam: float
    fudge: float
    moments_file: Path | None

    def row(self, it: int) -> int:
        return int(it - self.iters[0])


def load_replay(folder: str | Path) -> ReplayData:
    """Read a replay folder.

    Raises
    ------
    InputError
        Missing files or inconsistent records.
    """
    folder = Path(folder)
    npz, meta_p = folder / "replay.npz", folder / "meta.json"
    if not npz.is_file() or not meta_p.is_file():
        raise InputError(f"not a replay folder (needs replay.npz and meta.json): {folder}")
    meta = json.loads(meta_p.read_text())
    z = np.load(npz)
    bid1, bid2 = z["bond_id1"].astype(np.int64), z["bond_id2"].astype(np.int64)
    nb = len(bid1)
    r1, r2 = z["rec_id1"].astype(np.int64), z["rec_id2"].astype(np.int64)
    col = PairIndex(bid1, bid2, int(max(bid1.max(), bid2.max(), r1.max(), r2.max())) + 1).find(r1, r2)
    if np.any(col < 0):
        raise InputError("records name interactions that are not in the bond table", str(npz))
    it = z["rec_iter"].astype(np.int64)
    iters = np.arange(it.min(), it.max() + 1)
    row = it - iters[0]
    n_it = len(iters)

    def dense(values, fill=np.nan):
        a = np.full((n_it, nb), fill, dtype=float)
        a[row, col] = values
        return a

    cp = np.stack([dense(z["rec_cpx"]), dense(z["rec_cpy"]), dense(z["rec_cpz"])], axis=2)
    loop_d = dense(z["rec_loopPos"], -1)
    loop = loop_d[0].astype(np.int64)
    if not np.all(loop_d == loop):
        raise InputError("loop positions change between iterations; the replay assumes they do not", str(npz))
    broken = dense(z["rec_momentBroken"], 0) > 0
    first = np.where(broken.any(axis=0), np.argmax(broken, axis=0) + iters[0], np.iinfo(np.int64).max // 4)
    moments = folder / meta.get("moments_file", f"moments_{meta.get('scene', folder.name)}.txt")
    return ReplayData(
        name=str(meta.get("scene", folder.name)),
        iters=iters,
        id1=bid1,
        id2=bid2,
        r1=z["bond_R1"].astype(float),
        r2=z["bond_R2"].astype(float),
        kn=z["bond_kn"].astype(float),
        ks=z["bond_ks"].astype(float),
        loop=loop,
        cp=cp,
        se=dense(z["rec_strainEnergy"], 0.0),
        fn=dense(z["rec_Fn"], 0.0),
        fs=dense(z["rec_Fs"], 0.0),
        break_iter=first.astype(np.int64),
        dt=float(z["dt"]),
        vp=float(z["vp"]),
        lam=float(z["lam"]),
        fudge=float(meta.get("momentFudgeFactor", 1.0)),
        moments_file=moments if moments.is_file() else None,
    )


class _ReplayView(View):
    def __init__(self, data: ReplayData):
        self.d = data

    def steps(self):
        return range(int(self.d.iters[0]), int(self.d.iters[-1]) + 1)

    def radius_sum(self, bond: int) -> float:
        return float(self.d.r1[bond] + self.d.r2[bond])


class YadeOrderView(_ReplayView):
    """Yade's loop-order view of the records."""

    def __init__(self, data: ReplayData):
        super().__init__(data)
        self._by_loop = np.argsort(data.loop, kind="stable")

    def breaks_at(self, step: int) -> list[int]:
        b = np.flatnonzero(self.d.break_iter == step)
        return [int(x) for x in b[np.argsort(self.d.loop[b], kind="stable")]]

    def schedule(self, step, breaks, open_events):
        # an event is evaluated at its original bond's place in the loop, from the
        # step after that bond broke on
        acts = [(int(self.d.loop[e.original]), "evaluate", e) for e in open_events if e.begin_step < step]
        acts += [(int(self.d.loop[b]), "break", b) for b in breaks]
        acts.sort(key=lambda a: a[0])
        return [(kind, obj) for _, kind, obj in acts]

    def _seen(self, step: int, bonds: np.ndarray, at: int, field: np.ndarray):
        """this iteration's value for interactions already processed, else the last one."""
        r = self.d.row(step)
        done = self.d.loop[bonds] <= self.d.loop[at]
        prev = field[r - 1, bonds] if r > 0 else np.zeros_like(field[r, bonds])
        cur = field[r, bonds]
        if field.ndim == 3:
            return np.where(done[:, None], cur, prev)
        return np.where(done, cur, prev)

    def energies(self, step, bonds, at):
        return self._seen(step, bonds, at, self.d.se)

    def contact_points(self, step, bonds, at):
        return self._seen(step, bonds, at, self.d.cp)

    def candidates(self, step, bond, radius):
        allb = self._by_loop
        cpv = self._seen(step, allb, bond, self.d.cp)
        here = self.d.cp[self.d.row(step), bond]
        dist = np.linalg.norm(cpv - here, axis=1)
        sel = (dist < radius) & (dist != 0)
        j = allb[sel]
        bi = self.d.break_iter[j]
        broken = (bi < step) | ((bi == step) & (self.d.loop[j] < self.d.loop[bond]))
        return j, broken


class NaturalView(_ReplayView):
    """All quantities from one consistent iteration."""

    def __init__(self, data: ReplayData):
        super().__init__(data)
        d = data
        e = 0.5 * (d.fn**2 / d.kn + d.fs**2 / d.ks)  # energy of the forces of each iteration
        rows = np.arange(len(d.iters))[:, None] + d.iters[0]
        frozen_row = np.clip(d.break_iter - d.iters[0], 0, len(d.iters) - 1)
        frozen = d.se[frozen_row, np.arange(len(d.kn))]  # Yade's value at the break iteration
        self.energy = np.where(rows >= d.break_iter[None, :], frozen[None, :], e)

    def breaks_at(self, step: int) -> list[int]:
        return [int(x) for x in np.flatnonzero(self.d.break_iter == step)]

    def schedule(self, step, breaks, open_events):
        return [("break", b) for b in breaks] + [("evaluate_open", None)]

    def energies(self, step, bonds, at):
        return self.energy[self.d.row(step), bonds]

    def contact_points(self, step, bonds, at):
        return self.d.cp[self.d.row(step), bonds]

    def candidates(self, step, bond, radius):
        cp = self.d.cp[self.d.row(step)]
        dist = np.linalg.norm(cp - cp[bond], axis=1)
        sel = np.flatnonzero((dist < radius) & (dist != 0))
        j = sel[np.argsort(dist[sel], kind="stable")]
        return j, self.d.break_iter[j] <= step


def events_frame(cat: EventCatalogue, dt: float, positions_label: str = "m") -> pd.DataFrame:
    """Written events as a table (one row per event)."""
    rows = []
    for k, e in enumerate(cat.written()):
        c = e.centroid if e.centroid is not None else np.full(3, np.nan)
        rows.append(
            {
                "event_id": k,
                "event_number": e.number,
                "step_start": e.begin_step,
                "step_end": e.end_step,
                "time_s": e.begin_step * dt,
                "x_m": c[0],
                "y_m": c[1],
                "z_m": c[2],
                "n_breaks": len(e.breaks),
                "delta_e_J": e.de_max,
                "magnitude": e.magnitude,
                "original_bond": e.original,
            }
        )
    cols = ["event_id", "event_number", "step_start", "step_end", "time_s", "x_m", "y_m", "z_m",
            "n_breaks", "delta_e_J", "magnitude", "original_bond"]
    return pd.DataFrame(rows, columns=cols)


def read_yade_moments(path: str | Path) -> pd.DataFrame:
    """Yade's ``moments_<key>.txt``: ``i p0 p1 p2 moment numInts eventNum time beginTime``."""
    cols = ["i", "p0", "p1", "p2", "moment", "numInts", "eventNum", "time", "beginTime"]
    try:
        a = np.loadtxt(path, skiprows=1, ndmin=2)
    except (OSError, ValueError) as err:
        raise InputError(f"cannot read Yade moments file: {err}", str(path)) from None
    if a.size == 0:
        return pd.DataFrame(columns=cols)
    return pd.DataFrame(a, columns=cols)


def replay(folder, order: str = "yade", lam: float | None = None, cluster: bool = True, log_base: str = "ln"):
    """Run the AE algorithm on a replay folder.

    Returns
    -------
    data : ReplayData
    catalogue : EventCatalogue
    events : DataFrame
        Written events.
    """
    data = load_replay(folder)
    if order == "yade":
        view: View = YadeOrderView(data)
    elif order == "natural":
        view = NaturalView(data)
    else:
        raise InputError(f"order (--order) must be 'yade' or 'natural', got {order!r}")
    cat = detect_events(view, data.lam if lam is None else lam, data.vp, data.dt, cluster, log_base, data.fudge)
    return data, cat, events_frame(cat, data.dt)


def match_events(ours: pd.DataFrame, yade: pd.DataFrame, dt: float, tol_m: float = 1e-6) -> dict:
    """Match events as the replay README defines it.

    Two events match when their first-break iterations are equal and their
    centroids are within ``tol_m``. A match is *exact* when the write iteration,
    number of breaks and event number are equal too, the centroids are within
    1e-12 m and ``|dM| < 1e-9``.
    """
    used = set()
    pairs = []
    for yi, y in yade.iterrows():
        begin = int(round(y["beginTime"] / dt))
        cand = ours[(ours["step_start"] == begin)]
        best, dist = None, np.inf
        for oi, o in cand.iterrows():
            if oi in used:
                continue
            d = float(np.linalg.norm([o["x_m"] - y["p0"], o["y_m"] - y["p1"], o["z_m"] - y["p2"]]))
            if d < dist:
                best, dist = oi, d
        if best is not None and dist < tol_m:
            used.add(best)
            o = ours.loc[best]
            dm = abs(float(o["magnitude"]) - float(y["moment"]))
            exact = (
                int(o["step_end"]) == int(y["i"])
                and int(o["n_breaks"]) == int(y["numInts"])
                and int(o["event_number"]) == int(y["eventNum"])
                and dist < 1e-12
                and dm < 1e-9
            )
            pairs.append({"yade_row": int(yi), "ours_row": int(best), "dist_m": dist, "abs_dM": dm, "exact": exact,
                          "write_iter_equal": int(o["step_end"]) == int(y["i"]),
                          "n_breaks_equal": int(o["n_breaks"]) == int(y["numInts"])})
    matched = len(pairs)
    dms = [p["abs_dM"] for p in pairs]
    return {
        "yade_events": int(len(yade)),
        "our_events": int(len(ours)),
        "matched": matched,
        "exact": int(sum(p["exact"] for p in pairs)),
        "missed": int(len(yade) - matched),
        "extra": int(len(ours) - matched),
        "max_abs_dM": float(max(dms)) if dms else None,
        "median_abs_dM": float(np.median(dms)) if dms else None,
        "n_breaks_equal": int(sum(p["n_breaks_equal"] for p in pairs)),
        "write_iter_equal": int(sum(p["write_iter_equal"] for p in pairs)),
        "pairs": pairs,
    }


__all__ = ["load_replay", "replay", "match_events", "read_yade_moments", "YadeOrderView", "NaturalView",
           "events_frame", "Event"]
