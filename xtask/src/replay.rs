//! `replay.html` beside a study's results (beyond the paper): every run of the command in one
//! self-contained file (`hri_api::replay`, `hri-replay`), unless `--no-replay`.

use anyhow::{Context, Result};
use hri_api::replay::{ReplayRun, replay_of};
use hri_output::RunOutputs;
use hri_scenarios::ScenarioRun;
use std::time::Instant;

/// The file's name in the output folder.
pub(crate) const FILE: &str = "replay.html";

/// The replay's files added to `planned`: the replay, and with `screenshots_at` (the longest
/// final time) its screenshots.
pub(crate) fn plan(screenshots_at: Option<f64>, planned: &mut Vec<String>) {
    planned.push(FILE.to_string());
    if let Some(t_final) = screenshots_at {
        planned.extend(crate::browser::files(t_final));
    }
}

/// Write the replay; with `screenshots_at` (the longest final time), open it in a browser,
/// check it and save its screenshots.
pub(crate) fn finish<const M: usize>(
    outputs: &RunOutputs,
    scenarios: &[hri_api::Scenario],
    runs: &[ScenarioRun<M>],
    screenshots_at: Option<f64>,
) -> Result<()> {
    let html = write(outputs, scenarios, runs)?;
    if let Some(t_final) = screenshots_at {
        let stopped: Vec<String> = runs
            .iter()
            .filter(|r| r.failure.is_some())
            .map(|r| r.name.clone())
            .collect();
        crate::browser::check(outputs, &html, t_final, &stopped)?;
    }
    Ok(())
}

/// Write the replay of `runs` (each of the scenario `scenarios[i]`) into `outputs`, whole or
/// not at all, titled by the study's pair stem (or the runs' names); says its size and the time
/// it took; returns its path.
fn write<const M: usize>(
    outputs: &RunOutputs,
    scenarios: &[hri_api::Scenario],
    runs: &[ScenarioRun<M>],
) -> Result<std::path::PathBuf> {
    let start = Instant::now();
    let names: Vec<String> = runs.iter().map(|r| r.name.clone()).collect();
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let title = hri_api::replay::title_of(&names);
    let cases: Vec<ReplayRun<'_>> = scenarios
        .iter()
        .zip(runs)
        .map(|(scenario, r)| ReplayRun::new(scenario, &r.trace, r.failure.as_ref()))
        .collect();
    let html = replay_of(&title, &cases)
        .and_then(|r| r.to_html().map_err(hri_api::ApiError::config))
        .with_context(|| format!("the replay of {title}"))?;
    let path = outputs.write(FILE, |w| w.write_all(html.as_bytes()))?;
    println!(
        "replay: {} ({:.2} MB, {:.2} s)",
        path.display(),
        html.len() as f64 / 1e6,
        start.elapsed().as_secs_f64()
    );
    Ok(path)
}
