"""The problem of one scenario, as Umbra states it (docs/model.md), in NumPy.

Reads a scenario TOML with tomllib, flies (13) with continuous or discrete controls, and
computes (3), (7), (9)-(12) on a flown interval. Equation numbers are the paper's (Huang,
Savkin & Ni, IEEE TVT 70(10), 2021) as docs/model.md uses them. Only the paper's model is
covered: a scenario with moving nodes, obstacles or the outage criterion is refused.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np


class ScenarioError(Exception):
    """A scenario this peer cannot fly; the message names the file and the key."""


@dataclass(frozen=True)
class Uav:
    name: str
    position_m: np.ndarray  # start (x, y, z)
    heading_rad: float
    speed_mps: float  # V_i
    turn_rate_rps: float  # U_i
    climb_rate_mps: float  # W_i
    mean_distance_min_m: float  # D_i


@dataclass(frozen=True)
class Scenario:
    path: str
    name: str
    intervals: int  # K
    slots: int  # L
    slot_s: float  # tau
    seed: int
    z_min_m: float
    z_max_m: float
    snr_gain: float  # P*G0*Omega/sigma0^2 of (3), linear
    path_loss_exponent: float  # a
    threshold_db: float  # C
    schedule: tuple[tuple[int, float], ...]  # (from_step, threshold_db), sorted
    eta: float
    d_safe_m: float
    uavs: tuple[Uav, ...]
    nodes: np.ndarray  # (M, 3)
    node_names: tuple[str, ...]

    def threshold_linear(self, step: int) -> float:
        """C of (10) at a step (1-based, as in trajectory.csv), as a linear SNR."""
        c = self.threshold_db
        for from_step, db in self.schedule:
            if step >= from_step:
                c = db
        return 10.0 ** (c / 10.0)


def _get(table: dict, key: str, default, path: str):
    section, _, name = key.partition(".")
    value = table.get(section, {}).get(name, default)
    if value is None:
        raise ScenarioError(f"{path}: missing key {key}")
    return value


def load_scenario(path: str | Path) -> Scenario:
    """Read a scenario; defaults are docs/model.md's (the values `umbra generate` writes)."""
    path = str(path)
    with open(path, "rb") as f:
        raw = tomllib.load(f)
    for key in ("obstacle",):
        if raw.get(key):
            raise ScenarioError(f"{path}: [[{key}]] is not supported by the SCA peer")
    eav = raw.get("eavesdropping", {})
    if eav.get("criterion", "mean") != "mean":
        raise ScenarioError(f'{path}: eavesdropping.criterion: only "mean" is supported')
    node_tracks = raw.get("planner", {}).get("node_tracks", "known")
    if node_tracks != "known":
        raise ScenarioError(f'{path}: planner.node_tracks: only "known" is supported')
    tx = _get(raw, "channel.tx_power_dbm", 20.0, path)
    noise = _get(raw, "channel.noise_dbm", -80.0, path)
    g0 = _get(raw, "channel.reference_gain_db", -40.0, path)
    omega = _get(raw, "channel.omega", 1.0, path)
    uavs = []
    for k, u in enumerate(raw.get("uav", [])):
        try:
            uavs.append(
                Uav(
                    name=u["name"],
                    position_m=np.array(u["position_m"], dtype=float),
                    heading_rad=float(u["heading_rad"]),
                    speed_mps=float(u["speed_mps"]),
                    turn_rate_rps=float(u.get("turn_rate_rps", 1.0)),
                    climb_rate_mps=float(u.get("climb_rate_mps", 10.0)),
                    mean_distance_min_m=float(u["mean_distance_min_m"]),
                )
            )
        except KeyError as e:
            raise ScenarioError(f"{path}: uav[{k}]: missing key {e.args[0]}") from None
    nodes, names = [], []
    for k, n in enumerate(raw.get("node", [])):
        if "track" in n or "velocity_mps" in n:
            raise ScenarioError(f"{path}: node[{k}]: moving nodes are not supported by the SCA peer")
        nodes.append(n["position_m"])
        names.append(n["name"])
    if not uavs or not nodes:
        raise ScenarioError(f"{path}: needs at least one [[uav]] and one [[node]]")
    schedule = tuple(sorted((int(e["from_step"]), float(e["threshold_db"])) for e in eav.get("schedule", [])))
    return Scenario(
        path=path,
        name=raw.get("name", Path(path).stem),
        intervals=int(_get(raw, "mission.intervals", None, path)),
        slots=int(_get(raw, "mission.slots", None, path)),
        slot_s=float(_get(raw, "mission.slot_s", 1.0, path)),
        seed=int(_get(raw, "mission.seed", 1, path)),
        z_min_m=float(_get(raw, "airspace.z_min_m", 200.0, path)),
        z_max_m=float(_get(raw, "airspace.z_max_m", 600.0, path)),
        # (3): F_j = sum_i P*G0*Omega / (sigma0^2 * d_ij^a), powers from dBm/dB
        snr_gain=10.0 ** ((tx + g0 - noise) / 10.0) * omega,
        path_loss_exponent=float(_get(raw, "channel.path_loss_exponent", 2.0, path)),
        threshold_db=float(eav.get("threshold_db", 3.0)),
        schedule=schedule,
        eta=float(_get(raw, "disguise.eta", 10.0, path)),
        d_safe_m=float(_get(raw, "safety.d_safe_m", 20.0, path)),
        uavs=tuple(uavs),
        nodes=np.array(nodes, dtype=float),
        node_names=tuple(names),
    )


@dataclass
class State:
    """The team at one instant: positions (N, 3) and headings (N,), headings not wrapped."""

    position_m: np.ndarray
    heading_rad: np.ndarray

    def copy(self) -> "State":
        return State(self.position_m.copy(), self.heading_rad.copy())


def start_state(s: Scenario) -> State:
    return State(np.array([u.position_m for u in s.uavs]), np.array([u.heading_rad for u in s.uavs]))


def fly(s: Scenario, start: State, headings: np.ndarray, altitudes: np.ndarray) -> np.ndarray:
    """(13) with continuous controls: positions (N, L, 3) of slots 1..L.

    headings (N, L+1) holds theta_0..theta_L (theta_0 the start's), altitudes (N, L) z_1..z_L.
    The move of slot l uses the heading before that slot's turn, theta_{l-1}.
    """
    n, length = altitudes.shape
    out = np.empty((n, length, 3))
    for i, u in enumerate(s.uavs):
        step = u.speed_mps * s.slot_s
        out[i, :, 0] = start.position_m[i, 0] + step * np.cumsum(np.cos(headings[i, :length]))
        out[i, :, 1] = start.position_m[i, 1] + step * np.cumsum(np.sin(headings[i, :length]))
        out[i, :, 2] = altitudes[i]
    return out


def quantise(s: Scenario, start: State, headings: np.ndarray, altitudes: np.ndarray):
    """The nearest control of (13) per slot, applied from the true start.

    Each slot's turn theta_l - theta_{l-1} becomes the nearest of {-U, 0, +U}*tau and each
    climb z_l - z_{l-1} the nearest of {-W, 0, +W}*tau that keeps z in [Z_min, Z_max] (ties
    go to the smaller magnitude). Returns the flown (headings, altitudes) in fly()'s layout.
    """
    n, length = altitudes.shape
    h = np.empty_like(headings)
    z = np.empty_like(altitudes)
    for i, u in enumerate(s.uavs):
        turn = u.turn_rate_rps * s.slot_s
        climb = u.climb_rate_mps * s.slot_s
        h[i, 0] = start.heading_rad[i]
        want_turns = np.diff(headings[i])
        for l in range(length):
            h[i, l + 1] = h[i, l] + min((0.0, -turn, turn), key=lambda c: abs(want_turns[l] - c))
        zp = start.position_m[i, 2]
        want_z = np.concatenate(([start.position_m[i, 2]], altitudes[i]))
        for l in range(length):
            allowed = [c for c in (0.0, -climb, climb) if s.z_min_m <= zp + c <= s.z_max_m]
            zp = zp + min(allowed, key=lambda c: abs(want_z[l + 1] - want_z[l] - c))
            z[i, l] = zp
    return h, z


def distances(s: Scenario, positions: np.ndarray) -> np.ndarray:
    """d_ij of (2) at each slot: (N, M, L) from positions (N, L, 3)."""
    return np.linalg.norm(positions[:, None, :, :] - s.nodes[None, :, None, :], axis=-1)


def angles(s: Scenario, positions: np.ndarray) -> np.ndarray:
    """alpha_ij of (7): angle between the x-axis and node j -> UAV i, in [0, pi]: (N, M, L)."""
    d = positions[:, None, :, :] - s.nodes[None, :, None, :]
    return np.arctan2(np.hypot(d[..., 1], d[..., 2]), d[..., 0])


def snr_terms(s: Scenario, positions: np.ndarray) -> np.ndarray:
    """Each UAV's term of (3), P*G0*Omega/(sigma0^2*d_ij^a): (N, M, L)."""
    return s.snr_gain * distances(s, positions) ** (-s.path_loss_exponent)


def with_start(start: State, positions: np.ndarray) -> np.ndarray:
    """Positions (N, L+1, 3) of slots 0..L."""
    return np.concatenate((start.position_m[:, None, :], positions), axis=1)


def objective(s: Scenario, start: State, positions: np.ndarray) -> float:
    """(9): sum_i sum_j sum_l (1/D_i)(eta*|delta alpha| + |delta d|) over one interval."""
    p = with_start(start, positions)
    da = np.abs(np.diff(angles(s, p), axis=2))
    dd = np.abs(np.diff(distances(s, p), axis=2))
    weights = np.array([1.0 / u.mean_distance_min_m for u in s.uavs])
    return float(np.sum(weights[:, None, None] * (s.eta * da + dd)))


@dataclass
class Margins:
    """Constraint margins of one interval, each as the paper states the constraint."""

    snr_db: np.ndarray  # (M, L): 10*log10(F_j) - C, (10)
    separation_m: np.ndarray  # (pairs, L): delta_ih - d_safe, (11)
    mean_distance_m: np.ndarray  # (N, M): (1/L) sum_l d_ij - D_i, (12)


def margins(s: Scenario, positions: np.ndarray, first_step: int) -> Margins:
    """(10)-(12) on an interval whose slot 1 is trajectory step first_step."""
    f = snr_terms(s, positions).sum(axis=0)  # (3): F_j, (M, L)
    c = np.array([s.threshold_linear(first_step + l) for l in range(positions.shape[1])])
    snr_db = 10.0 * np.log10(f) - 10.0 * np.log10(c)[None, :]  # (10)
    n = len(s.uavs)
    pairs = [(i, h) for i in range(n) for h in range(i + 1, n)]
    sep = np.array([np.linalg.norm(positions[i] - positions[h], axis=1) - s.d_safe_m for i, h in pairs])
    sep = sep.reshape(len(pairs), positions.shape[1])  # (11)
    dmin = np.array([u.mean_distance_min_m for u in s.uavs])
    mean_d = distances(s, positions).mean(axis=2) - dmin[:, None]  # (12)
    return Margins(snr_db, sep, mean_d)


def pairs_of(n: int) -> list[tuple[int, int]]:
    return [(i, h) for i in range(n) for h in range(i + 1, n)]


def wrap(angle: float) -> float:
    """Into (-pi, pi], as Umbra keeps headings; an angle already in range is not touched."""
    if -math.pi < angle <= math.pi:
        return angle
    a = math.remainder(angle, 2.0 * math.pi)
    return math.pi if a == -math.pi else a


def write_trajectory(s: Scenario, path: Path, states: list[State]) -> None:
    """trajectory.csv in Umbra's format: step, t_s, uav, x_m, y_m, z_m, heading_rad."""
    lines = ["step,t_s,uav,x_m,y_m,z_m,heading_rad"]
    for step, st in enumerate(states):
        for i, u in enumerate(s.uavs):
            x, y, z = (repr(float(v)) for v in st.position_m[i])
            lines.append(f"{step},{repr(step * s.slot_s)},{u.name},{x},{y},{z},{repr(wrap(float(st.heading_rad[i])))}")
    path.write_text("\n".join(lines) + "\n")


def read_trajectory(s: Scenario, path: Path) -> list[State]:
    """The states of a trajectory.csv written by Umbra (or write_trajectory)."""
    index = {u.name: i for i, u in enumerate(s.uavs)}
    rows: dict[int, State] = {}
    with open(path) as f:
        header = f.readline().strip().split(",")
        col = {name: k for k, name in enumerate(header)}
        for line in f:
            if not line.strip():
                continue
            v = line.strip().split(",")
            step = int(v[col["step"]])
            st = rows.setdefault(step, State(np.zeros((len(s.uavs), 3)), np.zeros(len(s.uavs))))
            i = index[v[col["uav"]]]
            st.position_m[i] = [float(v[col["x_m"]]), float(v[col["y_m"]]), float(v[col["z_m"]])]
            st.heading_rad[i] = float(v[col["heading_rad"]])
    return [rows[k] for k in sorted(rows)]


def controls_of(states: list[State]) -> tuple[np.ndarray, np.ndarray]:
    """Headings (N, L+1) unwrapped along the interval and altitudes (N, L) of states 0..L."""
    h = np.array([st.heading_rad for st in states]).T
    h = h[:, :1] + np.concatenate(
        (np.zeros((h.shape[0], 1)), np.cumsum(np.vectorize(wrap)(np.diff(h, axis=1)), axis=1)), axis=1
    )
    z = np.array([st.position_m[:, 2] for st in states[1:]]).T
    return h, z
