//! `hri_impedance.replay`: a run watched offline, one self-contained HTML file (beyond the
//! paper; `hri_api::replay`, the file `cargo xtask reproduce` writes as `replay.html`).

use crate::{PyRun, api_err};
use hri_api::replay::{Replay, ReplayRun, replay_dir, replay_of, title_of, write_replay};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use std::path::PathBuf;

/// A replay: its HTML (`html`), `save(path)`, and shown inline by Jupyter.
#[pyclass(module = "hri_impedance", name = "Replay", frozen)]
pub(crate) struct PyReplay {
    replay: Replay,
    html: String,
}

#[pymethods]
impl PyReplay {
    /// The whole file's text.
    #[getter]
    fn html(&self) -> &str {
        &self.html
    }

    /// The title (the study's pair stem, or the runs' names).
    #[getter]
    fn title(&self) -> &str {
        &self.replay.title
    }

    /// Write it to `path` whole or not at all.
    fn save(&self, path: PathBuf) -> PyResult<()> {
        write_replay(&self.replay, &path).map_err(api_err)
    }

    /// Jupyter's inline view: the file in a frame of its own.
    fn _repr_html_(&self) -> String {
        let escaped = self.html.replace('&', "&amp;").replace('"', "&quot;");
        format!(
            "<iframe srcdoc=\"{escaped}\" style=\"width: 100%; height: 720px; border: 1px solid \
             #ddd\" title=\"{}\"></iframe>",
            self.replay
                .title
                .replace('&', "&amp;")
                .replace('"', "&quot;")
        )
    }

    fn __repr__(&self) -> String {
        format!(
            "Replay(title={:?}, cases={}, bytes={})",
            self.replay.title,
            self.replay.cases.len(),
            self.html.len()
        )
    }
}

/// The replay of `runs`: a `Run`, a list of them (a study's pair: the adaptive run solid, the
/// fixed one as a ghost), or a run folder that `cargo xtask reproduce` wrote (its
/// `summary.json` and traces). With `path`, also written there whole or not at all.
#[pyfunction]
#[pyo3(signature = (runs, path = None, *, title = None))]
pub(crate) fn replay(
    py: Python<'_>,
    runs: &Bound<'_, PyAny>,
    path: Option<PathBuf>,
    title: Option<String>,
) -> PyResult<PyReplay> {
    let mut replay = if let Ok(dir) = runs.extract::<PathBuf>() {
        py.detach(|| replay_dir(&dir)).map_err(api_err)?
    } else {
        let list: Vec<PyRef<'_, PyRun>> = if let Ok(one) = runs.extract::<PyRef<'_, PyRun>>() {
            vec![one]
        } else {
            runs.extract().map_err(|_| {
                PyTypeError::new_err(
                    "replay(runs): give a Run, a list of Runs or a run folder (str or path)",
                )
            })?
        };
        let cases: Vec<ReplayRun<'_>> = list
            .iter()
            .map(|r| ReplayRun::new(&r.scenario, &r.run.trace, r.run.failure.as_ref()))
            .collect();
        let names: Vec<&str> = list.iter().map(|r| r.run.name.as_str()).collect();
        replay_of(&title_of(&names), &cases).map_err(api_err)?
    };
    if let Some(t) = title {
        replay.title = t;
    }
    let html = replay
        .to_html()
        .map_err(|e| api_err(hri_api::ApiError::config(e)))?;
    let out = PyReplay { replay, html };
    if let Some(p) = path {
        out.save(p)?;
    }
    Ok(out)
}
