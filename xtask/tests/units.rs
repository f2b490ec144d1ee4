//! The commands' option handling and small runs, through the library (the process-level
//! behaviour is `cli.rs`'s): what `sweep` and `reproduce` refuse before anything runs, and what
//! a small sweep writes.

mod sweep {
    use hri_scenarios::ScenarioConfig;
    use hri_sweep::{Dim, Scale};
    use std::path::PathBuf;
    use xtask::sweep::*;

    fn tmp(name: &str) -> PathBuf {
        std::env::temp_dir().join(format!("hri-sweep-test-{}-{name}", std::process::id()))
    }

    fn with(mut a: Args, f: impl FnOnce(&mut Args)) -> Args {
        f(&mut a);
        a
    }

    #[test]
    fn bad_options_are_refused_before_anything_runs_or_is_written() {
        let out = tmp("bad.csv");
        let p = |n, t| with(Args::paper(n, t), |a| a.out = out.clone());
        for (args, flag) in [
            (p(0, 1.0), "--n 0"),
            (with(p(2, 1.0), |a| a.threads = Some(0)), "--threads 0"),
            (p(2, 0.0), "--t-final 0"),
            (p(2, f64::NAN), "--t-final NaN"),
            (p(2, 0.005), "--t-final 0.005"),
            (
                with(p(2, 1.0), |a| a.set = vec!["inner.kappa_e_m".into()]),
                "PATH=VALUE",
            ),
            (
                with(p(2, 1.0), |a| a.set = vec!["inner.nosuch=1".into()]),
                "inner.nosuch",
            ),
            (
                with(p(2, 1.0), |a| a.set = vec!["inner.ks=-1".into()]),
                "ks",
            ),
            // A path given unquoted: the message shows it quoted.
            (
                with(p(2, 1.0), |a| a.set = vec!["name=/tmp/x.y".into()]),
                "--set 'name=\"/tmp/x.y\"'",
            ),
            (
                with(p(2, 1.0), |a| a.set = vec!["inner.kappa_e_m=1".into()]),
                "also varied",
            ),
            (
                with(p(2, 1.0), |a| a.vary = vec!["inner.kappa_e_m=2:1".into()]),
                "LO must not",
            ),
            (
                with(p(2, 1.0), |a| a.vary = vec!["inner.kappa_e_m=a:1".into()]),
                "`a` is not",
            ),
            (
                with(p(2, 1.0), |a| a.vary = vec!["inner.kappa_e_m=1".into()]),
                "LO:HI",
            ),
            (
                with(p(2, 1.0), |a| a.vary = vec!["outer.typo=0:1".into()]),
                "outer.typo",
            ),
            (
                with(p(2, 1.0), |a| {
                    a.vary = vec!["inner.kappa_e_m=1:2".into()];
                    a.grid = vec!["inner.kappa_e_m=1,2".into()];
                }),
                "given twice",
            ),
            (
                with(p(2, 1.0), |a| a.grid = vec!["inner.k1=1,2".into()]),
                "--n with --grid",
            ),
            (
                with(p(u64::MAX, 1.0), |a| {
                    a.vary = vec!["inner.ks=100:300".into()];
                    a.grid = vec!["inner.k1=1,2".into()];
                }),
                "more than 2^64",
            ),
            (
                with(p(2, 1.0), |a| {
                    a.n = None;
                    a.grid = vec!["inner.law=quadratic,nosuch".into()];
                }),
                "nosuch",
            ),
            (
                with(p(2, 1.0), |a| a.shard = Some("3/3".into())),
                "--shard 3/3",
            ),
            (
                with(p(2, 1.0), |a| a.shard = Some("1".into())),
                "expected I/N",
            ),
            (
                with(p(2, 1.0), |a| {
                    a.config = Some("/no/such/file.toml".into());
                    a.vary = vec!["inner.ks=100:300".into()];
                }),
                "/no/such/file.toml",
            ),
        ] {
            let e = format!("{:#}", run(&args).unwrap_err());
            assert!(e.contains(flag), "{flag}: {e}");
            assert!(!out.exists(), "nothing written for {flag}");
        }
        let e = run(&with(p(2, 1.0), |a| {
            a.out = "/proc/no-such-dir/x.csv".into()
        }))
        .unwrap_err();
        assert!(format!("{e:#}").contains("/proc/no-such-dir"), "{e:#}");
    }

    #[test]
    fn a_small_sweep_writes_one_row_per_variant() {
        let out = tmp("ok.csv");
        run(&with(Args::paper(3, 0.5), |a| {
            a.threads = Some(1);
            a.seed = 7;
            a.out = out.clone();
        }))
        .unwrap();
        let text = std::fs::read_to_string(&out).unwrap();
        std::fs::remove_file(&out).ok();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 4, "{text}");
        assert!(
            lines[0].starts_with("index,name,outer.mode.eta,outer.mode.r1,"),
            "{}",
            lines[0]
        );
        // Every figure of merit has its column, per axis for the arrays.
        for col in [
            "completed",
            "cost_c_n2s",
            "max_e1_m",
            "rms_e2_settled_m",
            "peak_f_h_n",
            "final_b_r1",
            "final_b_r2",
            "min_barrier_margin_m",
            "error",
        ] {
            assert!(lines[0].split(',').any(|c| c == col), "{col}: {}", lines[0]);
        }
        let width = lines[0].split(',').count();
        assert!(
            lines.iter().all(|l| l.split(',').count() == width),
            "{text}"
        );
        for (i, l) in lines[1..].iter().enumerate() {
            assert!(l.starts_with(&format!("{i},variant-{i:05},")), "{l}");
            assert!(l.contains(",true,"), "{l}");
        }
    }

    /// A sweep's dimensions, every variant's configuration, and the values each variant took.
    type Variants = (Vec<Dim>, Vec<ScenarioConfig>, Vec<Vec<toml::Value>>);

    /// The sweep's variants, each built from its index.
    fn variants(args: &Args) -> anyhow::Result<Variants> {
        let s = spec(args)?;
        let (configs, values) = (0..s.len())
            .map(|k| s.variant(k).map(|v| (v.config, v.values)))
            .collect::<Result<Vec<_>, _>>()?
            .into_iter()
            .unzip();
        Ok((s.dims().to_vec(), configs, values))
    }

    #[test]
    fn grids_combine_and_draws_stay_in_range_and_are_seeded() {
        let args = with(Args::paper(1, 0.5), |a| {
            a.n = Some(3);
            a.set = vec!["inner.law=quadratic".into()];
            a.grid = vec![
                "inner.k1=5,10".into(),
                "outer.mode.eta=[0.2, 0.3],0.4".into(),
            ];
            a.vary = vec!["inner.kappa_e_m=0.8:0.9".into()];
        });
        let (dims, configs, values) = variants(&args).unwrap();
        assert_eq!(dims.len(), 3);
        // 2 × 2 grid points, 3 draws each; the last grid fastest.
        assert_eq!(configs.len(), 12);
        let k1: Vec<f64> = configs.iter().map(|c| c.inner.k1[0]).collect();
        assert_eq!(k1[..6], [5.0; 6]);
        assert_eq!(k1[6..], [10.0; 6]);
        for c in &configs {
            assert_eq!(c.inner.law, hri_blf::ControlLaw::Quadratic);
            assert!(
                (0.8..=0.9).contains(&c.inner.kappa_e_m),
                "{}",
                c.inner.kappa_e_m
            );
        }
        let hri_impedance::ImpedanceMode::Adaptive { eta, .. } = &configs[3].outer.mode else {
            panic!("adaptive")
        };
        assert_eq!(eta, &vec![0.4, 0.4]);
        assert_eq!(values[3][1], toml::Value::Float(0.4));
        // Same seed, same variants; another seed, other draws.
        assert_eq!(variants(&args).unwrap().1, configs);
        let other = variants(&with(args.clone(), |a| a.seed = 2)).unwrap().1;
        assert_ne!(other[0].inner.kappa_e_m, configs[0].inner.kappa_e_m);
        // A grid alone: one variant per combination.
        let g = with(args, |a| {
            a.n = None;
            a.vary.clear();
        });
        assert_eq!(variants(&g).unwrap().1.len(), 4);
    }

    #[test]
    fn an_invalid_variant_is_a_row_and_only_an_all_invalid_sweep_is_refused() {
        let out = tmp("mixed.csv");
        // x(0) = [0.6, 0.5] puts ‖e1(0)‖ above κ_e = 1 (Theorem 2): that grid point is invalid.
        let mixed = with(Args::paper(1, 0.2), |a| {
            a.n = None;
            a.grid = vec!["initial.x_m=[0.6, 0.5],[1.1, 0.6]".into()];
            a.out = out.clone();
        });
        run(&mixed).unwrap();
        let text = std::fs::read_to_string(&out).unwrap();
        std::fs::remove_file(&out).ok();
        let rows: Vec<&str> = text.lines().skip(1).collect();
        assert_eq!(rows.len(), 2, "{text}");
        assert!(
            rows[0].contains(",false,") && rows[0].contains("kappa_e_m"),
            "{}",
            rows[0]
        );
        assert!(rows[1].contains(",true,"), "{}", rows[1]);
        let all_bad = with(mixed, |a| a.grid = vec!["initial.x_m=[0.6, 0.5]".into()]);
        let e = format!("{:#}", run(&all_bad).unwrap_err());
        assert!(
            e.contains("every variant is invalid") && e.contains("--grid"),
            "{e}"
        );
        assert!(!out.exists());
    }

    #[test]
    fn draws_are_log_uniform_or_whole_numbers_on_request_or_by_the_field() {
        let args = with(Args::paper(200, 0.5), |a| {
            a.vary = vec![
                "inner.gamma=0.01:100:log".into(),
                "inner.network.nodes=10:12".into(),
            ];
        });
        let (dims, configs, values) = variants(&args).unwrap();
        assert!(matches!(
            dims[1],
            Dim::Vary {
                scale: Scale::Whole,
                ..
            }
        ));
        let mut decades = [0usize; 4];
        let mut nodes = [0usize; 3];
        for (c, v) in configs.iter().zip(&values) {
            let g = c.inner.gamma[0];
            assert!((0.01..=100.0).contains(&g), "{g}");
            decades[((g.log10() + 2.0).floor() as usize).min(3)] += 1;
            let n = c.inner.network.nodes;
            assert!((10..=12).contains(&n), "{n}");
            nodes[n - 10] += 1;
            assert_eq!(v[1], toml::Value::Integer(n as i64));
        }
        // Every decade and every node count is drawn (200 draws: each expected ~50 / ~67 times).
        assert!(decades.iter().all(|&k| k > 20), "{decades:?}");
        assert!(nodes.iter().all(|&k| k > 30), "{nodes:?}");
        for (vary, want) in [
            ("inner.gamma=0:1:log", "LO > 0"),
            ("inner.network.nodes=10:30:log", "not a log scale"),
            ("inner.network.nodes=10.2:10.8", "no whole number"),
            ("inner.gamma=1:2:lin", "LO:HI or LO:HI:log"),
        ] {
            let e = variants(&with(Args::paper(2, 0.5), |a| a.vary = vec![vary.into()]))
                .unwrap_err()
                .to_string();
            assert!(e.contains(want), "{vary}: {e}");
        }
    }

    #[test]
    fn a_user_file_needs_something_to_vary() {
        let dir = tmp("cfg");
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("paper-fixed.toml");
        std::fs::write(&file, hri_scenarios::PAPER_FIXED_TOML).unwrap();
        let bare = with(Args::paper(2, 0.5), |a| a.config = Some(file.clone()));
        let e = variants(&bare).unwrap_err().to_string();
        assert!(e.contains("--vary or --grid"), "{e}");
        let (_, configs, _) = variants(&with(bare, |a| {
            a.t_final = None;
            a.grid = vec!["inner.ks=100,300".into()];
            a.n = None;
        }))
        .unwrap();
        std::fs::remove_dir_all(&dir).ok();
        assert_eq!(configs.len(), 2);
        // The file's own final time is kept without --t-final.
        assert_eq!(
            configs[0].time.t_final_s,
            hri_scenarios::paper_fixed_config().time.t_final_s
        );
        assert_eq!(configs[1].inner.ks, vec![300.0, 300.0]);
    }
}

mod reproduce {
    use clap::Parser;
    use hri_scenarios::{paper_adaptive_config, paper_fixed_config};
    use xtask::reproduce::*;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        args: Args,
    }

    fn args(cli: &[&str]) -> Args {
        Cli::try_parse_from(std::iter::once("reproduce").chain(cli.iter().copied()))
            .expect("valid options")
            .args
    }

    #[test]
    fn set_changes_every_scenario_and_names_the_option_and_scenario_on_error() {
        let a = args(&[
            "--set",
            "inner.kappa_e_m=0.8",
            "--set",
            "inner.law=quadratic",
        ]);
        for mut c in [paper_fixed_config(), paper_adaptive_config()] {
            assert!(apply_overrides(&mut c, &a).unwrap().is_empty());
            assert_eq!(c.inner.kappa_e_m, 0.8);
            assert_eq!(c.inner.law, hri_blf::ControlLaw::Quadratic);
        }
        let mut c = paper_fixed_config();
        let e = format!(
            "{:#}",
            apply_overrides(&mut c, &args(&["--set", "outer.nosuch=1"])).unwrap_err()
        );
        assert!(
            e.contains("--set outer.nosuch") && e.contains("paper-fixed") && e.contains("= 1"),
            "{e}"
        );
        let e = run(args(&["--check", "--set", "inner.ks=100"]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("--set"), "{e}");
    }
}
