//! `umbra formats`: every output file's declaration (umbra::format::schema), as the library
//! and the team crate declare them.

use anyhow::Result;
use umbra::format::schema::{self, FileFormat};

/// Every declared file: the library's, then the team's. A team's metrics.json declaration
/// (beside team.csv) comes before the run's.
pub fn all() -> Vec<FileFormat> {
    umbra_team::merge::FILES.iter().chain(schema::FILES).copied().collect()
}

/// `umbra formats [--json]`.
pub fn formats(json: bool) -> Result<()> {
    let files = all();
    let text = if json { schema::json(&files) } else { schema::text(&files) };
    out!("{text}");
    Ok(())
}
