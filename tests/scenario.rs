//! Scenario files: the embedded default, unknown keys, ranges, feasibility.

mod common;

use helictl::control::BacksteppingGains;
use helictl::model::HelicopterParams;
use helictl::scenario::{check_feasibility, Scenario, PAPER_SCENARIO_TOML};

#[test]
fn the_embedded_paper_scenario_is_section_5() {
    let s = Scenario::paper();
    assert_eq!(s.plant, HelicopterParams::default());
    assert_eq!(s.controller.gains, BacksteppingGains::paper_scenario());
    assert_eq!(s.initial, common::paper_initial(&s.plant));
    assert_eq!(s.simulation.horizon_s, 60.0);
    assert_eq!(s.disturbance, helictl::disturbance::Environment::paper());
}

#[test]
fn an_empty_file_is_the_paper_scenario() {
    let s = Scenario::from_toml("").unwrap();
    let p = Scenario::paper();
    assert_eq!(s.plant, p.plant);
    assert_eq!(s.controller, p.controller);
    assert_eq!(s.initial, p.initial);
    assert_eq!(s.reference, p.reference);
    assert_eq!(s.simulation, p.simulation);
}

#[test]
fn a_partial_file_changes_only_what_it_names() {
    let s = Scenario::from_toml("[controller]\nk = [0.01, 0.42, 0.22, 0.059, 3.5, 3.3]\n").unwrap();
    assert_eq!(s.controller.gains.k[0], 0.01);
    assert_eq!(
        s.controller.gains.bounds,
        BacksteppingGains::paper_scenario().bounds
    );
}

/// A `[reference]` table without `kind` is the default helix with what it names changed.
#[test]
fn a_partial_reference_table_keeps_the_default_kind() {
    let s = Scenario::from_toml("[reference]\nradius_m = 5.0\n").unwrap();
    let helix = Scenario::from_toml("[reference]\nkind = \"helix\"\nradius_m = 5.0\n").unwrap();
    assert_eq!(s.reference, helix.reference);
    assert_ne!(s.reference, Scenario::paper().reference);
    let e = Scenario::from_toml("[reference]\nradius_m = 5.0\nyaw_rad = 1.0\n").unwrap_err();
    assert!(e.to_string().contains("yaw_rad"), "{e}");
}

#[test]
fn overrides_equal_the_edited_file() {
    use helictl::scenario::Override;
    let set =
        |o: &[&str]| -> Vec<Override> { o.iter().map(|t| Override::parse(t).unwrap()).collect() };
    let edited = PAPER_SCENARIO_TOML
        .replace("mass_kg = 8.0", "mass_kg = 8.8")
        .replace(
            "integrator = \"dop853\"",
            "integrator = \"rk4\"\ncontroller_rate_hz = 500.0",
        )
        .replace("kb5_rad = 0.25", "kb5_rad = 0.3");
    let from_file = Scenario::from_toml(&edited).unwrap();
    let overridden = Scenario::from_toml_with(
        PAPER_SCENARIO_TOML,
        &set(&[
            "plant.mass_kg=8.8",
            "simulation.integrator=rk4",
            "simulation.controller_rate_hz=500",
            "controller.bounds.kb5_rad=0.3",
        ]),
    )
    .unwrap();
    assert_eq!(overridden.plant, from_file.plant);
    assert_eq!(overridden.controller, from_file.controller);
    assert_eq!(overridden.simulation, from_file.simulation);
    assert_eq!(overridden.overrides.len(), 4);
    // The overridden text is a scenario of its own, equal to the edited one.
    let reread = Scenario::from_toml(&overridden.source).unwrap();
    assert_eq!(reread.simulation, from_file.simulation);
    assert_eq!(reread.plant, from_file.plant);
    // An error elsewhere keeps its line in the file; one in an override names it.
    let bad_file = PAPER_SCENARIO_TOML.replace("mass_kg = 8.0", "mass_kg = -8.0");
    let e = Scenario::from_toml_with(&bad_file, &set(&["controller.k[0]=0.01"])).unwrap_err();
    assert_eq!((e.path.as_str(), e.line), ("plant.mass_kg", Some(7)), "{e}");
    let e =
        Scenario::from_toml_with(PAPER_SCENARIO_TOML, &set(&["plant.mass_kg=nan"])).unwrap_err();
    assert!(e.to_string().contains("--set plant.mass_kg=nan"), "{e}");
}

#[test]
fn unknown_keys_are_errors_naming_the_key_and_line() {
    let text = PAPER_SCENARIO_TOML.replace("mass_kg = 8.0", "mass_kg = 8.0\nmas_kg = 8.0");
    let err = Scenario::from_toml(&text).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("mas_kg"), "{msg}");
    assert_eq!(err.line, Some(8), "{msg}");
}

/// Another kind's key beside a kind without keys is refused too (serde lets extra keys pass
/// a unit variant of a tagged enum: `Shear::None` is a struct variant for it).
#[test]
fn a_key_of_another_shear_kind_is_refused() {
    let wind = |shear: &str| format!("[wind]\nspeed_20ft_m_s = 4.0\nshear = {shear}\n");
    let e = Scenario::from_toml(&wind("{ kind = \"none\", gradient_per_s = 0.08 }")).unwrap_err();
    assert!(e.to_string().contains("wind.shear"), "{e}");
    assert!(e.to_string().contains("gradient_per_s"), "{e}");
    let e =
        Scenario::from_toml(&wind("{ kind = \"logarithmic\", gradient_per_s = 0.1 }")).unwrap_err();
    assert!(e.to_string().contains("gradient_per_s"), "{e}");
    Scenario::from_toml(&wind("{ kind = \"none\" }")).unwrap();
    Scenario::from_toml(&wind("{ kind = \"linear\", gradient_per_s = 0.08 }")).unwrap();
}

#[test]
fn wrong_types_name_the_dotted_path() {
    let text = PAPER_SCENARIO_TOML.replace("kb5_rad = 0.25", "kb5_rad = \"wide\"");
    let err = Scenario::from_toml(&text).unwrap_err();
    assert!(err.path.contains("controller.bounds.kb5_rad"), "{err}");
}

#[test]
fn out_of_range_values_name_path_value_and_rule() {
    for (from, to, path) in [
        ("mass_kg = 8.0", "mass_kg = -1.0", "plant.mass_kg"),
        (
            "kb2_m_s = [2.4, 2.4, 2.4]",
            "kb2_m_s = [2.4, 0.0, 2.4]",
            "controller.bounds.kb2_m_s[1]",
        ),
        (
            "lambda_s = [0.06, 0.004, 0.025, 0.04]",
            "lambda_s = [0.06, 0.004]",
            "controller.lambda_s",
        ),
        (
            "horizon_s = 60.0",
            "horizon_s = 0.0",
            "simulation.horizon_s",
        ),
        (
            "attitude_rad = [0.0, 0.0, -0.1]",
            "attitude_rad = [0.0, 1.5706, -0.1]",
            "initial.attitude_rad[1]",
        ),
    ] {
        let text = PAPER_SCENARIO_TOML.replace(from, to);
        assert_ne!(text, PAPER_SCENARIO_TOML, "{from}");
        let err = Scenario::from_toml(&text).unwrap_err();
        assert_eq!(err.path, path, "{err}");
        assert!(err.line.is_some(), "{err}");
    }
}

#[test]
fn controller_rate_must_divide_the_integration_rate() {
    let s = common::replace_table(
        PAPER_SCENARIO_TOML,
        "simulation",
        "integrator = \"rk4\"\nstep_s = 0.001\ncontroller_rate_hz = 300.0",
    );
    let err = Scenario::from_toml(&s).unwrap_err();
    assert_eq!(err.path, "simulation.controller_rate_hz", "{err}");
}

#[test]
fn an_infeasible_barrier_is_refused_naming_error_axis_value_and_bound() {
    let text =
        PAPER_SCENARIO_TOML.replace("kb2_m_s = [2.4, 2.4, 2.4]", "kb2_m_s = [2.4, 2.4, 1.5]");
    let s = Scenario::from_toml(&text).unwrap();
    let err = check_feasibility(&s).unwrap_err();
    let msg = err.to_string();
    assert_eq!(err.path, "controller.bounds.kb2_m_s[2]", "{msg}");
    assert!(
        msg.contains("e2[z]") && msg.contains("1.839843") && msg.contains("1.5"),
        "{msg}"
    );
}

#[test]
fn the_paper_scenario_is_feasible_with_the_known_initial_errors() {
    let f = check_feasibility(&Scenario::paper()).unwrap();
    assert_eq!(f.entries.len(), 14);
    assert!(f.entries.iter().all(|e| e.usage() < 1.0));
    assert!((f.entries[3].value - (-1.7239111)).abs() < 1e-6);
}

/// One rule set per type: arrays take exactly their length, `[controller_model]` the rules
/// of `[plant]`, and options without effect are refused.
#[test]
fn arrays_have_exact_lengths_and_both_models_one_rule_set() {
    for (text, path, needle) in [
        (
            "[initial]\nposition_m = [2, 2, 1.5, 7]\n",
            "initial.position_m",
            "has 4 elements; it takes 3",
        ),
        (
            "[controller.bounds]\nkb1_m = [10, 10, 10, -5]\n",
            "controller.bounds.kb1_m",
            "has 4 elements; it takes 3",
        ),
        ("[controller]\nk = [1, 2]\n", "controller.k", "6"),
        (
            "[controller_model]\nmass_kg = nan\n",
            "controller_model.mass_kg",
            "must be > 0",
        ),
        (
            "[controller_model]\ninertia_kg_m2 = [0.18, -1.0, 0.2]\n",
            "controller_model.inertia_kg_m2[1]",
            "must be > 0",
        ),
        (
            "[controller_model]\nx_t_m = inf\n",
            "controller_model.x_t_m",
            "must be > 0",
        ),
        ("[plant]\nmass_kg = 1e308\n", "plant.mass_kg", "overflows"),
        (
            // Every evaluation sums every term: their count bounds a step's cost.
            &format!(
                "[disturbance.force_m_s2]\nx = [{}]\n",
                vec!["{ amplitude = 0.1, angular_rate_rad_s = 1.0 }"; 257].join(", ")
            ),
            "disturbance.force_m_s2.x",
            "has 257 terms: at most 256",
        ),
        (
            &"[[disturbance.steps]]\ntime_s = 1.0\n".repeat(257),
            "disturbance.steps",
            "has 257 terms",
        ),
        (
            "[simulation]\ncontroller_rate_hz = 100.0\n",
            "simulation.controller_rate_hz",
            "no effect",
        ),
    ] {
        let e = Scenario::from_toml(text).unwrap_err();
        assert_eq!(e.path, path, "{text}: {e}");
        assert!(e.to_string().contains(needle), "{text}: {e}");
        assert!(e.line.is_some() || path.ends_with(']'), "{text}: {e}");
    }
    // Numbers in messages are short, whichever rule quotes them.
    for (text, number) in [
        ("[plant]\nmass_kg = 1e308\n", "1e308"),
        ("[simulation]\nhorizon_s = -1e300\n", "-1e300"),
        ("[simulation]\nrtol = 1e-300\n", "1e-300"),
        ("[plant]\nmass_kg = -1e-300\n", "-1e-300"),
        ("[metrics]\nsettling_time_s = -1e250\n", "-1e250"),
    ] {
        let e = Scenario::from_toml(text).unwrap_err().to_string();
        assert!(e.contains(number) && e.len() < 200, "{text}: {e}");
    }
    // A duplicate key names itself.
    let e = Scenario::from_toml("[plant]\nmass_kg = 8.0\nmass_kg = 9.0\n").unwrap_err();
    assert!(e.to_string().contains("duplicate key `mass_kg`"), "{e}");
    assert_eq!(e.line, Some(3));
}

/// `--set X.kind=…` replaces the tagged table: the other variant's keys go.
#[test]
fn setting_a_kind_drops_the_other_variant() {
    use helictl::scenario::Override;
    let o = |s: &str| Override::parse(s).unwrap();
    let s = Scenario::from_toml_with(
        PAPER_SCENARIO_TOML,
        &[
            o("reference.position_m=[2.0, 2.0, 1.5]"),
            o("reference.kind=setpoint"),
        ],
    )
    .unwrap();
    assert!(matches!(
        s.reference,
        helictl::reference::ReferenceKind::Setpoint(_)
    ));
    // Without the setpoint's own key the error is that key, not the helix's.
    let e =
        Scenario::from_toml_with(PAPER_SCENARIO_TOML, &[o("reference.kind=setpoint")]).unwrap_err();
    assert!(e.to_string().contains("position_m"), "{e}");
    assert!(!e.to_string().contains("angular_rate"), "{e}");
}

/// Every `[[montecarlo.vary]]` is resolved and type-checked against the scenario before
/// anything flies, by `check` and by `montecarlo`, naming the block and its line.
#[test]
fn montecarlo_variations_are_checked_at_load() {
    use helictl::montecarlo::MonteCarloSpec;
    let base_text = std::fs::read_to_string("scenarios/montecarlo-paper.toml").unwrap();
    let base = Scenario::from_toml(&base_text).unwrap();
    MonteCarloSpec::from_toml(&base_text)
        .unwrap()
        .check(&base, &base_text)
        .unwrap();
    for (vary, index, needle) in [
        (
            "key = \"plant.no_such_key\"\ndistribution = \"normal\"\nmean = 1.0\nsd = 0.1",
            1,
            "unknown field",
        ),
        (
            "key = \"plant.force_model\"\ndistribution = \"uniform\"\nlow = 1.0\nhigh = 2.0",
            1,
            "plant.force_model",
        ),
        (
            "key = \"simulation.integrator\"\ndistribution = \"choice\"\nvalues = [\"rk4\", 3]",
            1,
            "with the value 3",
        ),
    ] {
        let text = format!(
            "[[montecarlo.vary]]\nkey = \"plant.mass_kg\"\ndistribution = \"uniform\"\nlow = 7.0\nhigh = 9.0\n\n[[montecarlo.vary]]\n{vary}\n"
        );
        let s = Scenario::from_toml(&text).unwrap();
        let e = MonteCarloSpec::from_toml(&text)
            .unwrap()
            .check(&s, &text)
            .unwrap_err();
        assert_eq!(e.path, format!("montecarlo.vary[{index}]"), "{e}");
        assert_eq!(e.line, Some(7), "the block's own line: {e}");
        assert!(e.to_string().contains(needle), "{vary}: {e}");
        // `check` says so too, and `montecarlo` refuses before flying.
        let dir = common::scratch_dir(&format!("vary-{}", needle.len()));
        std::fs::write(dir.join("s.toml"), &text).unwrap();
        for args in [
            vec!["check", "s.toml"],
            vec!["montecarlo", "s.toml", "--runs", "4", "--out", "mc"],
        ] {
            let o = std::process::Command::new(env!("CARGO_BIN_EXE_helictl"))
                .args(&args)
                .current_dir(&dir)
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
            assert!(err.contains("montecarlo.vary[1]"), "{args:?}: {err}");
        }
        assert!(!dir.join("mc").exists());
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// `check` is the run at t = 0: with a sensor bias it judges what the controller reads,
/// and it agrees with the run's first evaluation either way.
#[test]
fn feasibility_is_the_runs_first_evaluation() {
    use helictl::experiment::{proposed_controller, run_controller};
    use helictl::sim::RunStatus;
    for bias in [0.05, 0.12, 0.2, 0.3, 0.4] {
        let text = format!("[sensors]\nattitude_bias_rad = [0.0, 0.0, {bias}]\n");
        let s = Scenario::from_toml(&text).unwrap();
        let mut short = s.clone();
        short.simulation.horizon_s = 0.01;
        let run = run_controller(&short, &proposed_controller(&short));
        let stopped_at_start = matches!(&run.status, RunStatus::Stopped { t_s, cause }
            if *t_s == 0.0 && cause.kind() == "barrier");
        let refused = check_feasibility(&s).is_err();
        assert_eq!(refused, stopped_at_start, "bias {bias}: {:?}", run.status);
    }
    // ψ(0) = −0.1 read as +0.2 puts e5(0) = 0.3 beyond kb5 = 0.25.
    let s = Scenario::from_toml("[sensors]\nattitude_bias_rad = [0.0, 0.0, 0.4]\n").unwrap();
    let e = check_feasibility(&s).unwrap_err();
    assert!(e.to_string().contains("|e5(0)| = 0.300000"), "{e}");
}

/// Every infeasible barrier at once, and bounds that make the start feasible.
#[test]
fn an_infeasible_start_names_every_barrier_and_suggests_bounds() {
    let text = PAPER_SCENARIO_TOML.replacen("yaw_offset_rad = 0.0", "yaw_offset_rad = 0.3", 1);
    assert_ne!(text, PAPER_SCENARIO_TOML);
    let s = Scenario::from_toml(&text).unwrap();
    let e = check_feasibility(&s).unwrap_err();
    assert_eq!(e.path, "controller.bounds.kb5_rad");
    for needle in ["|e5(0)|", "|e6(0)|", "kb6_rad_s >"] {
        assert!(e.to_string().contains(needle), "{needle}: {e}");
    }
    let start = helictl::scenario::start(&s, 1.3).unwrap();
    assert_eq!(start.infeasible.len(), 2);
    assert!((start.bounds.kb5_rad - 1.3 * start.infeasible[0].value.abs()).abs() < 1e-12);
    let mut fixed = s.clone();
    fixed.controller.gains.bounds = start.bounds;
    let f = check_feasibility(&fixed).unwrap();
    assert!(f.entries.iter().all(|e| e.usage() < 1.0));
    assert!(
        helictl::scenario::start(&s, 1.0).is_err(),
        "a margin must exceed 1"
    );
    // The CLI prints the block.
    let dir = common::scratch_dir("suggest");
    std::fs::write(dir.join("s.toml"), &text).unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_helictl"))
        .args(["check", "s.toml", "--suggest-bounds", "--margin", "1.5"])
        .current_dir(&dir)
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        out.contains("[controller.bounds]") && out.contains("kb5_rad = 0.6"),
        "{out}"
    );
    assert!(out.contains("Theorem 1 at t = 0"), "{out}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The BLF controller completes `s`, every error inside its barrier, within 1 cm after the
/// transient.
fn blf_flies_inside_its_barriers_to_a_centimetre(s: &Scenario) {
    let c = helictl::experiment::run_comparison(s).unwrap();
    let m = &c.run("blf").unwrap().metrics;
    assert_eq!(m.status, "completed");
    assert!(m.max_usage < 1.0, "max usage {}", m.max_usage);
    assert!(
        m.max_abs_e1_after_settling_m.iter().all(|e| *e < 0.01),
        "{:?}",
        m.max_abs_e1_after_settling_m
    );
}

/// The bundled figure eight: the reference is the lemniscate the file describes (P_d(0) at
/// the centre, moving at (aω, aω) there), and the BLF controller flies it inside every
/// barrier and to within the paper's 1 cm after the transient.
#[test]
fn the_figure_eight_flies_inside_its_barriers() {
    use helictl::reference::{Reference, ReferenceKind};
    let text = std::fs::read_to_string("scenarios/figure-eight.toml").unwrap();
    let s = Scenario::from_toml(&text).unwrap();
    let ReferenceKind::FigureEight(eight) = s.reference else {
        panic!("figure-eight.toml flies {:?}", s.reference);
    };
    let r0 = eight.sample(0.0);
    assert_eq!(r0.position[0].as_slice(), &[0.0, 0.0, 5.0]);
    assert!((r0.position[1][0] - 1.0).abs() < 1e-15 && (r0.position[1][1] - 1.0).abs() < 1e-15);
    blf_flies_inside_its_barriers_to_a_centimetre(&s);
}

/// The bundled waypoints: the reference meets each waypoint at its time, and the BLF
/// controller flies it inside every barrier and to within 1 cm after the transient.
#[test]
fn the_waypoints_fly_inside_their_barriers() {
    use helictl::reference::{Reference, ReferenceKind};
    let text = std::fs::read_to_string("scenarios/waypoints.toml").unwrap();
    let s = Scenario::from_toml(&text).unwrap();
    let ReferenceKind::Waypoints(w) = s.reference else {
        panic!("waypoints.toml flies {:?}", s.reference);
    };
    let raw: toml::Table = text.parse().unwrap();
    let points = raw["reference"]["positions_m"].as_array().unwrap();
    for (t, p) in w.times_s().iter().zip(points) {
        let at = w.sample(*t).position[0];
        for a in 0..3 {
            let want = p[a].as_float().unwrap();
            assert!((at[a] - want).abs() < 1e-9, "t = {t}: {} vs {want}", at[a]);
        }
    }
    blf_flies_inside_its_barriers_to_a_centimetre(&s);
}

/// Waypoint errors name the key: times that do not increase, and lists of unequal length.
#[test]
fn bad_waypoints_name_their_key() {
    let base = "[reference]\nkind = \"waypoints\"\n";
    let e = Scenario::from_toml(&format!(
        "{base}times_s = [0.0, 5.0, 5.0]\npositions_m = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]]\n"
    ))
    .unwrap_err();
    assert_eq!(e.path, "reference.times_s[2]", "{e}");
    let e = Scenario::from_toml(&format!(
        "{base}times_s = [0.0, 5.0]\npositions_m = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]\nyaw_rad = [0.0]\n"
    ))
    .unwrap_err();
    assert_eq!(e.path, "reference.yaw_rad", "{e}");
    // Intervals double precision cannot hold: the message gives the shortest and longest.
    let e = Scenario::from_toml(&format!(
        "{base}times_s = [0.0, 1e-300, 10.0]\npositions_m = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]]\n"
    ))
    .unwrap_err();
    assert_eq!(e.path, "reference.times_s", "{e}");
    assert!(e.message.contains("from 1e-300 s to 10 s"), "{e}");
}

/// A scenario's computation delay is refused by the integrator's own rule, under the
/// scenario's key: longer than the ring, or without controller samples (RK4 at every
/// stage, or Dop853).
#[test]
fn a_delay_the_loop_cannot_fly_is_refused_naming_simulation_delay_samples() {
    let cases = [
        (
            "[simulation]\nintegrator = \"rk4\"\ncontroller_rate_hz = 100.0\ndelay_samples = 17\n",
            "exceeds the longest delay",
        ),
        (
            "[simulation]\nintegrator = \"rk4\"\ndelay_samples = 1\n",
            "needs sampled-data control",
        ),
        (
            "[simulation]\nintegrator = \"dop853\"\ndelay_samples = 1\n",
            "needs sampled-data control",
        ),
    ];
    for (text, why) in cases {
        let e = Scenario::from_toml(text).unwrap_err();
        assert_eq!(e.path, "simulation.delay_samples", "{text}: {e}");
        assert!(e.message.contains(why), "{text}: {e}");
    }
    let fine =
        "[simulation]\nintegrator = \"rk4\"\ncontroller_rate_hz = 100.0\ndelay_samples = 16\n";
    assert!(Scenario::from_toml(fine).is_ok());
}

/// A start whose errors stay past their barriers however far the bounds are raised (huge
/// sensor noise: kb² − e² overflows) is refused with the magnitudes, not a bare "stays
/// infeasible".
#[test]
fn an_overflowing_start_is_refused_with_its_magnitudes() {
    let text = "[simulation]\nintegrator = \"rk4\"\nstep_s = 0.001\ncontroller_rate_hz = 1000.0\n\
                [sensors]\nseed = 1\nvelocity_noise_m_s = [1e150, 1e150, 1e150]\n";
    let s = Scenario::from_toml(text).unwrap();
    let e = check_feasibility(&s).unwrap_err().to_string();
    assert!(
        e.contains("even with its bound raised to") && e.contains("check the magnitudes"),
        "{e}"
    );
    assert!(e.len() < 300, "{e}");
}

/// A scenario's name titles every output: 1 to 128 characters and no control characters;
/// a megabyte-long one is refused with a message that quotes only its start.
#[test]
fn a_name_that_cannot_title_an_output_is_refused() {
    let long = "n".repeat(1_000_000);
    for (name, ok) in [
        ("hover \u{e9}t\u{e9} 2026", true),
        (&"n".repeat(128), true),
        (&"n".repeat(129), false),
        ("", false),
        ("two\nlines", false),
        ("tab\there", false),
        (&long, false),
    ] {
        let text = format!("name = {}\n", toml::Value::String(name.to_string()));
        match Scenario::from_toml(&text) {
            Ok(s) => assert!(ok && s.name == name, "{name:?} accepted"),
            Err(e) => {
                assert!(!ok, "{name:?}: {e}");
                assert_eq!(e.path, "name");
                assert_eq!(e.line, Some(1));
                assert!(e.to_string().len() < 600, "{}", e.to_string().len());
            }
        }
    }
}
