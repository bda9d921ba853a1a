//! The declarations of the model's scalar keys: `[mission]`, `[airspace]`, `[channel]`,
//! `[eavesdropping]`, `[disguise]` and `[safety]`. Every one is required; the ranges are the
//! ones within which Umbra's distances, angles and SNRs stay finite.

use super::{Default, Param, Range, above, at_least, count};
use crate::scenario::limits;

const fn any_up_to(max: f64) -> Range {
    at_least(f64::NEG_INFINITY, max)
}

const fn required(key: &'static str, symbol: &'static str, unit: &'static str, range: Range) -> Param {
    Param { key, symbol, label: "", unit, range, default: Default::Required, applies_to: "model", doc: "" }
}

/// `mission.intervals`.
pub const INTERVALS: Param = Param {
    label: "K, intervals",
    doc: "Intervals the mission flies, each planned in receding horizon.",
    ..required("mission.intervals", "K", "", count(1, u32::MAX as usize))
};
/// `mission.slots`.
pub const SLOTS: Param = Param {
    label: "L, slots per interval",
    doc: "Slots per interval; (10) and (11) hold at every slot, (12) over each interval.",
    ..required("mission.slots", "L", "", count(1, limits::MAX_SLOTS))
};
/// `mission.slot_s`.
pub const SLOT_S: Param = Param {
    label: "slot length τ",
    doc: "Length of one slot, over which a UAV keeps its turn and climb (13).",
    ..required("mission.slot_s", "τ", "s", above(0.0, limits::MAX_SLOT_S))
};
/// `mission.seed`.
pub const SEED: Param = Param {
    doc: "The scenario seed, from which every random stream is derived.",
    ..required("mission.seed", "", "", count(0, usize::MAX))
};
/// `airspace.z_min_m`.
pub const Z_MIN_M: Param = Param {
    label: "lowest altitude",
    doc: "Lowest altitude a UAV may fly; below z_max_m.",
    ..required("airspace.z_min_m", "z_min", "m", any_up_to(limits::MAX_EXTENT_M))
};
/// `airspace.z_max_m`.
pub const Z_MAX_M: Param = Param {
    label: "highest altitude",
    doc: "Highest altitude a UAV may fly; above z_min_m.",
    ..required("airspace.z_max_m", "z_max", "m", any_up_to(limits::MAX_EXTENT_M))
};
/// `channel.tx_power_dbm`.
pub const TX_POWER_DBM: Param = Param {
    label: "transmit power P",
    doc: "Transmit power of the ground nodes.",
    ..required("channel.tx_power_dbm", "P", "dBm", any_up_to(limits::MAX_LEVEL_DB))
};
/// `channel.noise_dbm`.
pub const NOISE_DBM: Param = Param {
    label: "noise power σ0²",
    doc: "Noise power at the UAVs' receivers.",
    ..required("channel.noise_dbm", "σ0²", "dBm", any_up_to(limits::MAX_LEVEL_DB))
};
/// `channel.reference_gain_db`.
pub const REFERENCE_GAIN_DB: Param = Param {
    label: "gain at 1 m G0",
    doc: "Channel power gain at 1 m (the paper leaves it out; free space at 2.4 GHz is −40 dB).",
    ..required("channel.reference_gain_db", "G0", "dB", any_up_to(limits::MAX_LEVEL_DB))
};
/// `channel.path_loss_exponent`.
pub const PATH_LOSS_EXPONENT: Param = Param {
    label: "path-loss exponent a",
    doc: "Path-loss exponent of the large-scale fading d^-a.",
    ..required("channel.path_loss_exponent", "a", "", above(0.0, limits::MAX_PATH_LOSS_EXPONENT))
};
/// `channel.rician_k`.
pub const RICIAN_K: Param = Param {
    label: "Rician factor K",
    doc: "Rician factor of the small-scale fading (paper: 10).",
    ..required("channel.rician_k", "K", "", at_least(0.0, 1e6))
};
/// `channel.omega`.
pub const OMEGA: Param = Param {
    label: "mean gain Ω",
    doc: "Mean small-scale power gain Ω of the Rician fading.",
    ..required("channel.omega", "Ω", "", above(0.0, 1e12))
};
/// `eavesdropping.threshold_db`.
pub const THRESHOLD_DB: Param = Param {
    label: "threshold C",
    doc: "The threshold C that every node's combined SNR F_j meets at every slot (10).",
    ..required("eavesdropping.threshold_db", "C", "dB", any_up_to(limits::MAX_LEVEL_DB))
};
/// `disguise.eta`.
pub const ETA: Param = Param {
    label: "angle weight η",
    doc: "Weight of the angle's rate against the distance's in the disguise (7).",
    ..required("disguise.eta", "η", "", above(0.0, 1e9))
};
/// `safety.d_safe_m`.
pub const D_SAFE_M: Param = Param {
    label: "d_safe",
    doc: "Safety distance that UAVs keep from each other (11).",
    ..required("safety.d_safe_m", "d_safe", "m", at_least(0.0, limits::MAX_EXTENT_M))
};
/// `uav[i].speed_mps`, in every `[[uav]]` table.
pub const SPEED_MPS: Param = Param {
    label: "speed V",
    doc: "The UAV's constant speed V_i (13).",
    ..required("uav.speed_mps", "V_i", "m/s", above(0.0, limits::MAX_RATE))
};
/// `uav[i].turn_rate_rps`, in every `[[uav]]` table.
pub const TURN_RATE_RPS: Param = Param {
    label: "turn rate U",
    doc: "The UAV's turn rate U_i: each slot it turns by −U_i, 0 or U_i (13).",
    ..required("uav.turn_rate_rps", "U_i", "rad/s", above(0.0, limits::MAX_RATE))
};
/// `uav[i].climb_rate_mps`, in every `[[uav]]` table.
pub const CLIMB_RATE_MPS: Param = Param {
    label: "climb rate W",
    doc: "The UAV's climb rate W_i: each slot it climbs at −W_i, 0 or W_i (13).",
    ..required("uav.climb_rate_mps", "W_i", "m/s", above(0.0, limits::MAX_RATE))
};
/// `uav[i].mean_distance_min_m`, in every `[[uav]]` table.
pub const MEAN_DISTANCE_MIN_M: Param = Param {
    label: "mean distance D",
    doc: "D_i, the mean distance the UAV keeps from every node over each interval (12).",
    ..required("uav.mean_distance_min_m", "D_i", "m", above(0.0, limits::MAX_EXTENT_M))
};
