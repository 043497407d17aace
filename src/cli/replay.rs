//! `helictl replay`: the open-loop plant driven by logged inputs.

use crate::files::{read_bounded, replace_file, MAX_TABLE_BYTES};
use crate::math::Short;
use crate::model::{HelicopterParams, PlantState};
use crate::scenario::limits;
use crate::sim::replay::{parse_inputs, replay, states_to_csv, Hold, ReplayIntegrator};
use anyhow::{bail, Context, Result};
use clap::ValueEnum;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
pub(super) struct ReplayArgs {
    /// Input CSV: t_s,T_M_N,T_T_N,a_rad,b_rad[,d1x_m_s2,…,d2z_N_m]; `#` comments.
    input: PathBuf,
    /// Initial state x,y,z,vx,vy,vz,phi,theta,psi,p,q,r (SI units).
    #[arg(long, allow_hyphen_values = true)]
    x0: String,
    /// Output CSV of states (`-`: standard output). An existing file is replaced
    /// atomically; anything else there (a link, FIFO, device) is refused.
    #[arg(long)]
    out: PathBuf,
    /// Inputs between rows: zero-order hold or linear interpolation.
    #[arg(long, value_enum, default_value_t = HoldArg::Zoh)]
    hold: HoldArg,
    /// Integrator.
    #[arg(long, value_enum, default_value_t = IntegratorArg::Dop853)]
    integrator: IntegratorArg,
    /// RK4 substeps per input interval.
    #[arg(long, default_value_t = 10)]
    substeps: u32,
    /// Dop853 relative tolerance.
    #[arg(long, default_value = "1e-12")]
    rtol: f64,
    /// Dop853 absolute tolerance.
    #[arg(long, default_value = "1e-12")]
    atol: f64,
    /// Plant force model.
    #[arg(long, value_enum, default_value_t = ForceArg::Simplified)]
    force_model: ForceArg,
    /// Replay past the limit on RK4 steps (rows × substeps).
    #[arg(long)]
    allow_large: bool,
}

#[derive(Clone, Copy, ValueEnum)]
enum HoldArg {
    Zoh,
    Linear,
}

#[derive(Clone, Copy, ValueEnum)]
enum IntegratorArg {
    Dop853,
    Rk4,
}

#[derive(Clone, Copy, ValueEnum)]
enum ForceArg {
    Simplified,
    Flapping,
}

fn parse_x0(text: &str) -> Result<PlantState> {
    let values: Vec<f64> = text
        .split(',')
        .map(|v| v.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("--x0 {text:?}: expected 12 comma-separated numbers"))?;
    if values.len() != 12 {
        bail!(
            "--x0 needs 12 values x,y,z,vx,vy,vz,phi,theta,psi,p,q,r, got {}",
            values.len()
        );
    }
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        bail!("--x0 value {} ({}) is not finite", i + 1, Short(values[i]));
    }
    Ok(PlantState::from_slice(&values))
}

fn integrator_of(arg: IntegratorArg, rtol: f64, atol: f64, substeps: u32) -> ReplayIntegrator {
    match arg {
        IntegratorArg::Dop853 => ReplayIntegrator::Dop853 { rtol, atol },
        IntegratorArg::Rk4 => ReplayIntegrator::Rk4 { substeps },
    }
}

pub(super) fn run_replay(args: ReplayArgs) -> Result<ExitCode> {
    let ReplayArgs {
        input,
        x0,
        out,
        hold,
        integrator,
        substeps,
        rtol,
        atol,
        force_model,
        allow_large,
    } = args;
    let x0 = parse_x0(&x0)?;
    if !(1e-15..=0.1).contains(&rtol) {
        bail!("--rtol {} must be within [1e-15, 0.1]", Short(rtol));
    }
    if !(1e-300..=1e3).contains(&atol) {
        bail!("--atol {} must be within [1e-300, 1e3]", Short(atol));
    }
    if substeps == 0 {
        bail!("--substeps must be ≥ 1");
    }
    if out != Path::new("-") {
        if let Ok(m) = std::fs::symlink_metadata(&out) {
            if !m.file_type().is_file() {
                bail!(
                    "--out {}: it exists and is not a regular file (a link, FIFO, device or directory); name another file, or - for standard output",
                    out.display()
                );
            }
        }
    }
    let text = read_bounded(&input, MAX_TABLE_BYTES)?;
    let rows = parse_inputs(&text).with_context(|| format!("{}", input.display()))?;
    if let ReplayIntegrator::Rk4 { .. } = integrator_of(integrator, rtol, atol, substeps) {
        limits::check_replay(rows.len(), substeps, allow_large)?;
    }
    let params = HelicopterParams {
        force_model: match force_model {
            ForceArg::Simplified => crate::model::ForceModel::Simplified,
            ForceArg::Flapping => crate::model::ForceModel::Flapping,
        },
        ..HelicopterParams::default()
    };
    let hold = match hold {
        HoldArg::Zoh => Hold::Zoh,
        HoldArg::Linear => Hold::Linear,
    };
    let integrator = integrator_of(integrator, rtol, atol, substeps);
    let result = replay(&params, &x0, &rows, hold, integrator);
    let csv = states_to_csv(&result.states)?;
    if out == Path::new("-") {
        // Standard output: a closed pipe ends the output, quietly.
        let _ = std::io::stdout().lock().write_all(&csv);
    } else {
        replace_file(&out, &csv)?;
    }
    match result.stopped {
        None => {
            if out != Path::new("-") {
                say!("wrote {} states to {}", result.states.len(), out.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        Some((t, reason)) => {
            tell!(
                "error: replay stopped at t = {} s: {reason}; the {} states before it are in {}",
                Short(t),
                result.states.len(),
                out.display()
            );
            Ok(ExitCode::from(3))
        }
    }
}
