//! The routes of the closed-loop benchmark: a scenario's world, driven from its start to its
//! goal, optionally cut to a length.

use serde::Serialize;
use vltgs_sim::ScenarioKind;

use crate::EvalError;

/// The scenarios of the paper's evaluation, each driven along its whole route.
pub const ROUTE_SCENARIOS: [ScenarioKind; 4] =
    [ScenarioKind::FlowerBed, ScenarioKind::Curb, ScenarioKind::Crosswalk, ScenarioKind::Corner];

/// One route: a procedural world, driven from its start to its goal.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RouteSpec {
    /// The route's group name in the table (`corner-100m`, `flower_bed`, ...).
    pub name: String,
    /// The scenario layout.
    #[serde(serialize_with = "scenario_name")]
    pub scenario: ScenarioKind,
    /// The world's seed.
    pub seed: u64,
    /// The goal is moved along the reference route to this length when the route is longer
    /// (`None`: the scenario's whole route).
    pub length_m: Option<f64>,
}

fn scenario_name<S: serde::Serializer>(kind: &ScenarioKind, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(kind.name())
}

impl RouteSpec {
    /// The route `name` on the world of `seed`: a scenario name (its whole route, any spelling
    /// [`ScenarioKind`]'s `FromStr` takes) or `<scenario>-<metres>m` (cut to that length, as
    /// `corner-100m`).
    ///
    /// # Errors
    /// [`EvalError::Sim`] for an unknown scenario, [`EvalError::Argument`] for a length that
    /// is not a positive number of metres.
    pub fn parse(name: &str, seed: u64) -> Result<Self, EvalError> {
        let name = name.trim();
        let (scenario, length_m) = match name.rsplit_once('-') {
            Some((kind, len)) if len.ends_with('m') && len[..len.len() - 1].parse::<f64>().is_ok() => {
                let l: f64 = len[..len.len() - 1].parse().unwrap_or(f64::NAN);
                if !(l.is_finite() && l > 0.0) {
                    return Err(EvalError::Argument {
                        what: "route length",
                        value: name.into(),
                        expected: "<scenario>-<metres>m with a positive length, e.g. corner-100m",
                    });
                }
                (kind.parse::<ScenarioKind>()?, Some(l))
            }
            _ => (name.parse::<ScenarioKind>()?, None),
        };
        Ok(RouteSpec { name: name.to_ascii_lowercase(), scenario, seed, length_m })
    }
}

/// The default routes, for each seed: the paper's route (`paper_route`: about 100 m round a
/// building past a flower bed, a curb, the building's corner and a zebra crossing, the
/// paper's Fig. 1), the campus world's longest route (cut at 100 m; its worlds' routes are
/// 40-70 m, so most are driven whole), then one route per benchmark scenario (its whole route,
/// 20-32 m).
pub fn default_routes(seeds: &[u64]) -> Vec<RouteSpec> {
    let mut routes = Vec::new();
    for &seed in seeds {
        routes.push(RouteSpec { name: "paper_route".into(), scenario: ScenarioKind::PaperRoute, seed, length_m: None });
    }
    for &seed in seeds {
        routes.push(RouteSpec {
            name: "campus-100m".into(),
            scenario: ScenarioKind::Campus,
            seed,
            length_m: Some(100.0),
        });
    }
    for kind in ROUTE_SCENARIOS {
        for &seed in seeds {
            routes.push(RouteSpec { name: kind.name().into(), scenario: kind, seed, length_m: None });
        }
    }
    routes
}
