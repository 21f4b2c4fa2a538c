//! The loss-curve figure `vltgs train` writes beside the weights.

use std::path::Path;

use anyhow::Context;
use image::{Rgb, RgbImage};
use vltgs_core::Point2;
use vltgs_core::draw::{Anchor, LegendStyle, Stroke, disc, legend, polyline, text};
use vltgs_cvae::train::LossReport;

const PANEL: (u32, u32) = (420, 260);
const MARGIN: f64 = 48.0;

struct Series {
    name: &'static str,
    colour: [u8; 3],
    values: Vec<f64>,
}

/// Four panels over the epochs: the weighted total (log10), coverage and end distances (m), the
/// traversability penalty (log10) and the two KL terms.
pub fn loss_curves(history: &[(usize, LossReport)], out: &Path) -> anyhow::Result<()> {
    let col = |f: fn(&LossReport) -> f64| history.iter().map(|(_, r)| f(r)).collect::<Vec<f64>>();
    let log = |v: Vec<f64>| v.into_iter().map(|x| x.max(1e-12).log10()).collect::<Vec<f64>>();
    let panels = [
        (
            "weighted total loss (log10)",
            vec![Series { name: "total", colour: [20, 20, 20], values: log(col(|r| r.total)) }],
        ),
        (
            "coverage (m)",
            vec![
                Series {
                    name: "avg Hausdorff, mean",
                    colour: [31, 119, 180],
                    values: col(|r| r.waypoints.coverage_mean),
                },
                Series { name: "max", colour: [174, 199, 232], values: col(|r| r.waypoints.coverage_max) },
                Series { name: "end point, mean", colour: [255, 127, 14], values: col(|r| r.waypoints.end_mean) },
            ],
        ),
        (
            "traversability penalty (log10)",
            vec![
                Series { name: "mean", colour: [44, 160, 44], values: log(col(|r| r.waypoints.traversability_mean)) },
                Series { name: "max", colour: [152, 223, 138], values: log(col(|r| r.waypoints.traversability_max)) },
            ],
        ),
        (
            "KL and diversity",
            vec![
                Series { name: "VAE KL", colour: [214, 39, 40], values: col(|r| r.vae_kl) },
                Series { name: "DLow KL", colour: [148, 103, 189], values: col(|r| r.dlow_kl) },
                Series { name: "diversity", colour: [140, 86, 75], values: col(|r| r.waypoints.diversity) },
            ],
        ),
    ];
    let mut img = RgbImage::from_pixel(PANEL.0 * 2, PANEL.1 * 2, Rgb([255, 255, 255]));
    let epochs: Vec<f64> = history.iter().map(|(e, _)| *e as f64).collect();
    for (i, (title, series)) in panels.iter().enumerate() {
        let (ox, oy) = ((i as u32 % 2) * PANEL.0, (i as u32 / 2) * PANEL.1);
        draw_panel(&mut img, (f64::from(ox), f64::from(oy)), title, &epochs, series);
    }
    img.save(out).with_context(|| format!("writing {}", out.display()))
}

fn draw_panel(img: &mut RgbImage, (ox, oy): (f64, f64), title: &str, x: &[f64], series: &[Series]) {
    let black = Rgb([0, 0, 0]);
    let at = |x: f64, y: f64| Point2::new(x, y);
    let (w, h) = (f64::from(PANEL.0), f64::from(PANEL.1));
    let (x0, x1, y0, y1) = (ox + MARGIN, ox + w - 12.0, oy + h - 30.0, oy + 28.0);
    text(img, title, 15.0, at(ox + MARGIN, oy + 6.0), Anchor::TopLeft, black);
    polyline(img, &[at(x0, y1), at(x0, y0), at(x1, y0)], &Stroke::solid(black, 1.0));
    let all: Vec<f64> = series.iter().flat_map(|s| s.values.iter().copied()).filter(|v| v.is_finite()).collect();
    if x.is_empty() || all.is_empty() {
        return;
    }
    let (lo, hi) = all.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
    let (lo, hi) = if hi - lo < 1e-9 { (lo - 0.5, hi + 0.5) } else { (lo, hi) };
    let (xmin, xmax) = (x[0], x[x.len() - 1].max(x[0] + 1.0));
    let px = |e: f64| x0 + (e - xmin) / (xmax - xmin) * (x1 - x0);
    let py = |v: f64| y0 - (v - lo) / (hi - lo) * (y0 - y1);
    let small = 12.0;
    text(img, &format!("{hi:.3}"), small, at(ox + 2.0, y1 - 6.0), Anchor::TopLeft, black);
    text(img, &format!("{lo:.3}"), small, at(ox + 2.0, y0 - 8.0), Anchor::TopLeft, black);
    text(img, &format!("epoch {xmin:.0}"), small, at(x0, y0 + 6.0), Anchor::TopLeft, black);
    text(img, &format!("{xmax:.0}"), small, at(x1 - 40.0, y0 + 6.0), Anchor::TopLeft, black);
    for s in series {
        let c = Rgb(s.colour);
        // A non-finite value breaks the curve: each finite run is one polyline.
        let points = x.iter().zip(&s.values).map(|(&e, &v)| v.is_finite().then(|| at(px(e), py(v))));
        let mut run: Vec<Point2> = Vec::new();
        for p in points.chain(std::iter::once(None)) {
            match p {
                Some(p) => run.push(p),
                None if run.len() == 1 => disc(img, run.remove(0), 2.5, c),
                None => polyline(img, &std::mem::take(&mut run), &Stroke::solid(c, 2.0)),
            }
        }
    }
    let entries: Vec<(&str, Rgb<u8>)> = series.iter().map(|s| (s.name, Rgb(s.colour))).collect();
    let style = LegendStyle { background: None, border: None, ..LegendStyle::default() };
    legend(img, &entries, ((x1 - 150.0) as i64, (y1 + 2.0) as i64), &style);
}
