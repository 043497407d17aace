//! `DIR/report.html`: one self-contained page (figures inlined as SVG, no network).

use super::{Figure, RunDirectory};
use crate::output::metrics::descriptors::{Parts, AXES, METRICS};
use anyhow::Result;
use serde_json::Value;
use std::fmt::Write;
use std::path::Path;

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn num(v: &Value) -> String {
    match v {
        Value::Number(n) => match n.as_f64() {
            Some(x) if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e5) => format!("{x:.3e}"),
            Some(x) => format!("{x:.4}"),
            None => n.to_string(),
        },
        Value::Null => "—".into(),
        Value::Array(a) => a.iter().map(num).collect::<Vec<_>>().join(" / "),
        Value::String(s) => escape(s),
        other => escape(&other.to_string()),
    }
}

/// SVG from plotters with a viewBox, so CSS can scale it.
fn scalable(svg: &str) -> String {
    if svg.contains("viewBox") {
        return svg.to_string();
    }
    let (w, h) = super::figures::SIZE;
    svg.replacen("<svg ", &format!("<svg viewBox=\"0 0 {w} {h}\" "), 1)
}

/// Writes the report for `run` with its `figures` to `path`.
pub fn write_report(run: &RunDirectory, figures: &[Figure], path: &Path) -> Result<()> {
    let m = &run.metrics;
    let name = m["scenario"].as_str().unwrap_or("scenario");
    let controllers = m["controllers"].as_array().cloned().unwrap_or_default();
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <title>helictl report — {}</title>\n<style>\
         body{{font-family:'DejaVu Sans',Arial,sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}}\
         table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #ccc;padding:4px 8px;text-align:left}}\
         .warn{{background:#fff3e0;border-left:6px solid #e67814;padding:.6em 1em;margin:.5em 0}}\
         .stop{{background:#fdecea;border-left:6px solid #d62728;padding:.6em 1em;margin:.5em 0;font-weight:bold}}\
         .holds{{color:#2c7a2c;font-weight:bold}}.fails{{color:#d62728;font-weight:bold}}.unjudged{{color:#777;font-weight:bold}}\
         figure{{margin:2em 0}}figure svg{{max-width:100%;height:auto;border:1px solid #eee}}\
         pre{{background:#f6f6f6;padding:1em;overflow-x:auto}}</style></head><body>\n",
        escape(name)
    );
    let _ = writeln!(h, "<h1>helictl report — {}</h1>", escape(name));
    let names: Vec<&str> = controllers
        .iter()
        .map(|c| c["controller"].as_str().unwrap_or("?"))
        .collect();
    let _ = writeln!(
        h,
        "<p>{} on one flight; the claims of Li, Huang, Liu &amp; Li (Aerospace 2023, \
         Section 5) are judged for {} against each other controller. helictl {}.</p>",
        escape(&names.join(", ")),
        escape(m["reference_controller"].as_str().unwrap_or("the first")),
        escape(m["provenance"]["helictl_version"].as_str().unwrap_or("?"))
    );
    for c in &controllers {
        if let Some(reason) = c["stop_reason"].as_str() {
            let _ = writeln!(
                h,
                "<div class=\"stop\">The {} run STOPPED at t = {} s: {}. Figures show the data up to the stop (red marker).</div>",
                escape(c["controller"].as_str().unwrap_or("?")),
                num(&c["stop_time_s"]),
                escape(reason)
            );
        }
    }
    for w in m["warnings"].as_array().into_iter().flatten() {
        let _ = writeln!(
            h,
            "<div class=\"warn\">{}</div>",
            escape(w.as_str().unwrap_or(""))
        );
    }

    h.push_str("<h2>Verdicts on the paper's claims</h2>\n<table><tr><th>claim</th><th>verdict</th><th>evidence</th><th>judged on</th></tr>\n");
    for v in m["verdicts"].as_array().into_iter().flatten() {
        let (class, words) = match v["verdict"].as_str().unwrap_or("") {
            "holds" => ("holds", "holds"),
            "fails" => ("fails", "does not hold"),
            _ => ("unjudged", "not judged"),
        };
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td class=\"{class}\">{words}</td><td>{}</td><td>{}</td></tr>",
            escape(v["claim"].as_str().unwrap_or("")),
            escape(v["evidence"].as_str().unwrap_or("")),
            escape(v["data"].as_str().unwrap_or(""))
        );
    }
    h.push_str("</table>\n<h2>Metrics</h2>\n<table><tr><th>metric</th>");
    for c in &controllers {
        let _ = write!(
            h,
            "<th>{}</th>",
            escape(c["controller"].as_str().unwrap_or("?"))
        );
    }
    h.push_str("</tr>\n");
    for metric in &METRICS {
        let axes = if metric.parts == Parts::Axes {
            Some(AXES.join(" / "))
        } else {
            None
        };
        let _ = write!(
            h,
            "<tr><td>{}</td>",
            escape(&metric.heading(axes.as_deref()))
        );
        for c in &controllers {
            let _ = write!(h, "<td>{}</td>", escape(&metric.cell(&c[metric.key], None)));
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</table>\n<h2>Barriers</h2>\n<table><tr><th>error</th><th>kb</th>");
    for c in &controllers {
        let _ = write!(
            h,
            "<th>max |e|/kb, {}</th>",
            escape(c["controller"].as_str().unwrap_or("?"))
        );
    }
    h.push_str("</tr>\n");
    let first = controllers
        .first()
        .and_then(|c| c["barriers"].as_array().cloned())
        .unwrap_or_default();
    for (i, b) in first.iter().enumerate() {
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{}</td>",
            num(&b["error"]),
            num(&b["bound"])
        );
        for c in &controllers {
            let u = c["barriers"][i]["max_usage"].as_f64().unwrap_or(f64::NAN);
            let style = if u >= 1.0 { " class=\"fails\"" } else { "" };
            let _ = write!(h, "<td{style}>{u:.3}</td>");
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</table>\n<h2>Figures</h2>\n");
    for f in figures {
        let _ = writeln!(
            h,
            "<figure id=\"{}\">{}<figcaption>{}</figcaption></figure>",
            f.id,
            scalable(&f.svg_text),
            escape(&f.title)
        );
    }
    let _ = writeln!(
        h,
        "<h2>Scenario</h2>\n<pre>{}</pre>\n</body></html>",
        escape(&run.scenario_toml)
    );
    crate::files::write_new(path, h.as_bytes())?;
    Ok(())
}
