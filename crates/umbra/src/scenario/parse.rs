//! The TOML schema of scenario files, and errors that name the key and the line.

use super::parse_world::{
    RawArea, RawObstacle, RawWaypoint, area_of, node_track, obstacle_of, point_of, raw_area, raw_node, raw_obstacle,
};
use super::{
    Acceptance, Airspace, Channel, Criterion, Disguise, Eavesdropping, ExecutionKind, ExecutionParams, MissionParams,
    Node, NodeTracks, PlannerKind, PlannerParams, ReplanFrom, RrtSettings, Safety, Scenario, ScenarioError,
    SearchSettings, ThresholdChange, TreeSettings, Uav, WarmStart, params,
};
use crate::model::dynamics::UavState;
use crate::model::track::Track;
use serde::{Deserialize, Serialize};
use toml::de::{DeTable, DeValue};

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    name: String,
    mission: RawMission,
    airspace: RawAirspace,
    channel: RawChannel,
    eavesdropping: RawEavesdropping,
    disguise: RawDisguise,
    safety: RawSafety,
    planner: RawPlanner,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    execution: Option<RawExecution>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    origin: Option<RawOrigin>,
    uav: Vec<RawUav>,
    node: Vec<RawNode>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    obstacle: Vec<RawObstacle>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    operating_area: Option<RawArea>,
}

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawMission {
    intervals: usize,
    slots: usize,
    slot_s: f64,
    seed: u64,
}

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawAirspace {
    z_min_m: f64,
    z_max_m: f64,
}

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawChannel {
    tx_power_dbm: f64,
    noise_dbm: f64,
    reference_gain_db: f64,
    path_loss_exponent: f64,
    rician_k: f64,
    omega: f64,
}

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawEavesdropping {
    threshold_db: f64,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    schedule: Vec<RawThresholdChange>,
    #[serde(default = "default_criterion", skip_serializing_if = "is_mean")]
    criterion: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    outage_max: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    fading_draws: Option<usize>,
}

fn default_criterion() -> String {
    Criterion::Mean.name().to_string()
}

fn is_mean(c: &str) -> bool {
    c == Criterion::Mean.name()
}

fn default_node_tracks() -> String {
    super::params::NODE_TRACKS.default_word().to_string()
}

fn is_known(c: &str) -> bool {
    c == NodeTracks::Known.name()
}

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawThresholdChange {
    from_step: usize,
    threshold_db: f64,
}

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawDisguise {
    eta: f64,
}

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawSafety {
    d_safe_m: f64,
}

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawPlanner {
    kind: String,
    samples: usize,
    #[serde(default = "default_rrt_samples", skip_serializing_if = "is_default_rrt_samples")]
    rrt_samples: usize,
    paths: usize,
    combinations: usize,
    #[serde(default = "default_budget_nodes")]
    budget_nodes: u64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    budget_s: Option<f64>,
    #[serde(default = "default_warm_start")]
    warm_start: bool,
    #[serde(default = "default_relaxation_share", skip_serializing_if = "is_default_relaxation_share")]
    relaxation_share: f64,
    #[serde(default = "default_dual_rounds", skip_serializing_if = "is_default_dual_rounds")]
    dual_rounds: u32,
    #[serde(default = "default_dual_step", skip_serializing_if = "is_default_dual_step")]
    dual_step: f64,
    #[serde(default = "default_search_nodes")]
    search_nodes: u64,
    #[serde(default = "default_polish", skip_serializing_if = "is_default_polish")]
    polish: u32,
    #[serde(default = "default_polish_window", skip_serializing_if = "is_default_polish_window")]
    polish_window: usize,
    #[serde(default = "default_primitives", skip_serializing_if = "is_default_primitives")]
    primitives: usize,
    #[serde(default = "default_certify_intervals", skip_serializing_if = "is_default_certify_intervals")]
    certify_intervals: usize,
    #[serde(default, skip_serializing_if = "is_zero")]
    margin_db: f64,
    #[serde(default, skip_serializing_if = "is_zero")]
    margin_m: f64,
    #[serde(default, skip_serializing_if = "is_zero")]
    deviation_m: f64,
    #[serde(default = "default_node_tracks", skip_serializing_if = "is_known")]
    node_tracks: String,
    #[serde(default, skip_serializing_if = "is_false")]
    robust: bool,
    #[serde(default = "default_local", skip_serializing_if = "is_default_local")]
    local: bool,
}

fn default_local() -> bool {
    params::LOCAL.default_flag()
}

fn is_default_local(local: &bool) -> bool {
    *local == default_local()
}

/// `[execution]`: every key optional (defaults in [`ExecutionParams`]).
#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawExecution {
    #[serde(default = "default_execution_kind")]
    kind: String,
    #[serde(default = "default_fine_step_s")]
    fine_step_s: f64,
    #[serde(default)]
    wind_mps: f64,
    #[serde(default)]
    wind_dir_deg: f64,
    #[serde(default)]
    gust_mps: f64,
    #[serde(default = "default_gust_tau_s")]
    gust_tau_s: f64,
    #[serde(default)]
    noise_m: f64,
    #[serde(default = "default_replan_from", skip_serializing_if = "is_default_replan_from")]
    replan_from: String,
}

fn default_replan_from() -> String {
    super::params::REPLAN_FROM.default_word().to_string()
}

fn is_default_replan_from(r: &str) -> bool {
    r == super::params::REPLAN_FROM.default_word()
}

/// `[origin]`: the geodetic point at the local frame's origin (`model::geodetic`).
#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawOrigin {
    latitude_deg: f64,
    longitude_deg: f64,
    altitude_m: f64,
    #[serde(default, skip_serializing_if = "is_zero")]
    geoid_height_m: f64,
}

fn default_execution_kind() -> String {
    super::params::EXECUTION_KIND.default_word().to_string()
}

fn default_fine_step_s() -> f64 {
    ExecutionParams::DEFAULT_FINE_STEP_S
}

fn default_gust_tau_s() -> f64 {
    ExecutionParams::DEFAULT_GUST_TAU_S
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

fn default_search_nodes() -> u64 {
    RrtSettings::DEFAULT_SEARCH_NODES
}

fn default_rrt_samples() -> usize {
    RrtSettings::DEFAULT_SAMPLES
}

fn is_default_rrt_samples(r: &usize) -> bool {
    *r == RrtSettings::DEFAULT_SAMPLES
}

fn default_polish() -> u32 {
    RrtSettings::DEFAULT_POLISH
}

fn is_default_polish(p: &u32) -> bool {
    *p == RrtSettings::DEFAULT_POLISH
}

fn default_polish_window() -> usize {
    RrtSettings::DEFAULT_POLISH_WINDOW
}

fn is_default_polish_window(w: &usize) -> bool {
    *w == RrtSettings::DEFAULT_POLISH_WINDOW
}

fn default_primitives() -> usize {
    RrtSettings::DEFAULT_PRIMITIVES
}

fn is_default_primitives(p: &usize) -> bool {
    *p == RrtSettings::DEFAULT_PRIMITIVES
}

fn default_certify_intervals() -> usize {
    params::CERTIFY_INTERVALS.default_count() as usize
}

fn is_default_certify_intervals(h: &usize) -> bool {
    *h == (params::CERTIFY_INTERVALS.default_count() as usize)
}

fn default_budget_nodes() -> u64 {
    SearchSettings::DEFAULT_BUDGET_NODES
}

fn is_false(b: &bool) -> bool {
    !*b
}

fn default_warm_start() -> bool {
    super::params::WARM_START.default_flag()
}

fn default_relaxation_share() -> f64 {
    SearchSettings::default().relaxation_share
}

fn is_default_relaxation_share(v: &f64) -> bool {
    *v == default_relaxation_share()
}

fn default_dual_rounds() -> u32 {
    SearchSettings::default().dual_rounds
}

fn is_default_dual_rounds(v: &u32) -> bool {
    *v == default_dual_rounds()
}

fn default_dual_step() -> f64 {
    SearchSettings::default().dual_step
}

fn is_default_dual_step(v: &f64) -> bool {
    *v == default_dual_step()
}

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawUav {
    name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    position_m: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    position_geo: Option<Vec<f64>>,
    heading_rad: f64,
    speed_mps: f64,
    turn_rate_rps: f64,
    climb_rate_mps: f64,
    mean_distance_min_m: f64,
}

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawNode {
    pub(super) name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) position_m: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) position_geo: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) velocity_mps: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(super) track: Vec<RawWaypoint>,
}

/// The local position of a UAV or node given as `position_m` or as `position_geo`
/// ([lat°, lon°, altitude m above mean sea level], which needs `[origin]`), never both.
fn local_position(
    key: &str,
    position_m: Option<Vec<f64>>,
    position_geo: Option<Vec<f64>>,
    frame: Option<&crate::model::geodetic::EnuFrame>,
    metres: fn(&[f64]) -> Option<[f64; 3]>,
    shape: &str,
) -> Result<[f64; 3], ScenarioError> {
    match (position_m, position_geo) {
        (Some(_), Some(_)) => {
            Err(ScenarioError::new(format!("{key}.position_geo"), "give `position_m` or `position_geo`, not both"))
        }
        (None, None) => Err(ScenarioError::new(
            format!("{key}.position_m"),
            "missing: give `position_m` (metres) or `position_geo` ([latitude °, longitude °, altitude m], with [origin])",
        )),
        (Some(m), None) => metres(&m).ok_or_else(|| {
            ScenarioError::new(
                format!("{key}.position_m"),
                format!("must be {shape} in metres, got {} numbers", m.len()),
            )
        }),
        (None, Some(g)) => {
            let key = format!("{key}.position_geo");
            let Some(frame) = frame else {
                return Err(ScenarioError::new(
                    key,
                    "needs an [origin] table (latitude_deg, longitude_deg, altitude_m): without it there is no frame to place it in",
                ));
            };
            let &[lat, lon, alt] = g.as_slice() else {
                return Err(ScenarioError::new(
                    key,
                    format!(
                        "must be [latitude °, longitude °, altitude m above mean sea level], got {} numbers",
                        g.len()
                    ),
                ));
            };
            if !(lat.is_finite() && lon.is_finite() && alt.is_finite()) || lat.abs() > 90.0 || lon.abs() > 180.0 {
                return Err(ScenarioError::new(
                    key,
                    format!(
                        "[{lat}, {lon}, {alt}] is not a latitude in [−90, 90], a longitude in [−180, 180] and a finite altitude"
                    ),
                ));
            }
            let g = crate::model::geodetic::Geodetic { latitude_deg: lat, longitude_deg: lon, altitude_m: alt };
            Ok(frame.to_local(&g))
        }
    }
}

pub(super) fn from_toml_str(text: &str) -> Result<Scenario, ScenarioError> {
    let raw: RawScenario = toml::from_str(text).map_err(|e| {
        let span = e.span();
        let line = span.as_ref().map(|s| line_of(text, s.start));
        match span.clone().filter(|_| e.message().starts_with("duplicate key")) {
            // The document does not parse, so `key_at` cannot find the key: name it from the
            // span (the repeated key) and the table it sits in.
            Some(s) => {
                let name = text.get(s.clone()).unwrap_or_default().trim();
                let table = table_at(text, s.start);
                let key = if table.is_empty() { name.to_string() } else { format!("{table}.{name}") };
                ScenarioError { message: format!("duplicate key `{key}`: give each key once"), key, line }
            }
            None => ScenarioError {
                key: span.as_ref().map(|s| key_at(text, s.start)).unwrap_or_default(),
                line,
                message: schema_words(e.message()),
            },
        }
    })?;
    convert(raw).and_then(|s| s.validate().map(|()| s)).map_err(|mut e| {
        if e.line.is_none() {
            e.line = line_of_key(text, &e.key);
        }
        e
    })
}

fn convert(raw: RawScenario) -> Result<Scenario, ScenarioError> {
    let kind = PlannerKind::from_name(&raw.planner.kind).ok_or_else(|| {
        ScenarioError::new(
            "planner.kind",
            format!("unknown planner `{}`; expected one of: {}", raw.planner.kind, PlannerKind::names()),
        )
    })?;
    let execution = match raw.execution {
        None => ExecutionParams::default(),
        Some(x) => ExecutionParams {
            kind: ExecutionKind::from_name(&x.kind).ok_or_else(|| {
                ScenarioError::new(
                    "execution.kind",
                    format!("unknown execution `{}`; expected one of: {}", x.kind, ExecutionKind::names()),
                )
            })?,
            fine_step_s: x.fine_step_s,
            wind_mps: x.wind_mps,
            wind_dir_deg: x.wind_dir_deg,
            gust_mps: x.gust_mps,
            gust_tau_s: x.gust_tau_s,
            noise_m: x.noise_m,
            replan_from: ReplanFrom::from_name(&x.replan_from).ok_or_else(|| {
                ScenarioError::new(
                    "execution.replan_from",
                    format!("unknown choice `{}`; expected one of: {}", x.replan_from, ReplanFrom::NAMES.join(", ")),
                )
            })?,
        },
    };
    let origin = match raw.origin {
        None => None,
        Some(o) => {
            let origin = crate::model::geodetic::Origin {
                latitude_deg: o.latitude_deg,
                longitude_deg: o.longitude_deg,
                altitude_m: o.altitude_m,
                geoid_height_m: o.geoid_height_m,
            };
            origin.check().map_err(|(k, m)| ScenarioError::new(format!("origin.{k}"), m))?;
            Some(origin)
        }
    };
    let frame = origin.map(crate::model::geodetic::EnuFrame::new);
    let mut uavs = Vec::with_capacity(raw.uav.len());
    for (i, u) in raw.uav.into_iter().enumerate() {
        let position_m = local_position(
            &format!("uav[{i}]"),
            u.position_m,
            u.position_geo,
            frame.as_ref(),
            |m| <[f64; 3]>::try_from(m).ok(),
            "[x, y, z]",
        )?;
        uavs.push(Uav {
            name: u.name,
            start: UavState { position_m, heading_rad: u.heading_rad },
            speed_mps: u.speed_mps,
            turn_rate_rps: u.turn_rate_rps,
            climb_rate_mps: u.climb_rate_mps,
            mean_distance_min_m: u.mean_distance_min_m,
        });
    }
    let mut nodes = Vec::with_capacity(raw.node.len());
    for (j, mut n) in raw.node.into_iter().enumerate() {
        let track = node_track(j, &mut n)?;
        let waypoints = matches!(track, Some(Track::Waypoints(_)));
        // With waypoints the position at t = 0 is the track's; `position_m`, if given, must agree.
        let given = (n.position_m.is_some() || n.position_geo.is_some() || !waypoints)
            .then(|| {
                local_position(
                    &format!("node[{j}]"),
                    n.position_m,
                    n.position_geo,
                    frame.as_ref(),
                    point_of,
                    "[x, y] or [x, y, z]",
                )
            })
            .transpose()?;
        let (position_m, track) = match track {
            Some(Track::Velocity { velocity_mps, .. }) => {
                let p = given.unwrap_or_default();
                (p, Some(Track::Velocity { start_m: p, velocity_mps }))
            }
            Some(t @ Track::Waypoints(_)) => {
                let at0 = t.at(0.0);
                if let Some(p) = given
                    && crate::model::distance(&p, &at0) > 1e-6
                {
                    return Err(ScenarioError::new(
                        format!("node[{j}].position_m"),
                        format!("{p:?} is not the track's position at t = 0, {at0:?}: omit it, or give the track's"),
                    ));
                }
                (at0, Some(t))
            }
            None => (given.unwrap_or_default(), None),
        };
        nodes.push(Node { name: n.name, position_m, track });
    }
    let obstacles = raw.obstacle.into_iter().enumerate().map(|(k, o)| obstacle_of(k, o)).collect::<Result<_, _>>()?;
    let operating_area = raw.operating_area.map(|a| area_of(a, frame.as_ref())).transpose()?;
    let criterion = match (raw.eavesdropping.criterion.as_str(), raw.eavesdropping.outage_max) {
        ("mean", None) => Criterion::Mean,
        ("mean", Some(_)) => {
            return Err(ScenarioError::new("eavesdropping.outage_max", "applies only with criterion = \"outage\""));
        }
        ("outage", Some(max)) => Criterion::Outage { max },
        ("outage", None) => {
            return Err(ScenarioError::new(
                "eavesdropping.outage_max",
                "missing: criterion = \"outage\" needs outage_max = ε (e.g. 0.05)",
            ));
        }
        (other, _) => {
            return Err(ScenarioError::new(
                "eavesdropping.criterion",
                format!("unknown criterion `{other}`; expected mean or outage"),
            ));
        }
    };
    let node_tracks = match raw.planner.node_tracks.as_str() {
        "known" => NodeTracks::Known,
        "unknown" => NodeTracks::Unknown,
        other => {
            return Err(ScenarioError::new(
                "planner.node_tracks",
                format!("unknown value `{other}`; expected known or unknown"),
            ));
        }
    };
    Ok(Scenario {
        name: raw.name,
        mission: MissionParams {
            intervals: raw.mission.intervals,
            slots: raw.mission.slots,
            slot_s: raw.mission.slot_s,
            seed: raw.mission.seed,
        },
        airspace: Airspace { z_min_m: raw.airspace.z_min_m, z_max_m: raw.airspace.z_max_m },
        channel: Channel {
            tx_power_dbm: raw.channel.tx_power_dbm,
            noise_dbm: raw.channel.noise_dbm,
            reference_gain_db: raw.channel.reference_gain_db,
            path_loss_exponent: raw.channel.path_loss_exponent,
            rician_k: raw.channel.rician_k,
            omega: raw.channel.omega,
        },
        eavesdropping: Eavesdropping {
            threshold_db: raw.eavesdropping.threshold_db,
            schedule: raw
                .eavesdropping
                .schedule
                .into_iter()
                .map(|c| ThresholdChange { from_step: c.from_step, threshold_db: c.threshold_db })
                .collect(),
            criterion,
            fading_draws: raw.eavesdropping.fading_draws.unwrap_or(Eavesdropping::DEFAULT_FADING_DRAWS),
        },
        disguise: Disguise { eta: raw.disguise.eta },
        safety: Safety { d_safe_m: raw.safety.d_safe_m },
        planner: PlannerParams {
            kind,
            tree: TreeSettings {
                samples: raw.planner.samples,
                paths: raw.planner.paths,
                combinations: raw.planner.combinations,
            },
            rrt: RrtSettings {
                samples: raw.planner.rrt_samples,
                search_nodes: raw.planner.search_nodes,
                polish: raw.planner.polish,
                polish_window: raw.planner.polish_window,
                primitives: raw.planner.primitives,
                deviation_m: raw.planner.deviation_m,
                acceptance: Acceptance::robust_if(raw.planner.robust),
                local: raw.planner.local,
            },
            search: SearchSettings {
                budget_nodes: raw.planner.budget_nodes,
                budget_s: raw.planner.budget_s,
                warm_start: WarmStart::heuristic_if(raw.planner.warm_start),
                relaxation_share: raw.planner.relaxation_share,
                dual_rounds: raw.planner.dual_rounds,
                dual_step: raw.planner.dual_step,
            },
            margin_db: raw.planner.margin_db,
            margin_m: raw.planner.margin_m,
            node_tracks,
            certify_intervals: raw.planner.certify_intervals,
        },
        execution,
        origin,
        uavs,
        nodes,
        obstacles,
        operating_area,
    })
}

pub(super) fn to_toml_string(s: &Scenario) -> String {
    let raw = RawScenario {
        name: s.name.clone(),
        mission: RawMission {
            intervals: s.mission.intervals,
            slots: s.mission.slots,
            slot_s: s.mission.slot_s,
            seed: s.mission.seed,
        },
        airspace: RawAirspace { z_min_m: s.airspace.z_min_m, z_max_m: s.airspace.z_max_m },
        channel: RawChannel {
            tx_power_dbm: s.channel.tx_power_dbm,
            noise_dbm: s.channel.noise_dbm,
            reference_gain_db: s.channel.reference_gain_db,
            path_loss_exponent: s.channel.path_loss_exponent,
            rician_k: s.channel.rician_k,
            omega: s.channel.omega,
        },
        eavesdropping: RawEavesdropping {
            threshold_db: s.eavesdropping.threshold_db,
            schedule: s
                .eavesdropping
                .schedule
                .iter()
                .map(|c| RawThresholdChange { from_step: c.from_step, threshold_db: c.threshold_db })
                .collect(),
            criterion: s.eavesdropping.criterion.name().to_string(),
            outage_max: s.eavesdropping.criterion.outage_max(),
            fading_draws: (s.eavesdropping.fading_draws != Eavesdropping::DEFAULT_FADING_DRAWS)
                .then_some(s.eavesdropping.fading_draws),
        },
        disguise: RawDisguise { eta: s.disguise.eta },
        safety: RawSafety { d_safe_m: s.safety.d_safe_m },
        planner: RawPlanner {
            kind: s.planner.kind.name().to_string(),
            samples: s.planner.tree.samples,
            paths: s.planner.tree.paths,
            combinations: s.planner.tree.combinations,
            budget_nodes: s.planner.search.budget_nodes,
            budget_s: s.planner.search.budget_s,
            warm_start: s.planner.search.warm_start.is_heuristic(),
            relaxation_share: s.planner.search.relaxation_share,
            dual_rounds: s.planner.search.dual_rounds,
            dual_step: s.planner.search.dual_step,
            search_nodes: s.planner.rrt.search_nodes,
            rrt_samples: s.planner.rrt.samples,
            polish: s.planner.rrt.polish,
            polish_window: s.planner.rrt.polish_window,
            primitives: s.planner.rrt.primitives,
            certify_intervals: s.planner.certify_intervals,
            margin_db: s.planner.margin_db,
            margin_m: s.planner.margin_m,
            deviation_m: s.planner.rrt.deviation_m,
            node_tracks: s.planner.node_tracks.name().to_string(),
            robust: s.planner.rrt.acceptance.is_robust(),
            local: s.planner.rrt.local,
        },
        // Written only when it differs from the default, so scenarios without it round-trip
        // to the same text.
        execution: (s.execution != ExecutionParams::default()).then(|| RawExecution {
            kind: s.execution.kind.name().to_string(),
            fine_step_s: s.execution.fine_step_s,
            wind_mps: s.execution.wind_mps,
            wind_dir_deg: s.execution.wind_dir_deg,
            gust_mps: s.execution.gust_mps,
            gust_tau_s: s.execution.gust_tau_s,
            noise_m: s.execution.noise_m,
            replan_from: s.execution.replan_from.name().to_string(),
        }),
        origin: s.origin.map(|o| RawOrigin {
            latitude_deg: o.latitude_deg,
            longitude_deg: o.longitude_deg,
            altitude_m: o.altitude_m,
            geoid_height_m: o.geoid_height_m,
        }),
        uav: s
            .uavs
            .iter()
            .map(|u| RawUav {
                name: u.name.clone(),
                position_m: Some(u.start.position_m.to_vec()),
                position_geo: None,
                heading_rad: u.start.heading_rad,
                speed_mps: u.speed_mps,
                turn_rate_rps: u.turn_rate_rps,
                climb_rate_mps: u.climb_rate_mps,
                mean_distance_min_m: u.mean_distance_min_m,
            })
            .collect(),
        node: s.nodes.iter().map(raw_node).collect(),
        obstacle: s.obstacles.iter().map(raw_obstacle).collect(),
        operating_area: s.operating_area.as_ref().map(raw_area),
    };
    toml::to_string(&raw).unwrap_or_else(|e| format!("# could not write the scenario as TOML: {e}\n"))
}

/// 1-based line of a byte offset.
fn line_of(text: &str, offset: usize) -> usize {
    text.as_bytes()[..offset.min(text.len())].iter().filter(|&&b| b == b'\n').count() + 1
}

/// The table that the line at `offset` belongs to, from the last header above it: `""` for the
/// top level, `mission` for `[mission]`, `uav[1]` for the second `[[uav]]`. Reads lines only, so
/// it works on a document that does not parse.
fn table_at(text: &str, offset: usize) -> String {
    let before = &text[..offset.min(text.len())];
    let headers: Vec<&str> = before
        .lines()
        .map(|l| l.split('#').next().unwrap_or_default().trim())
        .filter(|l| l.starts_with('[') && l.ends_with(']'))
        .collect();
    let Some(last) = headers.last() else { return String::new() };
    match last.strip_prefix("[[").and_then(|l| l.strip_suffix("]]")) {
        Some(name) => {
            let name = name.trim();
            let index = headers
                .iter()
                .filter(|h| h.strip_prefix("[[").and_then(|l| l.strip_suffix("]]")).map(str::trim) == Some(name))
                .count()
                - 1;
            format!("{name}[{index}]")
        }
        None => last[1..last.len() - 1].trim().to_string(),
    }
}

/// A deserialiser's message in the scenario's words: the parser's internal struct names
/// (`expected struct RawMission`) become "a table".
fn schema_words(message: &str) -> String {
    let mut out = String::with_capacity(message.len());
    let mut rest = message;
    while let Some(i) = rest.find("struct Raw") {
        out.push_str(&rest[..i]);
        rest = rest[i + "struct Raw".len()..].trim_start_matches(|c: char| c.is_ascii_alphanumeric());
        out.push_str("a table");
    }
    out.push_str(rest);
    out
}

/// The dotted key path whose key, value or table header is the smallest span holding `offset`.
fn key_at(text: &str, offset: usize) -> String {
    let Ok(doc) = DeTable::parse(text) else { return String::new() };
    let mut best: Option<(usize, String)> = None;
    visit(doc.get_ref(), "", &mut |path, span| {
        if span.contains(&offset) || span.start == offset {
            let len = span.len();
            if best.as_ref().is_none_or(|(l, _)| len <= *l) {
                best = Some((len, path.to_string()));
            }
        }
    });
    best.map(|(_, p)| p).unwrap_or_default()
}

/// The 1-based line of a dotted key path such as `uav[1].speed_mps` or `node[0].position_m (x)`.
pub(super) fn line_of_key(text: &str, key: &str) -> Option<usize> {
    let key = key.split(' ').next().unwrap_or(key);
    let doc = DeTable::parse(text).ok()?;
    let mut found = None;
    visit(doc.get_ref(), "", &mut |path, span| {
        if found.is_none() && path == key {
            found = Some(span.start);
        }
    });
    found.map(|o| line_of(text, o))
}

/// Calls `f` with every key path and span (key spans first, then value spans) in document order.
fn visit(table: &DeTable<'_>, prefix: &str, f: &mut dyn FnMut(&str, std::ops::Range<usize>)) {
    for (k, v) in table.iter() {
        let path = if prefix.is_empty() { k.get_ref().to_string() } else { format!("{prefix}.{}", k.get_ref()) };
        f(&path, k.span());
        f(&path, v.span());
        match v.get_ref() {
            DeValue::Table(t) => visit(t, &path, f),
            DeValue::Array(items) => {
                for (i, item) in items.iter().enumerate() {
                    let item_path = format!("{path}[{i}]");
                    f(&item_path, item.span());
                    if let DeValue::Table(t) = item.get_ref() {
                        visit(t, &item_path, f);
                    }
                }
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_paths_name_array_elements() {
        let text = "name = 'x'\n[[uav]]\nname = 'a'\n[[uav]]\nname = 'b'\nspeed_mps = 'fast'\n";
        assert_eq!(line_of_key(text, "uav[1].speed_mps"), Some(6));
        assert_eq!(line_of_key(text, "uav[0].name"), Some(3));
        assert_eq!(line_of_key(text, "uav[1]"), Some(4));
        let off = text.find("'fast'").unwrap();
        assert_eq!(key_at(text, off), "uav[1].speed_mps");
    }

    #[test]
    fn a_duplicate_key_is_named_with_its_table_and_line() {
        let case5 = crate::scenarios::CASE5;
        // The second `[[uav]]` gets its speed twice, on the line after the first.
        let (at, line) = case5.match_indices("[[uav]]").nth(1).map(|(i, _)| (i, line_of(case5, i))).unwrap();
        let speed = at + case5[at..].find("speed_mps").unwrap();
        let speed_line = line_of(case5, speed);
        let eol = speed + case5[speed..].find('\n').unwrap() + 1;
        let text = format!("{}speed_mps = 9.0\n{}", &case5[..eol], &case5[eol..]);
        let e = from_toml_str(&text).unwrap_err();
        assert_eq!(e.key, "uav[1].speed_mps", "{e}");
        assert_eq!(e.line, Some(speed_line + 1), "second uav table at line {line}: {e}");
        assert_eq!(e.message, "duplicate key `uav[1].speed_mps`: give each key once");
        // At the top level: the scenario's own `name` comes second.
        let text = format!("name = \"x\"\n{case5}");
        let e = from_toml_str(&text).unwrap_err();
        assert_eq!(
            (e.key.as_str(), e.line),
            ("name", Some(line_of(case5, case5.find("\nname").unwrap() + 1) + 1)),
            "{e}"
        );
    }

    #[test]
    fn schema_words_hide_the_parser_structs() {
        assert_eq!(
            schema_words("invalid type: integer `5`, expected struct RawMission"),
            "invalid type: integer `5`, expected a table"
        );
        assert_eq!(schema_words("missing field `name`"), "missing field `name`");
        assert_eq!(table_at("a = 1\n[[uav]]\nx = 1\n[[uav]]\n# [y]\nx = 2\n", 40), "uav[1]");
        assert_eq!(table_at("[mission] # c\nslots = 1\n", 20), "mission");
        assert_eq!(table_at("a = 1\n", 3), "");
    }
}
