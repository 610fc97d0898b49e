"""In-run recording of what the AE analyzer needs, and nothing more.

For every break the recorder stores the contact points, at the break step, of
the bonds within ``lambda_max (R1 + R2)`` of it (found on the initial contact
points with a KD-tree, widened by twice the largest particle displacement so
far, which bounds how far any contact point has moved). It clusters breaks into *recording
groups* as the analyzer would at ``lambda_max`` (a break within
``lambda_max (R1 + R2)`` of a break of an open group joins it) and keeps each
group open for ``floor(lambda_max 2 r_max / (vp dt)) + 2`` steps after its last
break, which is at least any event window at any ``lambda <= lambda_max``. While
a group is open, the strain energies of its candidate bonds are sampled every
step; with no open group nothing is probed, so a stretch without breaks costs
nothing extra. Any clustered event at ``lambda <= lambda_max`` lies inside one
group, so the analyzer can be re-run with another lambda or without
clustering on the same records.

Files written into ``RUN_DIR/ae/``: ``nearby.npz`` (break_bond, bond,
contact point), ``energy_NNNNN.npz`` chunks (see :meth:`AERecorder.flush`),
written every ``flush_every`` steps so memory stays bounded and a killed run
keeps what was flushed, and ``recording.json``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from eild_lmp.ae.live.neighbourhoods import BreakNeighbourhoods
from eild_lmp.lammps.engine import Engine
from eild_lmp.lammps.reporter import Breaks, Reporter
from eild_lmp.laws import BondStates


def _savez(path, **arrays) -> None:
    # an open file, not a name: numpy would append ".npz" to the temporary name
    with open(path, "wb") as fh:
        np.savez(fh, **arrays)


@dataclass(eq=False)
class _Group:
    points: list[np.ndarray]
    close: int
    bonds: set[int] = field(default_factory=set)


class Recording(Reporter):
    """What every AE recorder shares: the recording groups, the nearby rows, the chunks.

    The subclasses differ in who samples the energies: :class:`AERecorder`
    probes them from Python at every step, :class:`~eild_lmp.ae.live.recorder_plugin.PluginAERecorder`
    has the plugin record them in C++.

    Parameters
    ----------
    specimen
        The bonded specimen (bond table, initial positions).
    lambda_max
        Largest lambda the analyzer may be asked for.
    window_steps
        Steps a recording group stays open after its last break.
    directory
        Where the chunks go (``RUN_DIR/ae``; None: nothing is written).
    """

    #: steps between energy chunks
    flush_every = 2000

    @property
    def name(self) -> str:
        # one checkpoint key for both samplers: a run resumes with either
        return "AERecorder"

    def __init__(self, specimen, lambda_max: float, window_steps: int, directory: Path | None = None):
        self.lam = float(lambda_max)
        self.window = int(window_steps)
        self.near = BreakNeighbourhoods(specimen, lambda_max)
        self.radius_sum = self.near.radius_sum
        self.groups: list[_Group] = []
        self.watched = np.empty(0, np.int64)
        self._near: list[np.ndarray] = []
        self.samples_written = 0  # all ranks, counted on rank 0
        self.probed_steps = 0
        self.directory = Path(directory) if directory is not None else None
        self._chunks = 0
        self._last_set: np.ndarray | None = None

    @property
    def margin_max(self) -> float:
        """The largest candidate widening used so far [m]."""
        return self.near.margin_max

    # ------------------------------------------------------------------ hooks
    def on_breaks(self, eng: Engine, step: int, breaks: Breaks) -> None:
        for bond, p, cand, cp in self.near.at_breaks(eng, breaks):
            r = self.lam * self.radius_sum[bond]
            if eng.rank == 0:  # every rank has every break's candidates
                self._near.append(np.column_stack([np.full(len(cand), bond), cand, cp]))
            joined = [g for g in self.groups if g.close >= step and any(np.linalg.norm(q - p) < 1.01 * r + 1e-9
                                                                        for q in g.points)]
            merged = _Group(points=[p], close=step + self.window, bonds=set(cand.tolist()) | {int(bond)})
            for g in joined:
                merged.points += g.points
                merged.bonds |= g.bonds
                self.groups.remove(g)
            self.groups.append(merged)
        self._update_watch(step)

    def _update_watch(self, step: int) -> None:
        self.groups = [g for g in self.groups if g.close >= step]
        if self.groups:
            w = np.fromiter(set().union(*(g.bonds for g in self.groups)), np.int64)
            w.sort()
        else:
            w = np.empty(0, np.int64)
        if not np.array_equal(w, self.watched):
            self._watch_changed(self.watched, w)
            self.watched = w

    def _watch_changed(self, old: np.ndarray, new: np.ndarray) -> None:
        """The watched set goes from ``old`` to ``new`` (sorted bond ids)."""

    # ------------------------------------------------------------------ output
    def start(self, eng: Engine) -> None:
        if self.directory is not None and eng.rank == 0:
            self.directory.mkdir(parents=True, exist_ok=True)

    def _write_chunk(self, samples) -> None:
        """Write one chunk from ``(step, bonds, energies)`` in step order (rank 0).

        Chunk format (``ae/energy_NNNNN.npz``): ``step`` (int32, sampled steps),
        ``set_index`` (int32, for each step the index of its bond set),
        ``sets``/``set_offsets`` (the distinct sorted bond sets) and ``energy``
        (float64, each step's block in its set's order). A step's watched set
        changes only when recording groups open or close, so this costs about
        8 bytes per sample.
        """
        steps, set_idx, sets, energy = [], [], [], []
        self._last_set = None  # every chunk holds its own sets: it can be read alone
        for step, b, e in samples:
            if self._last_set is None or not np.array_equal(b, self._last_set):
                sets.append(b.astype(np.int32))
                self._last_set = b
            steps.append(step)
            set_idx.append(len(sets) - 1)
            energy.append(e)
        if not steps:
            return
        offsets = np.concatenate([[0], np.cumsum([len(x) for x in sets])])
        from eild_lmp._io import atomic_write

        self.samples_written += sum(len(e) for e in energy)
        path = self.directory / f"energy_{self._chunks:05d}.npz"
        arrays = dict(step=np.asarray(steps, np.int32), set_index=np.asarray(set_idx, np.int32),
                      sets=np.concatenate(sets), set_offsets=offsets.astype(np.int64),
                      energy=np.concatenate(energy))
        atomic_write(path, lambda tmp: _savez(tmp, **arrays))
        self._chunks += 1

    def flush(self, eng: Engine) -> None:
        """Write the energies sampled since the last chunk as one chunk (collective)."""
        raise NotImplementedError

    def finish(self, eng: Engine) -> None:
        if self.directory is not None:
            self.flush(eng)

    def _probed_total(self, eng: Engine) -> int:
        """Steps probed, summed over ranks (collective)."""
        return eng.comm.allreduce(self.probed_steps) if eng.size > 1 else self.probed_steps

    def checkpoint(self, eng: Engine):
        """Flush the samples and return the state (rank 0: with every rank's nearby rows)."""
        self.flush(eng)
        probed = self._probed_total(eng)
        if eng.rank != 0:
            return None
        return {"groups": self.groups, "watched": self.watched, "near": list(self._near),
                "chunks": self._chunks, "samples_written": self.samples_written, "probed_steps": probed,
                "margin_max": self.margin_max}

    def restore(self, eng: Engine, state) -> None:
        self.groups = state["groups"]
        old, self.watched = self.watched, np.asarray(state["watched"], np.int64)
        self._watch_changed(old, self.watched)
        self._near = list(state["near"]) if eng.rank == 0 else []
        self._chunks = state["chunks"]
        self.samples_written = state["samples_written"] if eng.rank == 0 else 0
        self.probed_steps = state["probed_steps"] if eng.rank == 0 else 0
        self.near.margin_max = state["margin_max"]

    def gathered_nearby(self, eng: Engine):
        """The nearby table on rank 0, one row per (break, bond); None elsewhere."""
        if eng.rank != 0:
            return None
        near = np.vstack(self._near) if self._near else np.empty((0, 5))
        _, first = np.unique(near[:, :2].astype(np.int64), axis=0, return_index=True)
        return near[np.sort(first)]

    def write(self, directory: Path, near, vp: float, dt: float) -> dict:
        """Write ``nearby.npz`` and ``recording.json`` (rank 0, after :meth:`finish`)."""
        from eild_lmp._io import atomic_write, write_json

        directory.mkdir(parents=True, exist_ok=True)
        atomic_write(directory / "nearby.npz", lambda tmp: _savez(
            tmp, break_bond=near[:, 0].astype(np.int64), bond=near[:, 1].astype(np.int64), cp=near[:, 2:5]))
        info = {
            "format": "energy_NNNNN.npz chunks: step, set_index, sets, set_offsets, energy",
            "lambda_max": self.lam,
            "window_steps": self.window,
            "candidate_margin_max_m": self.margin_max,
            "vp_m_s": vp,
            "dt_s": dt,
            "n_nearby_rows": int(len(near)),
            "n_energy_samples": int(self.samples_written),
            "n_chunks": int(self._chunks),
            "probed_steps": int(self.probed_steps),
        }
        write_json(directory / "recording.json", info)
        return info


class AERecorder(Recording):
    """Reporter recording break neighbourhoods and windowed strain energies, sampled from Python.

    Every step a recording group is open, the engine probes the watched bonds
    (``compute bond/local``) and the recorder keeps their energies. Parameters
    as :class:`Recording`.
    """

    every = 1

    def __init__(self, specimen, lambda_max: float, window_steps: int, directory: Path | None = None):
        super().__init__(specimen, lambda_max, window_steps, directory)
        self._is_watched = np.zeros(len(specimen.bonds), bool)
        self._buf: list[tuple[int, np.ndarray, np.ndarray]] = []  # step, bonds, energies (this rank)

    def _watch_changed(self, old: np.ndarray, new: np.ndarray) -> None:
        self._is_watched[old] = False
        self._is_watched[new] = True

    def watch(self, eng: Engine, step: int) -> np.ndarray:
        if self.groups and min(g.close for g in self.groups) < step:
            self._update_watch(step)
        return self.watched

    def on_states(self, eng: Engine, step: int, states: BondStates) -> None:
        if not len(self.watched) or not len(states):
            return
        keep = self._is_watched[states.bond_id]
        if keep.any():
            b, e = states.bond_id[keep], states.energy[keep]
            order = np.argsort(b, kind="stable")
            self._buf.append((step, b[order], e[order]))
        self.probed_steps += 1

    def on_step(self, eng: Engine, step: int) -> None:
        # collective: every rank reaches the same steps
        if self.directory is not None and step % self.flush_every == 0 and step > 0:
            self.flush(eng)

    def flush(self, eng: Engine) -> None:
        buf = self._buf
        self._buf = []
        parts = eng.comm.gather(buf, root=0) if eng.size > 1 else [buf]
        if eng.rank != 0:
            return
        by_step: dict[int, list] = {}
        for part in parts:
            for step, b, e in part:
                by_step.setdefault(step, []).append((b, e))

        def samples():
            for step in sorted(by_step):
                pieces = by_step[step]
                b = np.concatenate([p[0] for p in pieces])
                e = np.concatenate([p[1] for p in pieces])
                b, first = np.unique(b, return_index=True)  # ghost copies under MPI
                yield step, b, e[first]

        self._write_chunk(samples())
