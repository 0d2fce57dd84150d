//! The self-contained HTML report: data summary, figures (inline SVG), the
//! experiments' table, the model's parameters and the switching events.

use std::fmt::Write as _;

use cyclic_dmp::evaluate::Arm;
use cyclic_dmp::system_label;

use crate::figures::Figure;
use crate::study::Study;

/// The report's sections, `(id, heading)`, in order; every one is present
/// in every report.
pub const REPORT_SECTIONS: [(&str, &str); 6] = [
    ("data", "Data summary"),
    ("figures", "Figures"),
    ("evaluation", "Experiments E1-E4"),
    ("model", "Model parameters"),
    ("reproduction", "Reproduction"),
    ("events", "Switching events"),
];

/// The metrics of the experiments' table, `(name, explanation)`.
pub const METRIC_NOTES: [(&str, &str); 3] = [
    (
        "rmse",
        "position error of the reproduction against the mean of the demonstrations, aligned sample \
         by sample where at least half the demonstrations are defined (demo units). E1 and E4 \
         align by a neutral phase, linear between the reference coordinate's peaks after the motion \
         onset (not the phase under test); E2 aligns the first period by start time, demo time \
         scaled by T / T_demo.",
    ),
    (
        "max_acc",
        "largest absolute acceleration of the reproduction in the experiment's window (demo \
         units/s²): E2 the first period, E1 and E4 the whole motion.",
    ),
    (
        "demo_max_acc",
        "the same over the smoothed demonstrations in the same window, leaving out the last half \
         smoothing window of each recording (end effects of the smoother): what a good \
         reproduction should stay near.",
    ),
];

/// The experiments, `(id, paper, what is compared, what is expected)`.
const EXPERIMENTS: [(&str, &str, &str, &str); 4] = [
    (
        "E1",
        "Figs. 1-2",
        "instantaneous phase vs constant-frequency (Fourier) phase, damped system",
        "lower error with the instantaneous phase when the period drifts",
    ),
    (
        "E2",
        "Figs. 3-5",
        "undamped start-up and switch vs the damped system alone, first period",
        "much lower peak acceleration and error in the first period",
    ),
    (
        "E3",
        "Figs. 6-7",
        "switching vs damped only at baseline/amplitude changes",
        "no acceleration spikes at the change",
    ),
    (
        "E4",
        "Figs. 8-10",
        "goal on a line through the peaks vs per-cycle median baseline, translating coordinates \
         (damped system; line_switching: the line with the switching scheme)",
        "lower acceleration and error for a coordinate that translates",
    ),
];

/// Escapes text for HTML.
fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

/// The file name of a source label (the label itself if it has none).
fn file_name(source: &str) -> String {
    std::path::Path::new(source)
        .file_name()
        .map_or_else(|| source.to_owned(), |n| n.to_string_lossy().into_owned())
}

/// A number in the report's tables: 4 significant decimals, exponent form
/// (`1.2345e-3`), as `cyclic evaluate` prints it.
fn num(x: f64) -> String {
    format!("{x:.4e}")
}

const STYLE: &str = "body{font-family:system-ui,sans-serif;max-width:960px;margin:2em auto;\
padding:0 1em;color:#222;line-height:1.45}h1{font-size:1.7em}h2{border-bottom:1px solid #ccc;\
padding-bottom:.2em;margin-top:2em}table{border-collapse:collapse;margin:1em 0;font-size:.9em}\
th,td{border:1px solid #ccc;padding:.25em .6em;text-align:right}th{background:#f3f3f3}\
td.l,th.l{text-align:left}td:not(.l):not(.na){white-space:nowrap}figure{margin:1.5em 0}figure svg{max-width:100%;height:auto;\
border:1px solid #eee}figcaption{font-size:.9em;color:#444}code{background:#f5f5f5;\
padding:0 .2em}.na{color:#777;font-style:italic}nav a{margin-right:1em}";

/// The whole report as one HTML document with `figures` inline.
pub fn report_html(study: &Study, figures: &[Figure]) -> String {
    let mut h = String::with_capacity(figures.iter().map(|f| f.svg.len()).sum::<usize>() + 32_000);
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>cyclic report: {} demonstrations</title>\n<style>{STYLE}</style>\n</head>\n<body>\n\
         <h1>What cyclic learned from {} demonstrations</h1>\n",
        study.demos.len(),
        study.demos.len()
    );
    let _ = write!(
        h,
        "<p>A rhythmic dynamical system (cyclic DMP) learned with the instantaneous phase of every \
         sample, reproduced at period {:.3} s with the {} scheme.</p>\n<nav>",
        study.reproduction.period,
        scheme_name(study)
    );
    for (id, title) in REPORT_SECTIONS {
        let _ = write!(h, "<a href=\"#{id}\">{title}</a>");
    }
    h.push_str("</nav>\n");
    data_section(&mut h, study);
    figures_section(&mut h, figures);
    evaluation_section(&mut h, study);
    model_section(&mut h, study);
    reproduction_section(&mut h, study);
    events_section(&mut h, study);
    h.push_str("</body>\n</html>\n");
    h
}

fn scheme_name(study: &Study) -> &'static str {
    if study.reproduction.system.is_some() {
        "switching"
    } else {
        "damped"
    }
}

fn section(h: &mut String, k: usize) {
    let (id, title) = REPORT_SECTIONS[k];
    let _ = write!(h, "<section id=\"{id}\">\n<h2>{title}</h2>\n");
}

fn data_section(h: &mut String, study: &Study) {
    section(h, 0);
    let m = &study.model;
    let p = m.period();
    let _ = writeln!(
        h,
        "<p>Coordinates: {}; phase reference <code>{}</code>. Period over the demonstrations: mean \
         {:.3} s, range {:.3} to {:.3} s; sampling step {:.4} s; longest demonstration {:.2} s.</p>",
        study
            .set
            .names
            .iter()
            .map(|n| format!("<code>{}</code>", esc(n)))
            .collect::<Vec<_>>()
            .join(", "),
        esc(m.reference()),
        p.mean,
        p.min,
        p.max,
        m.dt(),
        m.longest_duration()
    );
    h.push_str(
        "<table><tr><th class=\"l\">demonstration</th><th>samples</th><th>duration (s)</th>\
         <th>cycles</th><th>mean period (s)</th><th>phase repairs</th><th>circularity</th></tr>\n",
    );
    for (k, d) in m.demos().iter().enumerate() {
        let period = p
            .per_demo
            .get(k)
            .map_or_else(|| "-".to_owned(), |x| format!("{x:.3}"));
        let _ = writeln!(
            h,
            "<tr><td class=\"l\" title=\"{}\">{}</td><td>{}</td><td>{:.2}</td><td>{}</td>\
             <td>{period}</td><td>{}</td><td>{:.3}</td></tr>",
            esc(&d.source),
            esc(&file_name(&d.source)),
            d.samples,
            d.duration,
            d.cycles,
            d.repairs,
            d.circularity
        );
    }
    h.push_str(
        "</table>\n<p>Phase repairs count backward steps of the raw phase that were removed; \
         circularity near 1 means the scaled phase plot is close to a circle.</p>\n</section>\n",
    );
}

fn figures_section(h: &mut String, figures: &[Figure]) {
    section(h, 1);
    for f in figures {
        let _ = write!(
            h,
            "<figure id=\"{}\">\n{}\n<figcaption><b>{}.</b> {}</figcaption>\n</figure>\n",
            esc(&f.id),
            f.svg,
            esc(&f.title),
            esc(&f.caption)
        );
    }
    h.push_str("</section>\n");
}

fn arm_rows(h: &mut String, id: &str, arm: &str, metrics: &Arm) {
    for (coord, m) in metrics {
        let _ = writeln!(
            h,
            "<tr><td class=\"l\">{id}</td><td class=\"l\">{}</td><td class=\"l\">{}</td>\
             <td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(arm),
            esc(coord),
            num(m.rmse),
            num(m.max_acc),
            num(m.demo_max_acc)
        );
    }
}

fn evaluation_section(h: &mut String, study: &Study) {
    section(h, 2);
    h.push_str(
        "<p>The paper's experiments, each comparing two arms on these demonstrations with the same \
         metrics, at the demonstrations' mean period.</p>\n<table><tr><th class=\"l\">id</th>\
         <th class=\"l\">paper</th><th class=\"l\">compares</th><th class=\"l\">expected</th></tr>\n",
    );
    for (id, paper, what, expected) in EXPERIMENTS {
        let _ = writeln!(
            h,
            "<tr><td class=\"l\">{id}</td><td class=\"l\">{paper}</td><td class=\"l\">{what}</td>\
             <td class=\"l\">{expected}</td></tr>"
        );
    }
    h.push_str("</table>\n");
    let Some(e) = &study.evaluation else {
        h.push_str(
            "<p class=\"na\">The experiments were not run for this report.</p>\n</section>\n",
        );
        return;
    };
    let _ = writeln!(
        h,
        "<table id=\"metrics\"><tr><th class=\"l\">experiment</th><th class=\"l\">arm</th>\
         <th class=\"l\">coordinate</th><th>rmse</th><th>max_acc</th><th>demo_max_acc</th></tr>"
    );
    for (arm, m) in &e.e1 {
        arm_rows(h, "E1", arm, m);
    }
    for (arm, m) in &e.e2 {
        arm_rows(h, "E2", arm, m);
    }
    match &e.e3 {
        Some(e3) => {
            for (arm, m) in e3 {
                arm_rows(h, "E3", arm, m);
            }
        }
        None => h.push_str(
            "<tr><td class=\"l\">E3</td><td class=\"l na\" colspan=\"5\">does not apply: \
             the demonstrations share no baseline or amplitude change</td></tr>\n",
        ),
    }
    match &e.e4 {
        Some(e4) => {
            for (arm, m) in e4 {
                arm_rows(h, "E4", arm, m);
            }
        }
        None => h.push_str(
            "<tr><td class=\"l\">E4</td><td class=\"l na\" colspan=\"5\">does not apply: no \
             coordinate translates</td></tr>\n",
        ),
    }
    let _ = write!(
        h,
        "</table>\n<p>Reproduction period of every arm: {:.3} s.</p>\n<dl>\n",
        e.period
    );
    for (name, note) in METRIC_NOTES {
        let _ = writeln!(h, "<dt><code>{name}</code></dt><dd>{note}</dd>");
    }
    h.push_str("</dl>\n</section>\n");
}

fn model_section(h: &mut String, study: &Study) {
    section(h, 3);
    let m = &study.model;
    let c = m.config();
    let plan = m.plan();
    let _ = write!(
        h,
        "<table><tr><th class=\"l\">parameter</th><th>value</th></tr>\n\
         <tr><td class=\"l\">alpha (eq. 2)</td><td>{}</td></tr>\n\
         <tr><td class=\"l\">beta (eq. 2)</td><td>{}</td></tr>\n\
         <tr><td class=\"l\">von Mises kernels N</td><td>{}</td></tr>\n\
         <tr><td class=\"l\">kernel width factor (h = factor x N)</td><td>{}</td></tr>\n\
         <tr><td class=\"l\">phase estimator</td><td>{:?}</td></tr>\n\
         <tr><td class=\"l\">regression</td><td>{:?}</td></tr>\n\
         <tr><td class=\"l\">mean initial phase (rad)</td><td>{:.4}</td></tr>\n\
         <tr><td class=\"l\">valley phase (rad)</td><td>{:.4}</td></tr>\n\
         <tr><td class=\"l\">hand-over phase (rad)</td><td>{:.4}</td></tr>\n\
         <tr><td class=\"l\">model file format version</td><td>{}</td></tr>\n</table>\n",
        c.alpha,
        c.beta,
        c.basis.n_kernels,
        c.basis.width_factor,
        c.phase.method,
        c.regression.mode,
        m.initial_phase(),
        m.valley_phase(),
        plan.handover_phase,
        m.format_version()
    );
    let u = esc(&study.unit);
    let _ = writeln!(
        h,
        "<table><tr><th class=\"l\">coordinate</th><th>goal ({u})</th><th>goal per cycle ({u})</th>\
         <th>amplitude ({u})</th><th>initial position ({u})</th><th>fit R²</th>\
         <th>residual RMS of f/A (1)</th><th>condition</th><th>samples</th><th>peak-level goal ({u})</th>\
         <th>final position ({u})</th></tr>"
    );
    for (k, d) in m.dofs().iter().enumerate() {
        let (peak_goal, final_pos) = plan
            .dofs
            .get(k)
            .map_or((f64::NAN, f64::NAN), |p| (p.damped.goal, p.final_position));
        let _ = writeln!(
            h,
            "<tr><td class=\"l\">{}</td><td>{:.5}</td><td>{:.5}</td><td>{:.5}</td><td>{:.5}</td>\
             <td>{:.5}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.5}</td><td>{:.5}</td></tr>",
            esc(&d.name),
            d.goal,
            d.goal_per_cycle,
            d.amplitude,
            d.initial_position,
            d.fit.r_squared,
            num(d.fit.residual_rms),
            num(d.fit.condition_estimate),
            d.fit.samples,
            peak_goal,
            final_pos
        );
    }
    h.push_str(
        "</table>\n<details><summary>Forcing-term weights w<sub>i</sub> per coordinate</summary>\n",
    );
    for d in m.dofs() {
        let w: Vec<String> = d.weights.iter().map(|x| format!("{x:.5}")).collect();
        let _ = writeln!(h, "<p><code>{}</code>: {}</p>", esc(&d.name), w.join(" "));
    }
    h.push_str("</details>\n</section>\n");
}

fn reproduction_section(h: &mut String, study: &Study) {
    section(h, 4);
    let r = &study.reproduction;
    let s = &study.spec;
    let given = |x: Option<f64>| x.map_or_else(|| "model default".to_owned(), |v| format!("{v} s"));
    let _ = write!(
        h,
        "<table><tr><th class=\"l\">setting</th><th class=\"l\">requested</th><th>used</th></tr>\n\
         <tr><td class=\"l\">period</td><td class=\"l\">{}</td><td>{:.3} s</td></tr>\n\
         <tr><td class=\"l\">duration</td><td class=\"l\">{}</td><td>{:.2} s</td></tr>\n\
         <tr><td class=\"l\">time step</td><td class=\"l\">{}</td><td>{:.4} s</td></tr>\n\
         <tr><td class=\"l\">amplitude scale</td><td class=\"l\">{}</td><td>{}</td></tr>\n\
         <tr><td class=\"l\">baseline shift</td><td class=\"l\">{}</td><td>{}</td></tr>\n\
         <tr><td class=\"l\">scheme</td><td class=\"l\">{:?}</td><td>{}</td></tr>\n\
         <tr><td class=\"l\">samples</td><td class=\"l\"></td><td>{}</td></tr>\n</table>\n</section>\n",
        given(s.period),
        r.period,
        given(s.duration),
        r.t.last().copied().unwrap_or(0.0),
        given(s.dt),
        r.t.get(1).copied().unwrap_or(0.0),
        s.amplitude_scale,
        s.amplitude_scale,
        s.baseline_shift,
        s.baseline_shift,
        s.scheme,
        scheme_name(study),
        r.t.len()
    );
}

fn events_section(h: &mut String, study: &Study) {
    section(h, 5);
    let r = &study.reproduction;
    if r.events.is_empty() {
        h.push_str(
            "<p class=\"na\">No switching events: the damped scheme runs one system throughout.</p>\n\
             </section>\n",
        );
        return;
    }
    let u = esc(&study.unit);
    let _ = write!(
        h,
        "<p>Every switch of a coordinate from one system to another. Position and velocity carry \
         over unchanged; the goal offset makes the new system's acceleration equal the old one's.</p>\n\
         <table><tr><th>t (s)</th><th>phase (rad)</th><th class=\"l\">coordinate</th>\
         <th class=\"l\">from</th><th class=\"l\">to</th><th>y ({u})</th><th>v ({u}/s)</th>\
         <th>a before ({u}/s²)</th><th>a after ({u}/s²)</th></tr>\n"
    );
    for e in &r.events {
        let _ = writeln!(
            h,
            "<tr><td>{:.3}</td><td>{:.4}</td><td class=\"l\">{}</td><td class=\"l\">{:?} ({})</td>\
             <td class=\"l\">{:?} ({})</td><td>{:.5}</td><td>{:.5}</td><td>{}</td><td>{}</td></tr>",
            e.t,
            e.phase,
            esc(r.names.get(e.dof).map_or("?", String::as_str)),
            e.from,
            system_label(e.from),
            e.to,
            system_label(e.to),
            e.y,
            e.v,
            num(e.a_before),
            num(e.a_after)
        );
    }
    h.push_str("</table>\n</section>\n");
}
