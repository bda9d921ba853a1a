//! The outage probability of one Rician link against SciPy's non-central χ² (an independent
//! implementation of the Marcum-Q closed form), through tools/outage_reference.py.

use crate::python_env;

use std::path::Path;

#[test]
fn one_link_outage_agrees_with_scipy_ncx2_to_1e_9() {
    let Some(python) = python_env::python("outage::one_link_outage_agrees_with_scipy_ncx2_to_1e_9") else { return };
    let mut values = Vec::new();
    for k in [0.0, 0.5, 1.0, 2.0, 5.0, 10.0, 15.0, 25.0, 40.0, 60.0, 100.0] {
        for q in [1e-3, 0.01, 0.05, 0.1, 0.2, 0.3, 0.45, 0.6, 0.75, 0.9, 1.0, 1.1, 1.3, 1.7, 2.5, 4.0] {
            // One link of mean SNR 1/q against C = 1: P(y' < q).
            let p = umbra::model::outage::outage_probability(&[1.0 / q], k, 1.0);
            values.push(serde_json::json!({ "k": k, "q": q, "p": p }));
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("values.json");
    std::fs::write(&file, serde_json::to_string(&values).unwrap()).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tools/outage_reference.py");
    let o = std::process::Command::new(python).arg(script).arg(&file).output().expect("python runs");
    let (out, err) = (String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success(), "{out}{err}");
    eprintln!("{err}");
}
