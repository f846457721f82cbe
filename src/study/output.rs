//! What a study writes: `<name>.csv`, `<name>.md` and `<name>.png` per
//! study, and one `study.rrd` with every curve, viewable beside the runs.

use super::{Figure, StudyError, StudyReport, Sweep};
use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Once;

fn output_error(path: &Path, e: impl std::fmt::Display) -> StudyError {
    StudyError::Output { path: path.display().to_string(), message: e.to_string() }
}

/// `map_err` adaptor naming the file.
fn oe<'a, E: std::fmt::Display>(path: &'a Path) -> impl Fn(E) -> StudyError + 'a {
    move |e| output_error(path, e)
}

fn write_file(path: &Path, text: &str) -> Result<(), StudyError> {
    std::fs::write(path, text).map_err(|e| output_error(path, e))
}

/// A run of a study: (sweep index, sample index).
type RunId = (usize, usize);

/// Markers for the CSV: on the Pareto front, and the recommended run of its sweep.
fn flags(r: &StudyReport) -> (Vec<RunId>, Vec<RunId>) {
    let front = r.pareto_front().iter().map(|f| (f.sweep, f.sample)).collect();
    let rec =
        r.sweeps.iter().enumerate().filter_map(|(i, sw)| sw.recommended_index(sw.tolerance).map(|j| (i, j))).collect();
    (front, rec)
}

/// The study as CSV: one line per run.
pub fn csv(r: &StudyReport) -> String {
    let (front, rec) = flags(r);
    let mut s = String::from(
        "study,knob,setting,h,error,time_median_s,time_min_s,time_max_s,repeats,tolerance,on_pareto_front,recommended\n",
    );
    for (i, sw) in r.sweeps.iter().enumerate() {
        for (j, x) in sw.samples.iter().enumerate() {
            let _ = writeln!(
                s,
                "{},\"{}\",{:e},{:e},{:e},{:e},{:e},{:e},{},{:e},{},{}",
                r.name,
                sw.knob,
                x.setting,
                x.h,
                x.error,
                x.time.median,
                x.time.min,
                x.time.max,
                x.time.repeats,
                sw.tolerance,
                front.contains(&(i, j)),
                rec.contains(&(i, j))
            );
        }
    }
    s
}

fn order_text(sw: &Sweep) -> String {
    sw.observed_order().map_or_else(|| "–".into(), |p| format!("{p:.2}"))
}

fn fmt_setting(v: f64) -> String {
    if v.fract() == 0.0 && v.abs() < 1e6 { format!("{v}") } else { format!("{v:.3e}") }
}

/// The study as Markdown: the case, the orders and recommendations, and a
/// table of every run.
pub fn markdown(r: &StudyReport) -> String {
    let mut s = format!("## Study `{}`\n\n", r.name);
    let _ = writeln!(s, "- Case: {}.", r.case);
    let _ = writeln!(s, "- Error: {}.", r.error);
    let _ = writeln!(s, "- Study wall time: {:.1} s.\n", r.wall_s);
    s += "| knob | theory order | observed order (finest 3) | tolerance | recommended | its error | its time (s) |\n";
    s += "|---|---|---|---|---|---|---|\n";
    for (sw, best) in r.recommended() {
        let (set, err, t) = best.map_or(("none within tolerance".into(), "–".into(), "–".into()), |b| {
            (fmt_setting(b.setting), format!("{:.2e}", b.error), format!("{:.3e}", b.time.median))
        });
        let _ = writeln!(
            s,
            "| {} | {}{} ({}) | {} | {:.0e} | {} | {} | {} |",
            sw.knob,
            if sw.order_is_lower_bound { "≥ " } else { "" },
            sw.theory_order,
            sw.theory_note,
            order_text(sw),
            sw.tolerance,
            set,
            err,
            t
        );
    }
    if !r.preset_defaults.is_empty() {
        s += "\nPreset values: ";
        s += &r.preset_defaults.iter().map(|(k, v)| format!("`{k}` = {v}")).collect::<Vec<_>>().join("; ");
        s += ".\n";
    }
    s += "\n| knob | setting | error | time median (s) | min | max |\n|---|---|---|---|---|---|\n";
    for sw in &r.sweeps {
        for x in &sw.samples {
            let _ = writeln!(
                s,
                "| {} | {} | {:.3e} | {:.3e} | {:.3e} | {:.3e} |",
                sw.knob,
                fmt_setting(x.setting),
                x.error,
                x.time.median,
                x.time.min,
                x.time.max
            );
        }
    }
    s
}

static FONT: Once = Once::new();

pub(crate) fn register_font() {
    FONT.call_once(|| {
        // The bundled DejaVu Sans always parses; a failure would only lose the labels.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
    });
}

/// Smallest positive value plotted on a log axis.
const FLOOR: f64 = 1e-16;

/// Error against wall time, log–log, one curve per knob, the Pareto front
/// as a dashed black line, the recommended runs ringed, tolerances as
/// thin horizontal lines.
pub fn plot(r: &StudyReport, path: &Path) -> Result<(), StudyError> {
    register_font();
    let pts: Vec<(f64, f64)> = r
        .sweeps
        .iter()
        .flat_map(|sw| sw.samples.iter().map(|x| (x.time.median.max(FLOOR), x.error.max(FLOOR))))
        .collect();
    if pts.is_empty() {
        return Err(output_error(path, "the study has no runs"));
    }
    let tols = r.sweeps.iter().map(|s| s.tolerance);
    let (t0, t1) = pts.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let (e0, e1) = pts.iter().map(|p| p.1).chain(tols).fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
    let root = BitMapBackend::new(path, (1000, 650)).into_drawing_area();
    root.fill(&WHITE).map_err(oe(path))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(format!("biofilm study {}: error against wall time", r.name), ("sans-serif", 24))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(80)
        .build_cartesian_2d((t0 / 1.5..t1 * 1.5).log_scale(), (e0 / 3.0..e1 * 3.0).log_scale())
        .map_err(oe(path))?;
    chart
        .configure_mesh()
        .x_desc("wall time per solve (s, median)")
        .y_desc("error")
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .x_label_formatter(&|v| format!("{v:.0e}"))
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(oe(path))?;
    let (front, rec) = flags(r);
    for (i, sw) in r.sweeps.iter().enumerate() {
        let color = Palette99::pick(i).to_rgba();
        let curve: Vec<(f64, f64)> =
            sw.samples.iter().map(|x| (x.time.median.max(FLOOR), x.error.max(FLOOR))).collect();
        let label = format!("{}: order {} (theory {})", sw.knob, order_text(sw), sw.theory_order);
        chart
            .draw_series(LineSeries::new(curve.clone(), color.stroke_width(2)))
            .map_err(oe(path))?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(3)));
        chart.draw_series(curve.iter().map(|p| Circle::new(*p, 4, color.filled()))).map_err(oe(path))?;
        let tol = sw.tolerance;
        chart
            .draw_series(LineSeries::new(vec![(t0 / 1.5, tol), (t1 * 1.5, tol)], color.mix(0.5).stroke_width(1)))
            .map_err(oe(path))?;
        for &(si, sj) in &rec {
            if si == i {
                chart
                    .draw_series(std::iter::once(Circle::new(curve[sj], 9, color.stroke_width(2))))
                    .map_err(oe(path))?;
            }
        }
    }
    let mut fp: Vec<(f64, f64)> = front
        .iter()
        .map(|&(i, j)| {
            let x = &r.sweeps[i].samples[j];
            (x.time.median.max(FLOOR), x.error.max(FLOOR))
        })
        .collect();
    fp.sort_by(|a, b| a.0.total_cmp(&b.0));
    chart
        .draw_series(DashedLineSeries::new(fp, 6, 4, BLACK.stroke_width(1)))
        .map_err(oe(path))?
        .label("Pareto front (dashed); rings: recommended; thin lines: tolerances")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], BLACK));
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(oe(path))?;
    root.present().map_err(oe(path))?;
    Ok(())
}

/// A study's line figure, linear axes, the legend in the lower right.
pub fn plot_figure(f: &Figure, path: &Path) -> Result<(), StudyError> {
    register_font();
    let all = f.series.iter().flat_map(|s| s.points.iter());
    let (x0, x1, y0, y1) = all.fold((f64::MAX, f64::MIN, f64::MAX, f64::MIN), |(a, b, c, d), p| {
        (a.min(p.0), b.max(p.0), c.min(p.1), d.max(p.1))
    });
    let pad = 0.05 * (y1 - y0).max(1e-12);
    let (x0, x1) = f.x_range.unwrap_or((x0, x1));
    let (y0, y1) = f.y_range.map_or((y0 - pad, y1 + pad), |r| r);
    if !(x0 < x1 && y0 < y1) {
        return Err(output_error(path, "the figure has no extent"));
    }
    let root = BitMapBackend::new(path, (1000, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(oe(path))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(&f.title, ("sans-serif", 20))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(oe(path))?;
    chart
        .configure_mesh()
        .x_desc(&f.x_label)
        .y_desc(&f.y_label)
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(oe(path))?;
    for (i, s) in f.series.iter().enumerate() {
        let color = if i == 0 { BLACK.to_rgba() } else { Palette99::pick(i).to_rgba() };
        let pts = s.points.clone();
        let drawn = if s.dashed {
            chart.draw_series(DashedLineSeries::new(pts.clone(), 8, 5, color.stroke_width(2))).map_err(oe(path))?
        } else {
            chart.draw_series(LineSeries::new(pts.clone(), color.stroke_width(2))).map_err(oe(path))?
        };
        drawn.label(&s.label).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(3)));
        if s.markers {
            chart.draw_series(pts.iter().map(|p| Circle::new(*p, 3, color.filled()))).map_err(oe(path))?;
        }
    }
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(oe(path))?;
    root.present().map_err(oe(path))?;
    Ok(())
}

fn slug(s: &str) -> String {
    s.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '_' }).collect()
}

/// Logs every study's curves to one recording: per knob a line strip and
/// labelled points in (log₁₀ time, log₁₀ error), under `study/<name>/`,
/// and the Markdown table as a text document.
pub fn log_rerun(reports: &[StudyReport], path: &Path) -> Result<(), StudyError> {
    let rec = rerun::RecordingStreamBuilder::new("biofilm-study").save(path).map_err(oe(path))?;
    for r in reports {
        for (i, sw) in r.sweeps.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            let c = rerun::Color::from_rgb(color.0, color.1, color.2);
            let pts: Vec<[f32; 2]> = sw
                .samples
                .iter()
                .map(|x| [x.time.median.max(FLOOR).log10() as f32, x.error.max(FLOOR).log10() as f32])
                .collect();
            let labels: Vec<String> =
                sw.samples.iter().map(|x| format!("{} = {}", sw.knob, fmt_setting(x.setting))).collect();
            let base = format!("study/{}/{}", r.name, slug(&sw.knob));
            rec.log_static(format!("{base}/curve"), &rerun::LineStrips2D::new([pts.clone()]).with_colors([c]))
                .map_err(oe(path))?;
            rec.log_static(
                format!("{base}/runs"),
                &rerun::Points2D::new(pts).with_labels(labels).with_colors([c]).with_radii([0.03]),
            )
            .map_err(oe(path))?;
        }
        rec.log_static(
            format!("study/{}/table", r.name),
            &rerun::TextDocument::from_markdown(format!(
                "{}\n\nAxes of the curves: log₁₀ wall time (s), log₁₀ error.",
                markdown(r)
            )),
        )
        .map_err(oe(path))?;
    }
    rec.flush_blocking().map_err(oe(path))?;
    Ok(())
}

/// Writes `<name>.csv`, `<name>.md`, `<name>.png` (and `<name>_<figure>.png`
/// for each of its figures) for each report and
/// `study.rrd` for all of them into `dir` (created if missing). Returns the
/// files written.
pub fn write_all(reports: &[StudyReport], dir: &Path) -> Result<Vec<PathBuf>, StudyError> {
    std::fs::create_dir_all(dir).map_err(|e| output_error(dir, e))?;
    let mut files = Vec::new();
    for r in reports {
        let csv_path = dir.join(format!("{}.csv", r.name));
        write_file(&csv_path, &csv(r))?;
        let md_path = dir.join(format!("{}.md", r.name));
        write_file(&md_path, &markdown(r))?;
        let png_path = dir.join(format!("{}.png", r.name));
        plot(r, &png_path)?;
        files.extend([csv_path, md_path, png_path]);
        for f in &r.figures {
            let p = dir.join(format!("{}_{}.png", r.name, f.name));
            plot_figure(f, &p)?;
            files.push(p);
        }
    }
    let rrd = dir.join("study.rrd");
    log_rerun(reports, &rrd)?;
    files.push(rrd);
    Ok(files)
}
