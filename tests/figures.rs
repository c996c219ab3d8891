//! The SVG figures, read back as XML: series, axes, units, legends, markers.
//!
//! Series are told apart by their stroke colour (one per role, `figures::style`); the
//! data-to-pixel maps of a panel are fitted to its numeric tick labels.

use std::process::Command;
use std::sync::OnceLock;

use ftc::figures::chart::{Style, MAX_POINTS};
use ftc::figures::{self, style, Figure};
use ftc::{simulate, Scenario, SimResult, Status};

/// The paper preset, its FTC and baseline runs (each computed once).
fn paper() -> &'static (Scenario, SimResult, SimResult) {
    static RUNS: OnceLock<(Scenario, SimResult, SimResult)> = OnceLock::new();
    RUNS.get_or_init(|| {
        let scenario = Scenario::from_json_str("{}").unwrap();
        let ftc = simulate(&scenario);
        let baseline = simulate(&Scenario::from_json_str(r#"{"controller": "baseline"}"#).unwrap());
        (scenario, ftc, baseline)
    })
}

/// A drawn figure: its polylines (stroke, points), filled rectangles (fill, x, y, width,
/// height) and texts (x, y, anchor, content).
struct Svg {
    lines: Vec<(String, Vec<(f64, f64)>)>,
    rects: Vec<(String, [f64; 4])>,
    texts: Vec<(f64, f64, String, String)>,
}

/// The colour of `style` as the SVG writes it.
fn hex(style: &Style) -> String {
    let (r, g, b) = (style.color.0, style.color.1, style.color.2);
    format!("#{r:02X}{g:02X}{b:02X}")
}

impl Svg {
    fn parse(svg: &str) -> Self {
        assert!(svg.len() < 1_000_000, "an SVG of {} bytes", svg.len());
        let doc = roxmltree::Document::parse(svg).expect("well-formed SVG");
        let root = doc.root_element();
        assert_eq!((root.attribute("width"), root.attribute("height")), (Some("900"), Some("700")));
        let num = |n: &roxmltree::Node, a: &str| n.attribute(a).unwrap().parse::<f64>().unwrap();
        let mut lines = Vec::new();
        let mut rects = Vec::new();
        let mut texts = Vec::new();
        for node in doc.descendants() {
            match node.tag_name().name() {
                "polyline" => {
                    let points = node
                        .attribute("points")
                        .unwrap()
                        .split_whitespace()
                        .map(|p| {
                            let (x, y) = p.split_once(',').unwrap();
                            (x.parse().unwrap(), y.parse().unwrap())
                        })
                        .collect();
                    lines.push((node.attribute("stroke").unwrap().to_owned(), points));
                }
                "rect" if node.attribute("fill").is_some_and(|f| f != "none") => rects.push((
                    node.attribute("fill").unwrap().to_owned(),
                    ["x", "y", "width", "height"].map(|a| num(&node, a)),
                )),
                "text" => texts.push((
                    num(&node, "x"),
                    num(&node, "y"),
                    node.attribute("text-anchor").unwrap_or_default().to_owned(),
                    node.text().unwrap_or_default().trim().to_owned(),
                )),
                _ => {}
            }
        }
        Self { lines, rects, texts }
    }

    /// The polylines drawn in `style`'s colour.
    fn lines_of(&self, style: &Style) -> Vec<&Vec<(f64, f64)>> {
        let stroke = hex(style);
        self.lines.iter().filter(|(s, _)| *s == stroke).map(|(_, p)| p).collect()
    }

    /// The bands filled in `style`'s colour (taller than a legend sample) as `(x from, x to, y top)` px.
    fn bands_of(&self, style: &Style) -> Vec<(f64, f64, f64)> {
        let fill = hex(style);
        let bands = self.rects.iter().filter(|(f, r)| *f == fill && r[3] > 30.0);
        bands.map(|(_, [x, y, w, _])| (*x, x + w, *y)).collect()
    }

    /// The long polylines of `style` (data series, not legend samples or dashes), top panel first.
    fn series_of(&self, style: &Style) -> Vec<&Vec<(f64, f64)>> {
        let mut series: Vec<_> = self.lines_of(style).into_iter().filter(|p| p.len() > 50).collect();
        series.sort_by(|a, b| a[0].1.total_cmp(&b[0].1));
        series
    }

    fn has_text(&self, content: &str) -> bool {
        self.texts.iter().any(|t| t.3 == content)
    }

    fn title(&self) -> &str {
        &self.texts[0].3
    }

    /// Numeric labels with this anchor as `(value, x, y)`.
    fn ticks(&self, anchor: &str) -> Vec<(f64, f64, f64)> {
        let numeric = self.texts.iter().filter(|t| t.2 == anchor);
        numeric.filter_map(|(x, y, _, text)| Some((text.parse().ok()?, *x, *y))).collect()
    }

    /// The rows of time labels, one under each panel, top first: `(y, [(time, x)])`.
    fn rows(&self) -> Vec<(f64, Vec<(f64, f64)>)> {
        let mut rows: Vec<(f64, Vec<(f64, f64)>)> = Vec::new();
        for (value, x, y) in self.ticks("middle") {
            match rows.iter_mut().find(|(row, _)| (row - y).abs() < 0.5) {
                Some((_, row)) => row.push((value, x)),
                None => rows.push((y, vec![(value, x)])),
            }
        }
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        rows
    }

    /// The y pixel of each panel's time labels, top first: a panel's data lie above its
    /// own and below the previous panel's.
    fn time_rows(&self) -> Vec<f64> {
        self.rows().iter().map(|(y, _)| *y).collect()
    }

    /// The pixel maps of each panel, top first: time -> x and y pixel -> value.
    fn axes(&self) -> Vec<(Linear, Linear)> {
        // Each panel has a row of time labels under it, and its value labels above that row.
        let rows = self.rows();
        let values = self.ticks("end");
        let mut above = f64::MIN;
        rows.iter()
            .map(|(row, times)| {
                let labels: Vec<(f64, f64)> =
                    values.iter().filter(|(_, _, y)| *y > above && y < row).map(|(v, _, y)| (*y, *v)).collect();
                above = *row;
                assert!(times.len() >= 3 && labels.len() >= 3, "tick labels of a panel: {times:?} {labels:?}");
                (Linear::fit(times), Linear::fit(&labels))
            })
            .collect()
    }
}

/// `y = a + b x`, fitted through the first and last of `(x, y)` points and checked on the rest.
struct Linear(f64, f64);

impl Linear {
    fn fit(points: &[(f64, f64)]) -> Self {
        let (first, last) = (points[0], points[points.len() - 1]);
        let b = (last.1 - first.1) / (last.0 - first.0);
        let line = Linear(first.1 - b * first.0, b);
        // Within 1 of the fitted axis, or within the pixel the labels are rounded to where
        // one pixel spans more than 1 (a value axis over thousands).
        let tolerance = 1.0f64.max(b.abs());
        for (x, y) in points {
            assert!((line.at(*x) - y).abs() <= tolerance + 1e-6 * y.abs(), "tick {x} -> {y} off the axis");
        }
        line
    }

    fn at(&self, x: f64) -> f64 {
        self.0 + self.1 * x
    }
}

fn x_span(points: &[(f64, f64)]) -> (f64, f64) {
    points.iter().fold((f64::MAX, f64::MIN), |(lo, hi), p| (lo.min(p.0), hi.max(p.0)))
}

fn y_values<'a>(points: &'a [(f64, f64)], y: &'a Linear) -> impl Iterator<Item = f64> + 'a {
    points.iter().map(|p| y.at(p.1))
}

/// Each series of `style` has one line per panel, decimated, and spans the time axis.
fn assert_spans_time(svg: &Svg, style: &Style, axes: &[(Linear, Linear)], end: f64) {
    let series = svg.series_of(style);
    assert_eq!(series.len(), axes.len(), "one `{}` line per panel", style.label);
    for (points, (t, _)) in series.iter().zip(axes) {
        assert!(points.len() <= MAX_POINTS, "`{}` decimated: {} points", style.label, points.len());
        let (lo, hi) = x_span(points);
        assert!(
            (lo - t.at(0.0)).abs() <= 1.0 && (hi - t.at(end)).abs() <= 1.0,
            "`{}` spans {lo}..{hi} px",
            style.label
        );
    }
}

/// The x pixels of the vertical dashed markers of `style` in each panel.
fn marker_xs(svg: &Svg, style: &Style, panels: usize) -> Vec<f64> {
    let dashes: Vec<_> = svg.lines_of(style).into_iter().filter(|p| p.len() == 2 && p[0].0 == p[1].0).collect();
    let mut xs: Vec<f64> = dashes.iter().map(|p| p[0].0).collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    for x in &xs {
        let count = dashes.iter().filter(|p| p[0].0 == *x).count();
        assert!(count >= 3 * panels, "the marker at {x} px crosses every panel in dashes ({count})");
    }
    xs
}

fn assert_texts(svg: &Svg, texts: &[&str]) {
    for text in texts {
        assert!(svg.has_text(text), "no text `{text}` in {:?}", svg.texts.iter().map(|t| &t.3).collect::<Vec<_>>());
    }
}

#[test]
fn tracking_shows_state_model_input_in_degrees_with_fault_onsets() {
    let (scenario, ftc, _) = paper();
    let svg = Svg::parse(&figures::tracking(ftc, scenario).unwrap());
    assert_eq!(svg.title(), "Tracking: FTC, preset paper");
    assert_texts(&svg, &["V (m/s)", "γ (deg)", "χ (deg)", "time t (s)"]);
    assert_texts(&svg, &["plant state", "reference model", "reference input r", "fault onset", "σT", "σn σμ"]);
    let axes = svg.axes();
    assert_eq!(axes.len(), 3);
    assert_spans_time(&svg, &style::STATE, &axes, 60.0);
    assert_spans_time(&svg, &style::MODEL, &axes, 60.0);
    assert!(svg.lines_of(&style::INPUT).len() > 30, "the reference input is dashed");

    // chi in degrees: r_chi = 30 deg sin(pi t / 18), tracked closely.
    let chi = svg.series_of(&style::STATE)[2];
    let peak = y_values(chi, &axes[2].1).fold(f64::MIN, f64::max);
    assert!((peak - 30.0).abs() < 1.0, "chi peaks at {peak} deg");
    let gamma_m = svg.series_of(&style::MODEL)[1];
    let top = y_values(gamma_m, &axes[1].1).fold(f64::MIN, f64::max);
    assert!((top - 5.0).abs() < 0.1, "gamma_m holds {top} deg");

    // sigma_T starts its ramp at 10 s, sigma_n and sigma_mu step at 20 s.
    let xs = marker_xs(&svg, &style::FAULT, 3);
    let t = &axes[0].0;
    assert_eq!(xs.len(), 2, "{xs:?}");
    assert!((xs[0] - t.at(10.0)).abs() <= 1.0 && (xs[1] - t.at(20.0)).abs() <= 1.0, "{xs:?}");
    assert!(svg.lines_of(&style::DIVERGED).is_empty());
}

#[test]
fn estimates_show_sigma_hat_against_true_sigma() {
    let (scenario, ftc, _) = paper();
    let svg = Svg::parse(&figures::estimates(ftc, scenario).unwrap());
    assert_eq!(svg.title(), "LOE estimates: FTC, preset paper");
    assert_texts(&svg, &["σT of the thrust T (-)", "σn of the load factor n (-)", "σμ of the bank angle μ (-)"]);
    assert_texts(&svg, &["true σ", "estimate σ^", "projection bounds", "fault onset"]);
    let axes = svg.axes();
    assert_spans_time(&svg, &style::TRUE_SIGMA, &axes, 60.0);
    assert_spans_time(&svg, &style::ESTIMATE, &axes, 60.0);
    for (i, truth) in [1.0, 0.6, 0.8].into_iter().enumerate() {
        let estimate = svg.series_of(&style::ESTIMATE)[i];
        let end = axes[i].1.at(estimate.last().unwrap().1);
        assert!((end - truth).abs() < 0.02, "panel {i}: sigma^ ends at {end}, true {truth}");
    }
    let thrust = svg.series_of(&style::TRUE_SIGMA)[0];
    let low = y_values(thrust, &axes[0].1).fold(f64::MAX, f64::min);
    assert!((low - 0.4).abs() < 0.02, "sigma_T ramps down to {low}");
    assert_eq!(marker_xs(&svg, &style::FAULT, 3).len(), 2);
}

#[test]
fn controls_show_commands_in_kn_and_deg_with_limits() {
    let (scenario, ftc, _) = paper();
    let svg = Svg::parse(&figures::controls(ftc, scenario).unwrap());
    assert_eq!(svg.title(), "Controls: FTC, preset paper");
    assert_texts(&svg, &["T (kN)", "n (-)", "μ (deg)", "command", "limit", "fault onset"]);
    let axes = svg.axes();
    assert_spans_time(&svg, &style::COMMAND, &axes, 60.0);
    let commands = svg.series_of(&style::COMMAND);
    let thrust: Vec<f64> = y_values(commands[0], &axes[0].1).collect();
    let (lo, hi) = thrust.iter().fold((f64::MAX, f64::MIN), |(lo, hi), v| (lo.min(*v), hi.max(*v)));
    assert!(
        (lo - 40.4).abs() < 1.0 && (hi - 106.4).abs() < 1.0,
        "T within {lo}..{hi} kN (docs/model.md section 6: 40.4-106.4)"
    );
    let mu = y_values(commands[2], &axes[2].1).fold(0.0, |m: f64, v| m.max(v.abs()));
    assert!((mu - 94.0).abs() < 3.0, "|mu| up to {mu} deg");

    // The limits are horizontal dashes: T_max in the thrust panel, then +-n_max.
    let legend = svg.texts.iter().find(|t| t.3 == style::LIMIT.label).unwrap().1;
    let dashes =
        svg.lines_of(&style::LIMIT).into_iter().filter(|p| p.len() == 2 && p[0].1 == p[1].1 && p[0].1 != legend);
    let mut ys: Vec<f64> = dashes.map(|p| p[0].1).collect();
    ys.sort_by(f64::total_cmp);
    ys.dedup();
    assert_eq!(ys.len(), 3, "{ys:?}");
    let limits = [axes[0].1.at(ys[0]), axes[1].1.at(ys[1]), axes[1].1.at(ys[2])];
    let (t_max, n_max) = (scenario.plant.uav().unwrap().t_max * 1e-3, scenario.plant.uav().unwrap().n_max);
    for (drawn, expected) in limits.into_iter().zip([t_max, n_max, -n_max]) {
        assert!((drawn - expected).abs() < 0.05 * n_max, "limit drawn at {drawn}, expected {expected}");
    }
}

#[test]
fn comparison_overlays_ftc_and_baseline() {
    let (scenario, ftc, baseline) = paper();
    let svg = Svg::parse(&figures::comparison(ftc, baseline, scenario).unwrap());
    assert_eq!(svg.title(), "Tracking: FTC vs baseline, preset paper");
    assert_texts(
        &svg,
        &["V (m/s)", "γ (deg)", "χ (deg)", "FTC", "baseline (no FTC)", "reference model", "fault onset"],
    );
    let axes = svg.axes();
    for style in [style::FTC, style::BASELINE, style::MODEL] {
        assert_spans_time(&svg, &style, &axes, 60.0);
    }
    // Without FTC the faults pull V down by tens of m/s (Fig. 2); with FTC it stays at 300.
    let v_min = |style: &Style| y_values(svg.series_of(style)[0], &axes[0].1).fold(f64::MAX, f64::min);
    assert!(v_min(&style::BASELINE) < 280.0, "baseline V down to {}", v_min(&style::BASELINE));
    assert!((v_min(&style::FTC) - 300.0).abs() < 0.5, "FTC V down to {}", v_min(&style::FTC));
    assert_eq!(marker_xs(&svg, &style::FAULT, 3).len(), 2);
}

#[test]
fn a_diverged_run_says_so_and_marks_the_time() {
    let scenario =
        Scenario::from_json_str(r#"{"mode": "sampled", "comm_step": 0.01, "output_interval": 0.01}"#).unwrap();
    let result = simulate(&scenario);
    assert_eq!(result.status, Status::Diverged);
    let at = result.diverged_at.unwrap();
    for svg in [
        figures::tracking(&result, &scenario),
        figures::estimates(&result, &scenario),
        figures::controls(&result, &scenario),
    ] {
        let svg = Svg::parse(&svg.unwrap());
        assert!(svg.title().ends_with(&format!("diverged at t = {at:.3} s")), "{}", svg.title());
        assert_texts(&svg, &["diverged"]);
        let axes = svg.axes();
        let t = &axes[0].0;
        let xs = marker_xs(&svg, &style::DIVERGED, 3);
        assert_eq!(xs.len(), 1);
        assert!((xs[0] - t.at(at)).abs() <= 1.0, "diverged marker at {} px, expected {}", xs[0], t.at(at));
        for series in svg.lines.iter().filter(|(_, p)| p.len() > 50) {
            let (lo, hi) = x_span(&series.1);
            assert!(lo >= t.at(0.0) - 1.0 && hi <= t.at(at) + 1.0, "data stop at the divergence");
        }
    }
    let baseline = simulate(&Scenario { controller: ftc::ControllerKind::Baseline, ..scenario.clone() });
    let svg = Svg::parse(&figures::comparison(&result, &baseline, &scenario).unwrap());
    assert!(svg.title().contains(&format!("FTC diverged at t = {at:.3} s")), "{}", svg.title());
}

#[test]
fn figures_have_names_and_render_from_a_scenario() {
    for figure in Figure::ALL {
        assert_eq!(figure.name().parse::<Figure>().unwrap(), figure);
        assert_eq!(serde_json::to_value(figure).unwrap(), figure.name());
    }
    assert!("radar".parse::<Figure>().unwrap_err().contains("tracking, estimates, controls, comparison"));
    let scenario = Scenario::from_json_str(r#"{"duration": 5, "output_interval": 0.01}"#).unwrap();
    let svg = Svg::parse(&Figure::Comparison.render(&scenario).unwrap());
    assert_eq!(svg.series_of(&style::BASELINE).len(), 3);
    assert_eq!(svg.series_of(&style::FTC).len(), 3);
}

#[test]
fn cli_writes_the_figure() {
    let dir = std::env::temp_dir().join(format!("ftc-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("controls.svg");
    let out = Command::new(env!("CARGO_BIN_EXE_ftc"))
        .args(["plot", "--figure", "controls", "--controller", "baseline", "--duration", "5", "-o"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let svg = Svg::parse(&std::fs::read_to_string(&path).unwrap());
    assert_eq!(svg.title(), "Controls: baseline, preset paper");
    let out =
        Command::new(env!("CARGO_BIN_EXE_ftc")).args(["plot", "--figure", "radar", "-o"]).arg(&path).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("tracking"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The committed figures (README, docs/figures) are what `ftc plot` draws now, byte for byte;
/// `FTC_BLESS=1` (docs/figures/regenerate) writes them.
#[test]
fn committed_figures_are_the_paper_preset() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/figures");
    for (figure, title) in [
        (Figure::Tracking, "Tracking: FTC, preset paper"),
        (Figure::Estimates, "LOE estimates: FTC, preset paper"),
        (Figure::Controls, "Controls: FTC, preset paper"),
        (Figure::Comparison, "Tracking: FTC vs baseline, preset paper"),
    ] {
        let path = dir.join(format!("{figure}.svg"));
        let drawn = figure.render(&paper().0).unwrap();
        if std::env::var_os("FTC_BLESS").is_some() {
            std::fs::write(&path, &drawn).unwrap();
        }
        let text = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("{}: {e}; run docs/figures/regenerate", path.display()));
        assert!(text == drawn, "{} is not what `ftc plot` draws now; run docs/figures/regenerate", path.display());
        let svg = Svg::parse(&text);
        assert_eq!(svg.title(), title, "{}", path.display());
        assert_eq!(svg.axes().len(), 3);
    }
}

#[test]
fn the_flags_are_bands_and_the_governed_reference_a_line() {
    let scenario = Scenario { output_interval: 0.01, ..Scenario::preset("robust-governed").unwrap() };
    let result = simulate(&scenario);
    assert_eq!(result.status, Status::Completed);
    let svg = Svg::parse(&figures::estimates(&result, &scenario).unwrap());
    assert_texts(&svg, &["fault flag up"]);
    let axes = svg.axes();
    // One band per span of each fault_* at 1, from its rise to its fall, in its actuator's panel.
    let mut bands = svg.bands_of(&style::FLAG);
    bands.sort_by(|a, b| (a.2, a.0).partial_cmp(&(b.2, b.0)).unwrap());
    let mut expected = Vec::new();
    for (i, name) in ["fault_T", "fault_n", "fault_mu"].into_iter().enumerate() {
        let flag = result.signals.get(name).unwrap();
        let rise = result.time.iter().zip(flag).find(|(_, f)| **f == 1.0).map(|(t, _)| *t);
        let rise = rise.unwrap_or_else(|| panic!("{name} never rises"));
        assert!(flag[flag.len() - 1] == 1.0 && flag.iter().skip_while(|f| **f == 0.0).all(|f| *f == 1.0), "{name}");
        expected.push((axes[i].0.at(rise), axes[i].0.at(60.0)));
    }
    assert_eq!(bands.len(), 3, "{bands:?}");
    for ((from, to, _), (want_from, want_to)) in bands.iter().zip(&expected) {
        assert!(
            (from - want_from).abs() <= 1.0 && (to - want_to).abs() <= 1.0,
            "band {from}..{to}, flag {want_from}..{want_to}"
        );
    }
    // The flags rise within 2 s of the steps at 10, 20 and 30 s.
    for ((from, _, _), (onset, (t, _))) in bands.iter().zip([10.0, 20.0, 30.0].iter().zip(&axes)) {
        assert!(*from > t.at(*onset) && *from < t.at(onset + 2.0), "flag at {from} px, onset {onset} s");
    }

    let svg = Svg::parse(&figures::tracking(&result, &scenario).unwrap());
    assert_texts(&svg, &["governed reference r_gov", "reference input r"]);
    let (axes, rows) = (svg.axes(), svg.time_rows());
    // The dashes of the chi panel (above its time labels, below the gamma panel's) lie on
    // r_gov_chi in deg, to two pixels, and depart from the mission's r_chi by degrees.
    let (t, chi) = &axes[2];
    let seconds = |x: f64| (x - t.at(0.0)) / (t.at(60.0) - t.at(0.0)) * 60.0;
    let (r_gov, r_chi) = (result.signals.get("r_gov_chi").unwrap(), result.signals.get("r_chi").unwrap());
    let within = |signal: &[f64], x: f64, y: f64| {
        let near = result
            .time
            .iter()
            .zip(signal)
            .filter(|(s, _)| (seconds(x) - **s).abs() <= 1.5 * 60.0 / (t.at(60.0) - t.at(0.0)));
        let (lo, hi) =
            near.fold((f64::MAX, f64::MIN), |(lo, hi), (_, v)| (lo.min(v.to_degrees()), hi.max(v.to_degrees())));
        // Two pixels: the drawing rounds to whole pixels, the axis fitted to the labels is within one.
        let pixel = (chi.at(y) - chi.at(y + 1.0)).abs();
        chi.at(y) >= lo - 2.0 * pixel && chi.at(y) <= hi + 2.0 * pixel
    };
    let points: Vec<(f64, f64)> = svg
        .lines_of(&style::GOVERNED)
        .iter()
        .flat_map(|p| p.iter().copied())
        .filter(|p| p.1 > rows[1] && p.1 < rows[2])
        .collect();
    assert!(points.len() > 100, "{} points of r_gov_chi drawn", points.len());
    for (x, y) in &points {
        assert!(within(r_gov, *x, *y), "({x}, {y}) px is off r_gov_chi: {} deg at {} s", chi.at(*y), seconds(*x));
    }
    let apart = points.iter().filter(|(x, y)| !within(r_chi, *x, *y)).count();
    assert!(apart > 50, "{apart} of {} points of r_gov_chi off the mission's r_chi", points.len());
    let paper = Svg::parse(&figures::tracking(&paper().1, &paper().0).unwrap());
    assert!(paper.lines_of(&style::GOVERNED).is_empty(), "no governed line without the governor");
}
