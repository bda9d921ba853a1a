//! The team's errors: what the agents, the launcher and the merge can fail with.

use std::path::PathBuf;

/// Why an agent, the launcher or the merge of a team run failed.
#[derive(Debug, thiserror::Error)]
pub enum TeamError {
    /// Bad input: an option or a key of a file, named in the message.
    #[error("{0}")]
    Input(String),
    /// A file that could not be read, written or removed.
    #[error("{}: cannot {action}: {source}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// `read`, `write`, `create`…
        action: &'static str,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A socket, pipe or process operation that failed.
    #[error("{what}: {source}")]
    Io {
        /// What was being done.
        what: String,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A signing key that cannot be used.
    #[error("{}: {message}", path.display())]
    Key {
        /// The key file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// The operating system gave no random bytes for a key.
    #[error("cannot draw a signing key from the operating system: {0}")]
    Random(getrandom::Error),
    /// A message between the launcher and an agent that is not what the other side expects.
    #[error("the launcher's channel: {0}")]
    Handshake(String),
    /// An agent that did not start: it exited, or did not report its address in time.
    #[error("the agent of {uav} could not start: {reason}")]
    AgentStart {
        /// Its UAV.
        uav: String,
        /// What happened, with its last line of error output.
        reason: String,
    },
    /// An agent that failed during the mission (not killed by the launcher's fault injection).
    #[error("the agent of {uav} failed: {reason}")]
    AgentFailed {
        /// Its UAV.
        uav: String,
        /// Its exit and its last line of error output.
        reason: String,
    },
    /// Agents that were still running long after the mission's end.
    #[error("agents {} did not finish within {limit_s:.0} s; stopped them", uavs.join(", "))]
    Hung {
        /// Their UAVs.
        uavs: Vec<String>,
        /// The limit, s of wall time from the start.
        limit_s: f64,
    },
    /// Ctrl-C at the launcher.
    #[error("interrupted: stopped every agent; nothing written")]
    Interrupted,
    /// The agent's launcher is gone (its standard input closed).
    #[error("stopped: the launcher is gone")]
    Orphaned,
    /// An agent's log that cannot be read back.
    #[error("{}: line {line}: {message}", path.display())]
    Log {
        /// The log.
        path: PathBuf,
        /// The line, from 1.
        line: usize,
        /// What is wrong there.
        message: String,
    },
    /// A log that holds a state no vehicle can be in.
    #[error("`{uav}`: interval {interval}: a non-finite state")]
    NonFinite {
        /// The UAV.
        uav: String,
        /// The interval.
        interval: usize,
    },
    /// The scenario cannot be planned or flown.
    #[error(transparent)]
    Scenario(#[from] umbra::ScenarioError),
    /// The in-process vehicle failed.
    #[error("the vehicle: {0}")]
    Execution(#[from] umbra::execution::ExecutionError),
    /// An interval's problem could not be made from the team's boundary states.
    #[error(transparent)]
    Problem(#[from] umbra::plan::ProblemError),
    /// The planner refused an interval.
    #[error(transparent)]
    Plan(#[from] umbra::PlanError),
    /// A UAV's fallback loiter could not be flown.
    #[error(transparent)]
    Fallback(#[from] umbra::team::FallbackError),
    /// The evaluator failed on the merged trajectory.
    #[error(transparent)]
    Evaluate(#[from] umbra::evaluate::EvaluateError),
    /// An output file could not be formatted.
    #[error(transparent)]
    Format(#[from] umbra::format::FormatError),
    /// A value that cannot be written as JSON.
    #[error("JSON: {0}")]
    Json(#[from] serde_json::Error),
}

impl TeamError {
    /// Whether the error is the user's input (the CLI exits with 2 then).
    pub fn is_bad_input(&self) -> bool {
        matches!(self, TeamError::Input(_) | TeamError::Key { .. } | TeamError::Scenario(_))
    }

    /// An I/O error with what was being done.
    pub fn io(what: impl Into<String>, source: std::io::Error) -> Self {
        TeamError::Io { what: what.into(), source }
    }

    /// A file error.
    pub fn file(path: impl Into<PathBuf>, action: &'static str, source: std::io::Error) -> Self {
        TeamError::File { path: path.into(), action, source }
    }
}
