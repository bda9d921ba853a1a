//! The team file: where each agent listens and where the ground station listens, the one place
//! that configures the team's network (docs/team.md).
//!
//! ```toml
//! ground_station = "127.0.0.1:14550"   # optional: every agent also sends its stream here
//!
//! [[agent]]
//! uav = "uav1"                         # a UAV of the scenario, each exactly once
//! address = "127.0.0.1:24101"          # the agent listens here and sends from here
//! ```

use crate::error::TeamError;
use serde::{Deserialize, Serialize};
use std::net::SocketAddr;
use umbra::Scenario;

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    ground_station: Option<String>,
    agent: Vec<RawAgent>,
}

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawAgent {
    uav: String,
    address: String,
}

/// A team file, checked against a scenario: `addresses[i]` is UAV i's.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TeamFile {
    /// Where a ground station listens, if anywhere.
    pub ground_station: Option<SocketAddr>,
    /// Each UAV's address, in team order.
    pub addresses: Vec<SocketAddr>,
}

impl TeamFile {
    /// Reads `text` for `scenario`; errors name the key.
    pub fn parse(text: &str, scenario: &Scenario) -> Result<Self, TeamError> {
        Self::parse_raw(text, scenario).map_err(TeamError::Input)
    }

    fn parse_raw(text: &str, scenario: &Scenario) -> Result<Self, String> {
        let raw: Raw = toml::from_str(text).map_err(|e| e.to_string().trim_end().to_string())?;
        let addr = |key: &str, a: &str| -> Result<SocketAddr, String> {
            a.parse().map_err(|_| format!("key `{key}`: `{a}` is not an address IP:PORT"))
        };
        let ground_station = raw.ground_station.as_deref().map(|a| addr("ground_station", a)).transpose()?;
        let mut addresses: Vec<Option<SocketAddr>> = vec![None; scenario.uavs.len()];
        for (k, a) in raw.agent.iter().enumerate() {
            let i = scenario
                .uav_index(&a.uav)
                .ok_or_else(|| format!("key `agent[{k}].uav`: `{}` is not a UAV of the scenario", a.uav))?;
            if addresses[i].is_some() {
                return Err(format!("key `agent[{k}].uav`: `{}` is listed twice", a.uav));
            }
            let sa = addr(&format!("agent[{k}].address"), &a.address)?;
            if addresses.iter().flatten().any(|b| *b == sa) || ground_station == Some(sa) {
                return Err(format!("key `agent[{k}].address`: {sa} is used twice"));
            }
            addresses[i] = Some(sa);
        }
        let addresses = addresses
            .into_iter()
            .enumerate()
            .map(|(i, a)| a.ok_or_else(|| format!("key `agent`: no entry for `{}`", scenario.uavs[i].name)))
            .collect::<Result<_, _>>()?;
        Ok(Self { ground_station, addresses })
    }

    /// The file's text.
    pub fn to_toml(&self, scenario: &Scenario) -> String {
        let raw = Raw {
            ground_station: self.ground_station.map(|a| a.to_string()),
            agent: scenario
                .uavs
                .iter()
                .zip(&self.addresses)
                .map(|(u, a)| RawAgent { uav: u.name.clone(), address: a.to_string() })
                .collect(),
        };
        format!(
            "# Where each agent listens (and sends from), and where a ground station listens (docs/team.md).\n{}",
            toml::to_string(&raw).unwrap_or_default()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_team_file_round_trips_and_bad_ones_name_the_key() {
        let s = Scenario::from_toml_str(umbra::scenarios::CASE5).unwrap();
        let t = TeamFile {
            ground_station: Some("127.0.0.1:14550".parse().unwrap()),
            addresses: (0..3).map(|i| format!("127.0.0.1:{}", 24000 + i).parse().unwrap()).collect(),
        };
        assert_eq!(TeamFile::parse(&t.to_toml(&s), &s).unwrap(), t);
        let bad = |text: &str, key: &str| {
            let e = TeamFile::parse(text, &s).unwrap_err().to_string();
            assert!(e.contains(key), "{e}");
        };
        bad("[[agent]]\nuav = \"uav1\"\naddress = \"1.2.3.4:5\"\n", "no entry for `uav2`");
        bad("[[agent]]\nuav = \"uav9\"\naddress = \"1.2.3.4:5\"\n", "agent[0].uav");
        bad("[[agent]]\nuav = \"uav1\"\naddress = \"here\"\n", "agent[0].address");
        bad("ground_station = \"x\"\n[[agent]]\nuav = \"uav1\"\naddress = \"1.2.3.4:5\"\n", "ground_station");
        bad("colour = 1\n", "colour");
    }
}
