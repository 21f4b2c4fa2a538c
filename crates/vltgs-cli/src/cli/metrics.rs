//! `vltgs metrics`: compare a candidate path with a reference path.

use anyhow::{Context, Result, bail};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use vltgs_core::{ClassTable, GridMap, Path2, Point2, Pose2, SemanticClass};

/// Arguments of `vltgs metrics`.
#[derive(Debug, clap::Args)]
#[command(after_help = "CSV: one `x,y` pair per line (metres), an optional header line, `#` comments.\n\
Map PNG: 8-bit grayscale, each pixel's value a vltgs class id (0 unknown, 1 sidewalk, 2 crosswalk,\n\
3 road, 4 grass, 5 flower_bed, 6 curb, 7 building, 8 obstacle); traversable = sidewalk, crosswalk.\n\
The bottom-left pixel's corner sits at --origin, rows go up in +y, columns in +x (as ROS map_server).")]
pub struct MetricsArgs {
    /// The reference path (e.g. the human-driven one), a CSV of x,y in metres.
    #[arg(long)]
    reference: PathBuf,
    /// The candidate path, a CSV of x,y in metres.
    #[arg(long)]
    candidate: PathBuf,
    /// A class-id PNG map for the traversability metrics (of the candidate path).
    #[arg(long, requires = "resolution")]
    map: Option<PathBuf>,
    /// Map resolution, metres per pixel.
    #[arg(long)]
    resolution: Option<f64>,
    /// Position of the map's bottom-left corner, metres, as X,Y.
    #[arg(long, value_parser = parse_origin, default_value = "0,0", allow_hyphen_values = true)]
    origin: (f64, f64),
    /// Print exactly one JSON object instead of a table.
    #[arg(long)]
    json: bool,
    /// Compute only these metrics (comma-separated keys).
    #[arg(long, value_delimiter = ',')]
    only: Option<Vec<String>>,
}

const PATH_KEYS: [&str; 4] = ["discrete_frechet", "frechet", "hausdorff_vertex", "hausdorff_segment"];
const MAP_KEYS: [&str; 2] = ["traversability", "traversability_length"];

fn parse_origin(s: &str) -> Result<(f64, f64), String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    match parts.as_slice() {
        [x, y] => {
            let x: f64 = x.parse().map_err(|_| format!("origin x {x:?} is not a number"))?;
            let y: f64 = y.parse().map_err(|_| format!("origin y {y:?} is not a number"))?;
            if x.is_finite() && y.is_finite() { Ok((x, y)) } else { Err("origin must be finite".into()) }
        }
        _ => Err(format!("origin must be X,Y (got {s:?})")),
    }
}

/// Reads a CSV of `x,y` lines: an optional header line, `#` comments, blank lines ignored.
pub fn read_path_csv(file: &Path) -> Result<Path2> {
    let text = std::fs::read_to_string(file).with_context(|| format!("cannot read {}", file.display()))?;
    parse_path_csv(&text).with_context(|| format!("in {}", file.display()))
}

fn parse_path_csv(text: &str) -> Result<Path2> {
    let mut points = Vec::new();
    let mut seen_data_or_header = false;
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let parsed = match fields.as_slice() {
            [x, y] => x.parse::<f64>().ok().zip(y.parse::<f64>().ok()),
            _ => None,
        };
        match parsed {
            Some((x, y)) if x.is_finite() && y.is_finite() => points.push(Point2::new(x, y)),
            Some(_) => bail!("line {}: coordinates must be finite: {raw:?}", i + 1),
            // The first non-comment line may be a header such as `x,y`.
            None if !seen_data_or_header && fields.len() == 2 && fields.iter().all(|f| f.parse::<f64>().is_err()) => {}
            None => bail!("line {}: expected `x,y` with two numbers, got {raw:?}", i + 1),
        }
        seen_data_or_header = true;
    }
    if points.is_empty() {
        bail!("no waypoints: the file has no `x,y` line");
    }
    Ok(Path2::new(points)?)
}

/// Reads a class-id PNG as a [`GridMap`] with the semantic class table.
pub fn read_map_png(file: &Path, resolution: f64, origin: (f64, f64)) -> Result<GridMap> {
    let img = image::open(file).with_context(|| format!("cannot read map {}", file.display()))?;
    let gray = match img {
        image::DynamicImage::ImageLuma8(g) => g,
        other => bail!("map {} is {:?}; it must be an 8-bit grayscale PNG of class ids", file.display(), other.color()),
    };
    let (w, h) = (gray.width() as usize, gray.height() as usize);
    let mut cells = vec![0u8; w * h];
    for (x, y, px) in gray.enumerate_pixels() {
        let v = px.0[0];
        if SemanticClass::from_id(v).is_none() {
            bail!("map {}: pixel ({x}, {y}) has value {v}, which is no class id (0..=8)", file.display());
        }
        // image rows go down; grid rows go up (+y)
        cells[(h - 1 - y as usize) * w + x as usize] = v;
    }
    GridMap::from_cells(resolution, Pose2::new(origin.0, origin.1, 0.0), w, h, cells, ClassTable::semantic())
        .with_context(|| format!("map {}", file.display()))
}

/// Runs `vltgs metrics`.
pub fn run(args: &MetricsArgs) -> Result<()> {
    let wanted: Vec<&str> = match &args.only {
        Some(keys) => {
            let mut out = Vec::new();
            for k in keys {
                let k = k.trim();
                match PATH_KEYS.iter().chain(MAP_KEYS.iter()).find(|&&known| known == k) {
                    Some(known) => out.push(*known),
                    None => {
                        bail!("--only: unknown metric {k:?}; known: {}, {}", PATH_KEYS.join(", "), MAP_KEYS.join(", "))
                    }
                }
            }
            out
        }
        None => {
            let mut all = PATH_KEYS.to_vec();
            if args.map.is_some() {
                all.extend(MAP_KEYS);
            }
            all
        }
    };
    let reference = read_path_csv(&args.reference)?;
    let candidate = read_path_csv(&args.candidate)?;
    let map = match &args.map {
        Some(file) => {
            let res = args.resolution.context("--map needs --resolution")?;
            if !(res.is_finite() && res > 0.0) {
                bail!("--resolution must be a positive number of metres per pixel (got {res})");
            }
            Some(read_map_png(file, res, args.origin)?)
        }
        None => None,
    };
    let mut values: BTreeMap<&str, f64> = BTreeMap::new();
    for key in &wanted {
        let v = match *key {
            "discrete_frechet" => vltgs_metrics::discrete_frechet(&reference, &candidate)?,
            "frechet" => vltgs_metrics::frechet(&reference, &candidate)?,
            "hausdorff_vertex" => vltgs_metrics::hausdorff_vertex(&reference, &candidate)?,
            "hausdorff_segment" => vltgs_metrics::hausdorff_segment(&reference, &candidate)?,
            "traversability" | "traversability_length" => {
                let map = map.as_ref().with_context(|| format!("{key} needs --map"))?;
                if *key == "traversability" {
                    vltgs_metrics::traversability(&candidate, map)?
                } else {
                    vltgs_metrics::traversability_length(&candidate, map)?
                }
            }
            _ => unreachable!("keys were validated above"),
        };
        values.insert(key, v);
    }
    if args.json {
        let obj: serde_json::Map<String, serde_json::Value> =
            values.iter().map(|(k, v)| (k.to_string(), serde_json::json!(v))).collect();
        println!("{}", serde_json::Value::Object(obj));
    } else {
        println!("reference: {} ({} points, {:.3} m)", args.reference.display(), reference.len(), reference.length());
        println!("candidate: {} ({} points, {:.3} m)", args.candidate.display(), candidate.len(), candidate.length());
        for key in &wanted {
            let unit = if MAP_KEYS.contains(key) { "(fraction)" } else { "m" };
            println!("  {key:<24} {:>12.6} {unit}", values[key]);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_header_comments_and_errors() {
        let p = parse_path_csv("# a path\nx,y\n0,0\n1.5, 2 # inline\n\n3,4\n").unwrap();
        assert_eq!(p.len(), 3);
        let e = parse_path_csv("x,y\n0,0\n1,oops\n").unwrap_err();
        assert!(format!("{e:#}").contains("line 3"), "{e:#}");
        assert!(parse_path_csv("0,0\nx,y\n").is_err(), "a header after data is malformed");
        assert!(parse_path_csv("# nothing\n").is_err());
        assert!(parse_path_csv("0,0,0\n").is_err());
        assert!(parse_path_csv("nan,0\n").is_err());
    }

    #[test]
    fn origin_parsing() {
        assert_eq!(parse_origin("-1.5,2").unwrap(), (-1.5, 2.0));
        assert!(parse_origin("1").is_err());
        assert!(parse_origin("a,b").is_err());
    }
}
