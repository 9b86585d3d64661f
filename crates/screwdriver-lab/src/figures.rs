//! The report's figures (PNG, plotters): the paper's Fig. 7-8, 9-10, 11-12, contact
//! persistence and the quarter turn's stages, with axis labels, legends and 95% intervals.

use std::path::{Path, PathBuf};

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use screwdriver::{nearest_branch, EpisodeRecord, Result};

use crate::trial_record::TrialRecord;

use crate::chart::{
    colour, drawn, mean_ci95, reads_ground_truth, write_png, y_range, DrawResult, ESTIMATE_COLOUR,
    FAMILY, LESS, MORE, TRUE_COLOUR,
};

fn episode<'a>(t: &'a TrialRecord, method: &str) -> Option<&'a EpisodeRecord> {
    t.episodes.iter().find(|e| e.method == method)
}

/// The longest episode's step count (0 without episodes).
fn max_steps(trials: &[TrialRecord]) -> usize {
    trials
        .iter()
        .flat_map(|t| &t.episodes)
        .map(|e| e.steps.len())
        .max()
        .unwrap_or(0)
}

/// Turned in each step (minus the yaw change): mean and 95% half-width over the episodes that
/// reached the step.
fn per_step_turn(trials: &[TrialRecord], method: &str, steps: usize) -> Vec<(f64, f64, f64)> {
    per_step(trials, method, steps, |e, k| {
        e.steps.get(k).map(|s| -s.yaw_change)
    })
}

/// Turned so far after each step: mean and 95% half-width over the episodes that reached it
/// (a dropped episode leaves the mean).
fn cumulative_turn(trials: &[TrialRecord], method: &str, steps: usize) -> Vec<(f64, f64, f64)> {
    per_step(trials, method, steps, |e, k| {
        (k < e.steps.len()).then(|| -e.steps[..=k].iter().map(|s| s.yaw_change).sum::<f64>())
    })
}

/// Share of the three fingertips in contact after each step: mean and 95% half-width.
fn contact_share(trials: &[TrialRecord], method: &str, steps: usize) -> Vec<(f64, f64, f64)> {
    per_step(trials, method, steps, |e, k| {
        let s = e.steps.get(k)?;
        Some(s.contacts_held.iter().filter(|&&x| x).count() as f64 / 3.0)
    })
}

/// (step, mean, 95% half-width) of `value` over `method`'s episodes, for every step that
/// some episode reached.
fn per_step(
    trials: &[TrialRecord],
    method: &str,
    steps: usize,
    value: impl Fn(&EpisodeRecord, usize) -> Option<f64>,
) -> Vec<(f64, f64, f64)> {
    (0..steps)
        .filter_map(|k| {
            let v: Vec<f64> = trials
                .iter()
                .filter_map(|t| value(episode(t, method)?, k))
                .collect();
            mean_ci95(&v).map(|(m, h)| (k as f64, m, h))
        })
        .collect()
}

/// (step, mean, 95% half-width) per step of a method, from the trials.
type PerStep = fn(&[TrialRecord], &str, usize) -> Vec<(f64, f64, f64)>;

/// A figure's drawing area.
type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// One line of a panel: its legend label, colour, and (x, y, 95% half-width) points; the
/// interval is drawn as a band when `band`.
struct Line {
    label: String,
    colour: RGBColor,
    points: Vec<(f64, f64, f64)>,
    band: bool,
}

/// The x and y axes' names, with units.
struct Axes<'a> {
    x: &'a str,
    y: &'a str,
}

const WIDTH: u32 = 1000;
const PANEL_HEIGHT: u32 = 320;
const GREY_BAND: RGBColor = RGBColor(228, 228, 228);

/// A panel's chart: f64 on both axes.
type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A titled chart over `x` and `y` with its grid and the axes' names (integer x ticks).
fn titled_chart<'a, 'b>(
    area: &'a Area<'b>,
    title: &str,
    axes: &Axes<'_>,
    x: (f64, f64),
    y: (f64, f64),
) -> std::result::Result<Chart<'a, 'b>, String> {
    let mut chart = drawn(
        ChartBuilder::on(area)
            .caption(title, (FAMILY, 20))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(70)
            .build_cartesian_2d(x.0..x.1, y.0..y.1),
    )?;
    drawn(
        chart
            .configure_mesh()
            .x_desc(axes.x)
            .y_desc(axes.y)
            .x_label_formatter(&|x| format!("{x:.0}"))
            .label_style((FAMILY, 14))
            .axis_desc_style((FAMILY, 15))
            .light_line_style(RGBColor(242, 242, 242))
            .bold_line_style(RGBColor(218, 218, 218))
            .draw(),
    )?;
    Ok(chart)
}

/// The chart's legend box at `position`.
fn draw_legend<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>, position: SeriesLabelPosition) -> DrawResult {
    drawn(
        chart
            .configure_series_labels()
            .position(position)
            .label_font((FAMILY, 14))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .draw(),
    )
}

/// One banded line per method of `value`'s per-step means.
fn method_lines(
    trials: &[TrialRecord],
    methods: &[String],
    steps: usize,
    value: PerStep,
) -> Vec<Line> {
    methods
        .iter()
        .map(|m| Line {
            label: m.clone(),
            colour: colour(m),
            points: value(trials, m, steps),
            band: true,
        })
        .collect()
}

/// What a line panel may draw beside its lines: a goal as a dashed horizontal line, and
/// marks (x, y, colour) drawn as crosses (the quarter turn's drops).
#[derive(Default)]
struct Extras {
    goal: Option<f64>,
    marks: Vec<(f64, f64, RGBColor)>,
}

/// A panel of lines over `x` (steps), the steps in `shaded` drawn as grey columns beneath.
fn line_panel(
    area: &Area<'_>,
    title: &str,
    axes: &Axes<'_>,
    x: (f64, f64),
    lines: &[Line],
    shaded: &[f64],
    legend: SeriesLabelPosition,
) -> DrawResult {
    let extras = Extras::default();
    line_panel_with(area, (title, axes, x), lines, shaded, legend, &extras)
}

/// [`line_panel`] with a goal line and marks.
fn line_panel_with(
    area: &Area<'_>,
    (title, axes, x): (&str, &Axes<'_>, (f64, f64)),
    lines: &[Line],
    shaded: &[f64],
    legend: SeriesLabelPosition,
    extras: &Extras,
) -> DrawResult {
    let y = y_range(
        lines
            .iter()
            .flat_map(|l| l.points.iter().flat_map(|p| [p.1 - p.2, p.1 + p.2]))
            .chain(extras.goal)
            .chain(extras.marks.iter().map(|m| m.1)),
        false,
    );
    let mut chart = titled_chart(area, title, axes, x, y)?;
    drawn(
        chart.draw_series(
            shaded
                .iter()
                .map(|&s| Rectangle::new([(s - 0.5, y.0), (s + 0.5, y.1)], GREY_BAND.filled())),
        ),
    )?;
    if let Some(goal) = extras.goal {
        let dashes = (0..)
            .map(|i| x.0 + f64::from(i) * 0.6)
            .take_while(|&a| a < x.1)
            .map(|a| {
                PathElement::new(
                    vec![(a, goal), ((a + 0.35).min(x.1), goal)],
                    BLACK.stroke_width(2),
                )
            });
        drawn(chart.draw_series(dashes))?
            .label(format!("goal ({goal:.3} rad)"))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], BLACK.stroke_width(2)));
    }
    for line in lines {
        let colour = line.colour;
        if line.band && line.points.len() > 1 {
            let upper = line.points.iter().map(|p| (p.0, p.1 + p.2));
            let lower = line.points.iter().rev().map(|p| (p.0, p.1 - p.2));
            let outline: Vec<(f64, f64)> = upper.chain(lower).collect();
            drawn(chart.draw_series(std::iter::once(Polygon::new(
                outline,
                colour.mix(0.18).filled(),
            ))))?;
        }
        drawn(chart.draw_series(LineSeries::new(
            line.points.iter().map(|p| (p.0, p.1)),
            colour.stroke_width(2),
        )))?
        .label(line.label.as_str())
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], colour.stroke_width(3)));
        drawn(
            chart.draw_series(
                line.points
                    .iter()
                    .map(|p| Circle::new((p.0, p.1), 3, colour.filled())),
            ),
        )?;
    }
    drawn(
        chart.draw_series(
            extras
                .marks
                .iter()
                .map(|&(x, y, c)| Cross::new((x, y), 5, c.stroke_width(2))),
        ),
    )?;
    draw_legend(&mut chart, legend)
}

/// Steps 0..n-1 as the x range, with half a step of margin.
fn step_range(steps: usize) -> (f64, f64) {
    (-0.5, steps.max(1) as f64 - 0.5)
}

/// Fig. 7-8: estimated and true roll, pitch and yaw (rad) over the steps of the first `method`
/// episode without a drop; the yaw truth on the estimate's half-turn branch.
pub fn pose_figure(trials: &[TrialRecord], method: &str, path: &Path) -> Result<bool> {
    let full = trials
        .iter()
        .filter_map(|t| episode(t, method).map(|e| (t.trial, e)))
        .find(|(_, e)| !e.dropped)
        .or_else(|| {
            trials
                .first()
                .and_then(|t| episode(t, method).map(|e| (t.trial, e)))
        });
    let Some((trial, e)) = full else {
        return Ok(false);
    };
    write_png(path, (WIDTH, 3 * PANEL_HEIGHT), |root| {
        let panels = root.split_evenly((3, 1));
        for (axis, area) in panels.iter().enumerate() {
            let truth = e.steps.iter().map(|s| {
                let v = if axis == 2 {
                    nearest_branch(s.truth_rpy[2], s.estimate_rpy[2], 2)
                } else {
                    s.truth_rpy[axis]
                };
                (s.step as f64, v, 0.0)
            });
            let estimate = e
                .steps
                .iter()
                .map(|s| (s.step as f64, s.estimate_rpy[axis], 0.0));
            let name = ["Roll", "Pitch", "Yaw"][axis];
            let lines = [
                Line {
                    label: "true".into(),
                    colour: TRUE_COLOUR,
                    points: truth.collect(),
                    band: false,
                },
                Line {
                    label: "estimated (FPFH + RANSAC, ICP)".into(),
                    colour: ESTIMATE_COLOUR,
                    points: estimate.collect(),
                    band: false,
                },
            ];
            let title = format!("{name} of the screwdriver, {method}, test trial {trial}");
            let y = format!("{} (rad)", name.to_lowercase());
            let axes = Axes { x: "step", y: &y };
            let legend = if axis == 2 {
                SeriesLabelPosition::UpperRight
            } else {
                SeriesLabelPosition::LowerRight
            };
            let x = step_range(e.steps.len());
            line_panel(area, &title, &axes, x, &lines, &[], legend)?;
        }
        Ok(())
    })?;
    Ok(true)
}

/// Fig. 9-10 or 11-12: per trial, turned(`method`) - turned(`reference`, the baseline), as
/// bars coloured by sign about a zero line (top), and the mean turn per step of both with
/// their 95% intervals (bottom).
pub fn paired_figure(
    trials: &[TrialRecord],
    (method, reference): (&str, &str),
    path: &Path,
) -> Result<bool> {
    let diffs: Vec<(f64, f64)> = trials
        .iter()
        .filter_map(|t| {
            let (m, b) = (episode(t, method)?, episode(t, reference)?);
            Some((t.trial as f64, b.final_yaw_change - m.final_yaw_change))
        })
        .collect();
    if diffs.is_empty() {
        return Ok(false);
    }
    let steps = max_steps(trials).max(1);
    let lines = [
        Line {
            label: reference.into(),
            colour: colour(reference),
            points: per_step_turn(trials, reference, steps),
            band: true,
        },
        Line {
            label: method.to_string(),
            colour: colour(method),
            points: per_step_turn(trials, method, steps),
            band: true,
        },
    ];
    let n = trials.len() as f64;
    write_png(path, (WIDTH, 2 * PANEL_HEIGHT + 40), |root| {
        let (top, bottom) = root.split_vertically(PANEL_HEIGHT + 40);
        paired_bars(&top, method, &diffs, n)?;
        let axes = Axes {
            x: "step",
            y: "turned in the step (rad)",
        };
        let title = "Mean turn per step, with its 95% interval";
        let legend = SeriesLabelPosition::UpperRight;
        line_panel(
            &bottom,
            title,
            &axes,
            step_range(steps),
            &lines,
            &[],
            legend,
        )
    })?;
    Ok(true)
}

/// The per-trial differences as bars, green above zero and red below.
fn paired_bars(area: &Area<'_>, method: &str, diffs: &[(f64, f64)], n: f64) -> DrawResult {
    let y = y_range(diffs.iter().map(|d| d.1), true);
    let mean = diffs.iter().map(|d| d.1).sum::<f64>() / diffs.len() as f64;
    let title = format!(
        "Turned by {method} minus the baseline, per paired trial (mean {mean:+.3} rad, {} trials)",
        diffs.len()
    );
    let axes = Axes {
        x: "test trial",
        y: "difference (rad)",
    };
    let mut chart = titled_chart(area, &title, &axes, (-1.0, n), y)?;
    drawn(chart.draw_series(diffs.iter().map(|&(x, d)| {
        let c = if d >= 0.0 { MORE } else { LESS };
        Rectangle::new([(x - 0.4, 0.0), (x + 0.4, d)], c.filled())
    })))?;
    drawn(chart.draw_series(LineSeries::new(
        [(-1.0, 0.0), (n, 0.0)],
        BLACK.stroke_width(1),
    )))?;
    for (label, c) in [
        (format!("{method} turned more"), MORE),
        (format!("{method} turned less"), LESS),
    ] {
        drawn(chart.draw_series(std::iter::empty::<Rectangle<(f64, f64)>>()))?
            .label(label)
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 14, y + 6)], c.filled()));
    }
    draw_legend(&mut chart, SeriesLabelPosition::LowerRight)
}

/// Contact persistence: the share of fingertips touching after each step, per method (top),
/// and the mean turned so far per step (bottom), each with its 95% interval.
pub fn contacts_figure(trials: &[TrialRecord], methods: &[String], path: &Path) -> Result<bool> {
    let steps = max_steps(trials);
    if steps == 0 {
        return Ok(false);
    }
    let shares = method_lines(trials, methods, steps, contact_share);
    let turned = method_lines(trials, methods, steps, cumulative_turn);
    write_png(path, (WIDTH, 2 * PANEL_HEIGHT), |root| {
        let panels = root.split_evenly((2, 1));
        let axes = Axes {
            x: "step",
            y: "share in contact",
        };
        let title = "Fingertips in contact after each step, with the 95% interval";
        let legend = SeriesLabelPosition::LowerLeft;
        line_panel(
            &panels[0],
            title,
            &axes,
            step_range(steps),
            &shares,
            &[],
            legend,
        )?;
        let axes = Axes {
            x: "step",
            y: "turned so far (rad)",
        };
        let title = "Mean turned so far, with its 95% interval";
        let legend = SeriesLabelPosition::UpperLeft;
        line_panel(
            &panels[1],
            title,
            &axes,
            step_range(steps),
            &turned,
            &[],
            legend,
        )
    })?;
    Ok(true)
}

/// The quarter turn: the mean turned so far (rad) against the step, per method, with its 95%
/// interval, over the episodes that reached the step (a dropped episode leaves the mean); the
/// regrasps' steps shaded grey (their place in the schedule is the same for every seed).
/// `false` (nothing written) for episodes of one stage.
pub fn stages_figure(trials: &[TrialRecord], methods: &[String], path: &Path) -> Result<bool> {
    let longest = trials
        .iter()
        .flat_map(|t| &t.episodes)
        .max_by_key(|e| e.steps.len());
    let Some(longest) = longest.filter(|e| e.steps.iter().any(|s| s.stage > 0)) else {
        return Ok(false);
    };
    let steps = longest.steps.len();
    let mut lines = method_lines(trials, methods, steps, cumulative_turn);
    let mut marks = Vec::new();
    for (line, m) in lines.iter_mut().zip(methods) {
        let episodes: Vec<&EpisodeRecord> = trials.iter().filter_map(|t| episode(t, m)).collect();
        let dropped: Vec<&&EpisodeRecord> = episodes.iter().filter(|e| e.dropped).collect();
        for e in &dropped {
            let turned = -e.steps.iter().map(|s| s.yaw_change).sum::<f64>();
            marks.push((e.steps.len().saturating_sub(1) as f64, turned, line.colour));
        }
        line.label = format!("{m} ({} of {} dropped)", dropped.len(), episodes.len());
    }
    // Both tasks aim for a quarter turn.
    let goal = Some(screwdriver::QUARTER_TURN.abs());
    let shaded = regrasp_steps(longest);
    write_png(path, (WIDTH, PANEL_HEIGHT + 120), |root| {
        let axes = Axes {
            x: "step (grey: regrasp steps)",
            y: "turned so far (rad; the mean over the episodes still held)",
        };
        let title = "The quarter turn: mean turned so far (95% interval); x: a drop";
        let legend = SeriesLabelPosition::UpperLeft;
        let extras = Extras { goal, marks };
        let frame = (title, &axes, step_range(steps));
        line_panel_with(root, frame, &lines, &shaded, legend, &extras)
    })?;
    Ok(true)
}

/// One seed's episodes (`run --plot`): each method's turned so far (rad) against the step,
/// the goal as a dashed line, the regrasp steps shaded and each drop marked. `Err` if there
/// is no episode or the file cannot be written.
pub fn episode_figure(records: &[EpisodeRecord], path: &Path) -> Result<()> {
    // The first method's episode among the longest: its regrasps are the schedule's (the
    // expert's recoveries also lift a fingertip, so its episode would shade those too).
    let Some(longest) = records.iter().rev().max_by_key(|e| e.steps.len()) else {
        return Err(screwdriver::TaskError::Invalid {
            name: "episode figure",
            reason: "no episode to plot".into(),
        });
    };
    let steps = longest.steps.len();
    let turned = |e: &EpisodeRecord| -> Vec<(f64, f64, f64)> {
        let mut sum = 0.0;
        let steps = e.steps.iter().map(|s| {
            sum -= s.yaw_change;
            (s.step as f64, sum, 0.0)
        });
        steps.collect()
    };
    let lines: Vec<Line> = records
        .iter()
        .map(|e| Line {
            label: format!("{}{}", e.method, if e.dropped { " (dropped)" } else { "" }),
            colour: colour(&e.method),
            points: turned(e),
            band: false,
        })
        .collect();
    let marks = records
        .iter()
        .zip(&lines)
        .filter(|(e, _)| e.dropped)
        .filter_map(|(_, l)| l.points.last().map(|p| (p.0, p.1, l.colour)))
        .collect();
    let shaded = regrasp_steps(longest);
    let seed = longest.seed;
    write_png(path, (WIDTH, PANEL_HEIGHT + 120), |root| {
        let axes = Axes {
            x: "step (grey: regrasp steps)",
            y: "turned so far (rad)",
        };
        let title = format!("Seed {seed}: turned so far by each method; x: a drop");
        let extras = Extras {
            goal: Some(screwdriver::QUARTER_TURN.abs()),
            marks,
        };
        let frame = (title.as_str(), &axes, step_range(steps));
        line_panel_with(
            root,
            frame,
            &lines,
            &shaded,
            SeriesLabelPosition::UpperLeft,
            &extras,
        )
    })
}

/// Where the quarter turn's episodes fail (`failures.png`): on top, each method's drops as
/// shares of its episodes, stacked by the stage they happened in (turn, index regrasp,
/// thumb-middle regrasp, any other: the expert's recoveries); below, the share of episodes
/// still held against the step. False (nothing written) for a task of one stage.
pub fn failures_figure(trials: &[TrialRecord], methods: &[String], path: &Path) -> Result<bool> {
    let steps = max_steps(trials);
    let staged = trials
        .iter()
        .flat_map(|t| &t.episodes)
        .any(|e| e.steps.iter().any(|s| s.stage > 0));
    if !staged || methods.is_empty() {
        return Ok(false);
    }
    let kinds = ["turn", "index-regrasp", "thumb-middle-regrasp"];
    let drops: Vec<[f64; 4]> = methods
        .iter()
        .map(|m| {
            let episodes: Vec<&EpisodeRecord> =
                trials.iter().filter_map(|t| episode(t, m)).collect();
            let n = episodes.len().max(1) as f64;
            let mut by_kind = [0.0; 4];
            for e in episodes.iter().filter(|e| e.dropped) {
                let mode = e.steps.last().map(|s| s.mode.name());
                let k = kinds.iter().position(|k| Some(*k) == mode).unwrap_or(3);
                by_kind[k] += 100.0 / n;
            }
            by_kind
        })
        .collect();
    let held = |m: &str| -> Vec<(f64, f64, f64)> {
        let episodes: Vec<&EpisodeRecord> = trials.iter().filter_map(|t| episode(t, m)).collect();
        let n = episodes.len().max(1) as f64;
        (0..steps)
            .map(|k| {
                let kept = episodes
                    .iter()
                    .filter(|e| !e.dropped || k + 1 < e.steps.len());
                (k as f64, 100.0 * kept.count() as f64 / n, 0.0)
            })
            .collect()
    };
    let lines: Vec<Line> = methods
        .iter()
        .map(|m| Line {
            label: m.clone(),
            colour: colour(m),
            points: held(m),
            band: false,
        })
        .collect();
    write_png(path, (WIDTH, 2 * PANEL_HEIGHT + 80), |root| {
        let (top, bottom) = root.split_vertically(PANEL_HEIGHT + 40);
        drop_bars(&top, methods, &drops)?;
        let axes = Axes {
            x: "step",
            y: "episodes still held (%)",
        };
        let title = "Episodes not yet dropped, against the step";
        let frame = (title, &axes, step_range(steps));
        let legend = SeriesLabelPosition::LowerLeft;
        line_panel_with(&bottom, frame, &lines, &[], legend, &Extras::default())
    })?;
    Ok(true)
}

/// The stacked bars of [`failures_figure`]: one per method, its drops (% of its episodes) by
/// the kind of stage they happened in.
fn drop_bars(area: &Area<'_>, methods: &[String], drops: &[[f64; 4]]) -> DrawResult {
    const KINDS: [(&str, RGBColor); 4] = [
        ("in a turn", RGBColor(0, 114, 178)),
        ("in an index regrasp", RGBColor(230, 159, 0)),
        ("in a thumb-middle regrasp", RGBColor(213, 94, 0)),
        ("in another stage (a recovery)", RGBColor(150, 150, 150)),
    ];
    let top = drops
        .iter()
        .map(|d| d.iter().sum::<f64>())
        .fold(1.0_f64, f64::max)
        * 1.25;
    let n = methods.len() as f64;
    let mut chart = drawn(
        ChartBuilder::on(area)
            .caption(
                "Drops by method and stage (% of each method's episodes)",
                (FAMILY, 20),
            )
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(70)
            .build_cartesian_2d(-0.5..n - 0.5, 0.0..top),
    )?;
    let name = |x: &f64| {
        let i = x.round();
        let on_bar = (x - i).abs() < 1e-6 && i >= 0.0;
        on_bar
            .then(|| methods.get(i as usize).cloned())
            .flatten()
            .unwrap_or_default()
    };
    drawn(
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(methods.len() * 2 + 1)
            .x_label_formatter(&name)
            .y_desc("dropped (%)")
            .label_style((FAMILY, 14))
            .axis_desc_style((FAMILY, 15))
            .light_line_style(RGBColor(242, 242, 242))
            .bold_line_style(RGBColor(218, 218, 218))
            .draw(),
    )?;
    for (k, (label, colour)) in KINDS.iter().enumerate() {
        let bars = drops.iter().enumerate().map(|(i, d)| {
            let below: f64 = d[..k].iter().sum();
            let x = i as f64;
            Rectangle::new([(x - 0.3, below), (x + 0.3, below + d[k])], colour.filled())
        });
        drawn(chart.draw_series(bars))?
            .label(*label)
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], colour.filled()));
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)
}

/// The steps of `e` whose mode lifts a fingertip (the regrasps, shaded in the figures).
fn regrasp_steps(e: &EpisodeRecord) -> Vec<f64> {
    let lifts = e.steps.iter().filter(|s| s.mode.lifts_any());
    lifts.map(|s| s.step as f64).collect()
}

/// Writes every figure that the methods present allow into `dir`; returns the files written.
pub fn write_figures(
    trials: &[TrialRecord],
    methods: &[String],
    dir: &Path,
) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    let pose_method = methods
        .iter()
        .find(|m| !reads_ground_truth(m))
        .cloned()
        .unwrap_or_default();
    let p = dir.join("fig7_8_pose.png");
    if pose_figure(trials, &pose_method, &p)? {
        out.push(p);
    }
    let reference = methods.first().map(String::as_str).unwrap_or_default();
    for m in methods.iter().skip(1) {
        let Ok(Some(paper)) = screwdriver::methods::built_in_named(m).map(|b| b.paper()) else {
            continue;
        };
        let p = dir.join(paper.figure);
        if paired_figure(trials, (m, reference), &p)? {
            out.push(p);
        }
    }
    let p = dir.join("contacts.png");
    if contacts_figure(trials, methods, &p)? {
        out.push(p);
    }
    let p = dir.join("quarter_turn_stages.png");
    if stages_figure(trials, methods, &p)? {
        out.push(p);
    }
    let p = dir.join("failures.png");
    if failures_figure(trials, methods, &p)? {
        out.push(p);
    }
    Ok(out)
}
