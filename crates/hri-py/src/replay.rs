//! `hri_impedance.replay`: a run watched offline, one self-contained HTML file (beyond the
//! paper; `hri_api::replay`, the file `cargo xtask reproduce` writes as `replay.html`).

use crate::{PyRun, PyScenario, api_err};
use hri_api::Trace;
use hri_api::replay::{ReplayRun, replay_dir, replay_of, title_of, trace_from_columns, write_html};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// What `replay` was given of one run: a `Run`, or a run driven outside the library (its
/// scenario, the trace of its columns, its stop).
enum Given<'py> {
    Run(PyRef<'py, PyRun>),
    Driven(PyRef<'py, PyScenario>, Trace, Option<(f64, String)>),
}

impl Given<'_> {
    fn as_run(&self) -> ReplayRun<'_> {
        match self {
            Given::Run(r) => ReplayRun::new(&r.scenario, &r.run.trace, r.run.failure.as_ref()),
            Given::Driven(s, trace, stop) => ReplayRun::driven(&s.scenario, trace, stop.clone()),
        }
    }
}

const WHAT: &str = "replay(runs): give a Run, a (Scenario, {channel: array}[, (t_s, message)]) \
                    of a run driven elsewhere, a list of them, or a run folder (str or path)";

/// A run driven outside the library: its scenario, its columns, its stop.
type Driven<'py> = (
    PyRef<'py, PyScenario>,
    BTreeMap<String, Vec<f64>>,
    Option<(f64, String)>,
);

/// One run: a `Run`, or a scenario with the traces of a run driven outside the library.
fn given<'py>(item: &Bound<'py, PyAny>) -> PyResult<Given<'py>> {
    if let Ok(run) = item.extract::<PyRef<'py, PyRun>>() {
        return Ok(Given::Run(run));
    }
    let (scenario, columns, stop): Driven<'py> = if let Ok((s, c)) = item.extract() {
        (s, c, None)
    } else {
        let (s, c, f) = item.extract().map_err(|_| PyTypeError::new_err(WHAT))?;
        (s, c, Some(f))
    };
    let columns: Vec<(String, Vec<f64>)> = columns.into_iter().collect();
    let trace = trace_from_columns(&scenario.scenario, &columns).map_err(api_err)?;
    Ok(Given::Driven(scenario, trace, stop))
}

/// A replay: its HTML (`html`), `save(path)`, and shown inline by Jupyter.
#[pyclass(module = "hri_impedance", name = "Replay", frozen)]
pub(crate) struct PyReplay {
    title: String,
    cases: usize,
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
        &self.title
    }

    /// Write it to `path` whole or not at all.
    fn save(&self, path: PathBuf) -> PyResult<()> {
        write_html(&self.html, &path).map_err(api_err)
    }

    /// Jupyter's inline view: the file in a frame of its own.
    fn _repr_html_(&self) -> String {
        let escaped = self.html.replace('&', "&amp;").replace('"', "&quot;");
        format!(
            "<iframe srcdoc=\"{escaped}\" style=\"width: 100%; height: 720px; border: 1px solid \
             #ddd\" title=\"{}\"></iframe>",
            self.title.replace('&', "&amp;").replace('"', "&quot;")
        )
    }

    fn __repr__(&self) -> String {
        format!(
            "Replay(title={:?}, cases={}, bytes={})",
            self.title,
            self.cases,
            self.html.len()
        )
    }
}

/// The replay of `runs`: a `Run`, a run driven outside the library as `(Scenario, {channel:
/// array})` (and its stop `(t_s, message)`), a list of them (a study's pair: the adaptive run
/// solid, the fixed one as a ghost), or a run folder that `cargo xtask reproduce` wrote (its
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
        let items: Vec<Bound<'_, PyAny>> = if runs.extract::<PyRef<'_, PyRun>>().is_ok()
            || runs
                .extract::<(PyRef<'_, PyScenario>, Bound<'_, PyAny>)>()
                .is_ok()
            || runs
                .extract::<(PyRef<'_, PyScenario>, Bound<'_, PyAny>, Bound<'_, PyAny>)>()
                .is_ok()
        {
            vec![runs.clone()]
        } else {
            runs.extract().map_err(|_| PyTypeError::new_err(WHAT))?
        };
        let given = items.iter().map(given).collect::<PyResult<Vec<_>>>()?;
        let cases: Vec<ReplayRun<'_>> = given.iter().map(Given::as_run).collect();
        let names: Vec<&str> = cases.iter().map(|c| c.scenario.name()).collect();
        replay_of(&title_of(&names), &cases).map_err(api_err)?
    };
    if let Some(t) = title {
        replay.title = t;
    }
    let html = replay
        .to_html()
        .map_err(|e| api_err(hri_api::ApiError::config(e)))?;
    let out = PyReplay {
        title: replay.title,
        cases: replay.cases.len(),
        html,
    };
    if let Some(p) = path {
        out.save(p)?;
    }
    Ok(out)
}
