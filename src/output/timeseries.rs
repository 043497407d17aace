//! The per-controller time series: one CSV row per logged sample.

use crate::sim::replay::STATE_HEADER;
use crate::sim::LogSample;

const XYZ: [&str; 3] = ["x", "y", "z"];

/// Column names, SI units in every one.
pub fn header() -> Vec<String> {
    let mut h: Vec<String> = vec!["t_s".into()];
    let v3 = |h: &mut Vec<String>, prefix: &str, unit: &str| {
        for a in XYZ {
            h.push(format!("{prefix}{a}_{unit}"));
        }
    };
    h.extend(STATE_HEADER[1..].iter().map(|n| n.to_string()));
    h.push("T_M_N".into());
    h.push("T_M1_N_per_s".into());
    for name in ["xd_m", "yd_m", "zd_m", "psid_rad"] {
        h.push(name.into());
    }
    let units = ["m", "m_s", "m_s2", "m_s3"];
    for (j, unit) in units.iter().enumerate() {
        v3(&mut h, &format!("x{}", j + 1), unit);
    }
    h.push("x5_rad".into());
    h.push("x6_rad_s".into());
    for (j, unit) in units.iter().enumerate() {
        v3(&mut h, &format!("e{}", j + 1), unit);
    }
    h.push("e5_rad".into());
    h.push("e6_rad_s".into());
    for j in 1..=4 {
        for a in XYZ {
            h.push(format!("usage_e{j}{a}"));
        }
    }
    h.push("usage_e5".into());
    h.push("usage_e6".into());
    v3(&mut h, "d1", "m_s2");
    v3(&mut h, "d1hat", "m_s2");
    v3(&mut h, "d2", "N_m");
    v3(&mut h, "d2hat", "N_m");
    h.push("T_M2_N_per_s2".into());
    v3(&mut h, "tau", "N_m");
    for name in ["T_T_N", "a_rad", "b_rad", "lyapunov"] {
        h.push(name.into());
    }
    v3(&mut h, "wind", "m_s");
    for name in [
        "turbu_m_s",
        "turbv_m_s",
        "turbw_m_s",
        "airspeed_m_s",
        "altitude_m",
    ] {
        h.push(name.into());
    }
    h
}

/// One row, in the order of [`header`].
pub fn row(s: &LogSample) -> Vec<f64> {
    let mut r = Vec::with_capacity(104);
    fill_row(s, &mut r);
    r
}

/// [`row`] into `r` (cleared first), reusing its allocation.
pub fn fill_row(s: &LogSample, r: &mut Vec<f64>) {
    let e = &s.evaluated;
    let tel = &e.evaluation.telemetry;
    let x = &tel.outputs;
    r.clear();
    r.push(s.t_s);
    r.extend_from_slice(&s.state.as_slice()[..14]);
    r.extend_from_slice(e.reference.position[0].as_slice());
    r.push(e.reference.yaw[0]);
    for v in [x.x1, x.x2, x.x3, x.x4] {
        r.extend_from_slice(v.as_slice());
    }
    r.push(x.x5);
    r.push(x.x6);
    r.extend_from_slice(&tel.errors.to_array());
    r.extend_from_slice(&tel.usage.to_array());
    for v in [
        e.d1_m_s2,
        tel.force_estimate_m_s2,
        e.d2_n_m,
        tel.moment_estimate_n_m,
    ] {
        r.extend_from_slice(v.as_slice());
    }
    r.push(e.applied.thrust_accel_n_s2);
    r.extend_from_slice(e.applied.torque_n_m.as_slice());
    r.push(e.rotor.tail_thrust_n);
    r.push(e.rotor.flap_a_rad);
    r.push(e.rotor.flap_b_rad);
    r.push(s.lyapunov);
    r.extend_from_slice(s.air.wind_m_s.as_slice());
    r.extend_from_slice(s.air.turbulence_uvw_m_s.as_slice());
    r.push(s.air.airspeed_m_s);
    r.push(s.air.altitude_m);
}

/// Writes one record of numbers as shortest round-trip decimals (ryu; no allocation).
fn write_numbers<W: std::io::Write>(
    w: &mut csv::Writer<W>,
    values: &[f64],
    text: &mut ryu::Buffer,
) -> csv::Result<()> {
    for v in values {
        w.write_field(text.format(*v))?;
    }
    w.write_record(None::<&[u8]>)
}

/// The whole series as CSV text (shortest round-trip decimal: the file round-trips bit for bit).
pub fn to_csv(samples: &[LogSample]) -> Result<Vec<u8>, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header())?;
    let (mut values, mut text) = (Vec::new(), ryu::Buffer::new());
    for s in samples {
        fill_row(s, &mut values);
        write_numbers(&mut w, &values, &mut text)?;
    }
    w.into_inner().map_err(|e| csv::Error::from(e.into_error()))
}

/// Writes a time series row by row into a new file (inside a staging directory): a long
/// run never holds its history in memory. Errors name the file.
pub struct TimeseriesWriter {
    writer: csv::Writer<std::io::BufWriter<std::fs::File>>,
    values: Vec<f64>,
    text: ryu::Buffer,
    path: std::path::PathBuf,
}

impl TimeseriesWriter {
    /// Starts `path` (new; directories created) with the header.
    pub fn create(path: &std::path::Path) -> anyhow::Result<Self> {
        let file = std::io::BufWriter::new(crate::files::create_new(path)?);
        let mut writer = csv::Writer::from_writer(file);
        writer
            .write_record(header())
            .map_err(|e| write_error(path, e))?;
        Ok(Self {
            writer,
            values: Vec::with_capacity(96),
            text: ryu::Buffer::new(),
            path: path.to_path_buf(),
        })
    }

    /// Appends one sample.
    pub fn push(&mut self, s: &LogSample) -> anyhow::Result<()> {
        fill_row(s, &mut self.values);
        write_numbers(&mut self.writer, &self.values, &mut self.text)
            .map_err(|e| write_error(&self.path, e))
    }

    /// Flushes and syncs the file.
    pub fn finish(self) -> anyhow::Result<()> {
        let path = self.path;
        let file = self
            .writer
            .into_inner()
            .map_err(|e| write_error(&path, e.into_error()))?;
        file.into_inner()
            .map_err(|e| write_error(&path, e.into_error()))?
            .sync_all()
            .map_err(|e| write_error(&path, e))
    }
}

fn write_error(path: &std::path::Path, e: impl std::fmt::Display) -> anyhow::Error {
    anyhow::anyhow!("cannot write {}: {e}", path.display())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every f64 the CSV writes reads back with the same bits (what `helictl plot` relies on
    /// to redraw byte-identical figures), awkward values included.
    #[test]
    fn numbers_round_trip_bit_for_bit() {
        let values = [
            0.0,
            -0.0,
            1.0 / 3.0,
            0.1 + 0.2,
            5e-324,
            1e-300,
            -2.2250738585072014e-308,
            1e21,
            123456789.0123456,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        let mut w = csv::WriterBuilder::new()
            .flexible(true)
            .from_writer(Vec::new());
        write_numbers(&mut w, &values, &mut ryu::Buffer::new()).unwrap();
        write_numbers(&mut w, &[f64::NAN], &mut ryu::Buffer::new()).unwrap();
        let text = String::from_utf8(w.into_inner().unwrap()).unwrap();
        let mut lines = text.lines();
        let back: Vec<f64> = lines
            .next()
            .unwrap()
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect();
        assert_eq!(back.len(), values.len());
        for (a, b) in values.iter().zip(&back) {
            assert_eq!(a.to_bits(), b.to_bits(), "{a} came back as {b}");
        }
        assert!(lines.next().unwrap().parse::<f64>().unwrap().is_nan());
    }
}
