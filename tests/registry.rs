//! Controller kinds of one's own (`scenario::Registry`): named in `[[controllers]]`,
//! validated by their factory, flown by `run` and `montecarlo` like the built-in kinds. This
//! file's process installs the registry of `examples/own_controller.rs`.

#[allow(dead_code)]
#[path = "../examples/own_controller.rs"]
mod own_controller;

use helictl::experiment::run_comparison;
use helictl::montecarlo::{self, MonteCarloSpec};
use helictl::scenario::{Registry, RegistryError, Scenario, PAPER_SCENARIO_TOML};

fn install() {
    Registry::new()
        .with("pole-placement", own_controller::pole_placement)
        .unwrap()
        .install()
        .unwrap();
}

fn with_own(params: &str) -> String {
    format!(
        "{}\n[[controllers]]\nname = \"blf\"\nkind = \"blf\"\n\n[[controllers]]\nname = \"mine\"\nkind = \"pole-placement\"\n[controllers.params]\n{params}\n",
        PAPER_SCENARIO_TOML.replace("horizon_s = 60.0", "horizon_s = 3.0")
    )
}

#[test]
fn names_must_be_plain_new_and_not_built_in() {
    let f = own_controller::pole_placement;
    for bad in ["blf", "linear", "Mine", "-x", "a b", ""] {
        assert_eq!(
            Registry::new().with(bad, f).unwrap_err(),
            RegistryError::Name(bad.into())
        );
    }
    let twice = Registry::new().with("x", f).unwrap().with("x", f);
    assert_eq!(twice.unwrap_err(), RegistryError::Twice("x".into()));
    install();
    // The same kinds again are fine; others are not.
    install();
    let other = Registry::new().with("other", f).unwrap().install();
    assert_eq!(other.unwrap_err(), RegistryError::Installed);
}

#[test]
fn a_registered_kind_is_validated_and_flies_beside_the_blf() {
    install();
    let e = Scenario::from_toml(&with_own("p_per_s = -1.0")).unwrap_err();
    assert_eq!(e.path, "controllers[1].params", "{e}");
    assert!(e.line.is_some() && e.message.contains("p_per_s"), "{e}");
    let e = Scenario::from_toml(&with_own("p_per_s = 1.5\nk = [1.0]")).unwrap_err();
    assert!(e.message.contains("unknown key `k`"), "{e}");
    let e = Scenario::from_toml(&with_own("").replace("pole-placement", "lqr")).unwrap_err();
    assert_eq!(e.path, "controllers[1].kind", "{e}");
    assert!(
        e.message.contains("pole-placement"),
        "lists the registered kinds: {e}"
    );

    let s = Scenario::from_toml(&with_own("p_per_s = 1.5")).unwrap();
    let c = run_comparison(&s).unwrap();
    let mine = c.run("mine").unwrap();
    assert_eq!(mine.metrics.status, "completed");
    assert!(mine.metrics.theorem1.is_none());
    assert_eq!(c.verdicts.len(), 4);
    // Its parameters reach it: faster poles fly another flight.
    let faster = run_comparison(&Scenario::from_toml(&with_own("p_per_s = 2.5")).unwrap()).unwrap();
    assert_ne!(
        faster.run("mine").unwrap().metrics.rmse_e1_m,
        mine.metrics.rmse_e1_m
    );
    // The resolved scenario keeps the kind and its parameters.
    let again = Scenario::from_toml(&s.resolved_toml().unwrap()).unwrap();
    assert_eq!(again.controllers, s.controllers);
}

#[test]
fn a_monte_carlo_flies_a_registered_kind_on_the_same_draws() {
    install();
    let text = std::fs::read_to_string("scenarios/montecarlo-paper.toml")
        .unwrap()
        .replace("controller_rate_hz = 1000.0", "controller_rate_hz = 1000.0\nhorizon_s = 1.0")
        + "\n[[controllers]]\nname = \"blf\"\nkind = \"blf\"\n\n[[controllers]]\nname = \"mine\"\nkind = \"pole-placement\"\n";
    let base = Scenario::from_toml(&text).unwrap();
    let spec = MonteCarloSpec::from_toml(&text).unwrap();
    let rows = montecarlo::run(
        &montecarlo::StudyConfig {
            threads: 2,
            ..montecarlo::StudyConfig::new(&base, &spec, 4, 1)
        },
        &|| {},
    )
    .unwrap();
    let names: Vec<&str> = rows.iter().map(|r| r.controller.as_str()).collect();
    assert_eq!(names, ["blf", "mine"].repeat(4));
    // The draws are those of the BLF alone.
    let alone = montecarlo::run(
        &montecarlo::StudyConfig {
            threads: 1,
            controllers: montecarlo::Controllers::Named(vec!["mine".into()]),
            ..montecarlo::StudyConfig::new(&base, &spec, 4, 1)
        },
        &|| {},
    )
    .unwrap();
    let of_all: Vec<_> = rows
        .iter()
        .filter(|r| r.controller == "mine")
        .cloned()
        .collect();
    assert_eq!(
        montecarlo::to_csv(&alone).unwrap(),
        montecarlo::to_csv(&of_all).unwrap()
    );
}
