//! `index.html`: plain HTML with a little CSS, no scripts. Plots are `<img>` links relative
//! to the report directory (each run's SVGs sit in `<scenario>/`), so the directory is the
//! whole report. Every text from a file is escaped.

use std::fmt::Write;

use super::checks::{verdict, Check};
use super::Entry;

/// `text` with `& < > " '` escaped for HTML text and attribute values.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// A relative link's path with each segment percent-encoded where needed.
pub fn href(path: &str) -> String {
    let mut out = String::new();
    for b in path.bytes() {
        if b.is_ascii_alphanumeric() || b"-_./~".contains(&b) {
            out.push(b as char);
        } else {
            let _ = write!(out, "%{b:02X}");
        }
    }
    out
}

const STYLE: &str = "body{font-family:sans-serif;max-width:72em;margin:1em auto;padding:0 1em;line-height:1.4}\
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #bbb;padding:.2em .5em;text-align:left;vertical-align:top}\
th{background:#eee}.holds{color:#060;font-weight:bold}.fails{color:#a00;font-weight:bold}.error{color:#a00;white-space:pre-wrap}\
.meta{color:#555;font-size:.9em}.plots img{width:32em;max-width:100%;border:1px solid #ddd;margin:.2em}section{border-top:2px solid #888;margin-top:2em}";

fn verdict_html(v: Option<bool>) -> &'static str {
    match v {
        Some(true) => "<span class=\"holds\">holds</span>",
        Some(false) => "<span class=\"fails\">does not hold</span>",
        None => "not judged",
    }
}

fn checks_table(h: &mut String, checks: &[Check]) {
    h.push_str("<table>\n<tr><th>the figure must show</th><th>our run</th><th></th></tr>\n");
    for c in checks {
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(&c.what),
            escape(&c.observed),
            match c.holds {
                Some(true) => "<span class=\"holds\">yes</span>",
                Some(false) => "<span class=\"fails\">no</span>",
                None => "n/a",
            }
        );
    }
    h.push_str("</table>\n");
}

fn entry_html(h: &mut String, e: &Entry) {
    let _ = writeln!(h, "<section id=\"{}\">", escape(&e.name));
    let figure = e.thesis.as_ref().map(|t| t.figure.as_str());
    let _ = writeln!(
        h,
        "<h2>{}{}</h2>",
        figure.map_or(String::new(), |f| format!("Figure {} — ", escape(f))),
        escape(&e.name)
    );
    if !e.description.is_empty() {
        let _ = writeln!(h, "<p>{}</p>", escape(&e.description));
    }
    let _ = writeln!(
        h,
        "<p class=\"meta\">Scenario <code>{}</code>{}</p>",
        escape(&e.file.display().to_string()),
        e.wall_time_s
            .map_or(String::new(), |t| format!("; run in {t:.2} s"))
    );
    if let Some(t) = &e.thesis {
        let _ = writeln!(
            h,
            "<p><b>The thesis claims</b> (figure {}): {}</p>",
            escape(&t.figure),
            escape(&t.claim)
        );
    }
    if let Some(err) = &e.error {
        let _ = writeln!(
            h,
            "<p><b>This scenario failed:</b></p>\n<pre class=\"error\">{}</pre>",
            escape(err)
        );
    }
    if let Some(summary) = &e.summary {
        if !e.checks.is_empty() {
            let _ = writeln!(
                h,
                "<p><b>Does the claim hold in our model?</b> {}</p>",
                verdict_html(verdict(&e.checks))
            );
            checks_table(h, &e.checks);
        }
        metrics_table(h, summary);
    }
    if let Some(t) = &e.thesis {
        if !t.notes.is_empty() {
            let _ = writeln!(
                h,
                "<p><b>Where our model differs, and why:</b> {}</p>",
                escape(&t.notes)
            );
        }
    }
    if !e.plots.is_empty() {
        h.push_str("<div class=\"plots\">\n");
        for p in &e.plots {
            let _ = writeln!(
                h,
                "<a href=\"{0}\"><img src=\"{0}\" alt=\"{1}\" loading=\"lazy\"></a>",
                escape(&href(p)),
                escape(p)
            );
        }
        h.push_str("</div>\n");
    }
    if let Some(replay) = &e.replay {
        let _ = writeln!(
            h,
            "<p class=\"replay\"><a href=\"{}\">Replay the run</a>: the vehicles in motion, with the order parameter under them (one page, works offline).</p>",
            escape(&href(replay))
        );
    }
    h.push_str("</section>\n");
}

fn metrics_table(h: &mut String, summary: &crate::output::Summary) {
    let Ok(serde_json::Value::Object(metrics)) = serde_json::to_value(&summary.metrics) else {
        return;
    };
    let _ = writeln!(
        h,
        "<details><summary>Metrics (summary.json): {} {} vehicle(s), {} s simulated, seed {}, controller {}</summary>",
        summary.vehicles,
        escape(&summary.plant),
        summary.simulated_s,
        summary.seed,
        escape(&summary.controller)
    );
    h.push_str("<table>\n");
    for (name, value) in &metrics {
        if value.is_null() {
            continue;
        }
        let shown = match value.as_f64() {
            Some(v) if value.is_f64() => format!("{v:.4}"),
            _ => value.to_string(),
        };
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td><td>{}</td></tr>",
            escape(name),
            escape(&shown)
        );
    }
    h.push_str("</table>\n</details>\n");
}

/// The whole page: a summary table of every scenario, a section per scenario, then the sweep
/// sections (already HTML).
pub fn page(entries: &[Entry], sweeps: &[String], footer: &str) -> String {
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    h.push_str("<title>Formation control: the thesis figures reproduced</title>\n");
    let _ = writeln!(h, "<style>{STYLE}</style>\n</head>\n<body>");
    h.push_str(
        "<h1>Formation control of underwater vehicles: the thesis figures reproduced</h1>\n",
    );
    h.push_str("<p>Each scenario of <code>models/scenarios/</code> flown by <code>harness run</code>: the thesis's figure and claim, whether the claim holds by the figure's criteria, our metrics, the notes on where our model differs, and the plots. Hold it beside chapters 2 to 5.</p>\n");
    h.push_str("<table>\n<tr><th>figure</th><th>scenario</th><th>claim holds</th></tr>\n");
    for e in entries {
        let status = if e.error.is_some() {
            "<span class=\"fails\">failed</span>".to_owned()
        } else {
            verdict_html(verdict(&e.checks)).to_owned()
        };
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td><a href=\"#{}\">{}</a></td><td>{}</td></tr>",
            e.thesis
                .as_ref()
                .map_or("–".to_owned(), |t| escape(&t.figure)),
            escape(&e.name),
            escape(&e.name),
            status
        );
    }
    h.push_str("</table>\n");
    for e in entries {
        entry_html(&mut h, e);
    }
    for s in sweeps {
        h.push_str(s);
    }
    let _ = writeln!(
        h,
        "<p class=\"meta\">{}</p>\n</body>\n</html>",
        escape(footer)
    );
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_markup_and_quotes() {
        assert_eq!(
            escape("a < b && \"c\" > 'd'"),
            "a &lt; b &amp;&amp; &quot;c&quot; &gt; &#39;d&#39;"
        );
        assert_eq!(href("fig 1/trajectories.svg"), "fig%201/trajectories.svg");
    }
}
