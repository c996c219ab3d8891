//! From a campaign document to its cases: validation, the grid, the seeded draws.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::Distribution as _;
use serde_json::{Map, Value};

use super::spec::{CampaignSpec, Distribution, Paths, Success};
use super::{costliest_case, MAX_CASES, MAX_TOTAL_STEPS};
use crate::error::ValidationError;
use crate::scenario::Scenario;

/// A checked campaign: the complete base document and how case `i` derives from it.
#[derive(Debug, Clone)]
pub struct CampaignPlan {
    base: Map<String, Value>,
    variations: Vec<(Paths, Distribution)>,
    samples: usize,
    seed: u64,
    grid: usize,
    /// The criterion a completed case must meet to count as a success.
    pub success: Success,
    /// The base scenario, checked (what case `i` varies).
    scenario: Scenario,
    /// The steps of the costliest case and the variations that set them ([`costliest_case`]).
    costliest: (u64, Vec<usize>),
}

/// One case: its index, the values it gives the varied parameters (named by their
/// first path), and its scenario (or why the variation made the scenario invalid).
#[derive(Debug, Clone)]
pub struct Case {
    /// The case's position in the campaign (from 0).
    pub index: usize,
    /// The value of each varied parameter, named by its first path.
    pub parameters: Vec<(String, Value)>,
    /// The case's scenario, or why the variation made it invalid.
    pub scenario: Result<Scenario, ValidationError>,
}

/// How large a campaign may be: cases, and integration steps summed over the cases.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanLimits {
    /// Most cases.
    pub cases: usize,
    /// Most integration steps, summed over the cases.
    pub total_steps: f64,
}

impl Default for PlanLimits {
    /// What one machine runs in reasonable time: [`MAX_CASES`] cases, [`MAX_TOTAL_STEPS`] steps.
    fn default() -> Self {
        Self { cases: MAX_CASES, total_steps: MAX_TOTAL_STEPS }
    }
}

fn prefixed(prefix: &str, e: ValidationError) -> ValidationError {
    ValidationError::new(&format!("{prefix}{}", e.field), e.message)
}

impl CampaignPlan {
    /// The plan of `spec` within the limits of one machine ([`PlanLimits::default`]).
    pub fn new(spec: &CampaignSpec) -> Result<Self, ValidationError> {
        Self::within(spec, PlanLimits::default())
    }

    /// The plan of `spec`, or the first field that makes it invalid or exceeds `limits`.
    pub fn within(spec: &CampaignSpec, limits: PlanLimits) -> Result<Self, ValidationError> {
        let base = Scenario::complete(spec.scenario.clone()).map_err(|e| prefixed("/scenario", e))?;
        let scenario = Scenario::from_complete(base.clone()).map_err(|e| prefixed("/scenario", e))?;
        spec.success.validate()?;
        let document = Value::Object(base.clone());
        let mut variations = Vec::with_capacity(spec.variations.len());
        for (i, v) in spec.variations.iter().enumerate() {
            let field = format!("/variations/{i}");
            if v.path.as_slice().is_empty() {
                return Err(ValidationError::new(&format!("{field}/path"), "needs at least one JSON Pointer"));
            }
            if let Some(bad) = v.path.as_slice().iter().find(|p| !p.starts_with('/') || document.pointer(p).is_none()) {
                return Err(ValidationError::new(
                    &format!("{field}/path"),
                    format!("`{bad}` does not point into the scenario"),
                ));
            }
            variations.push((v.path.clone(), v.distribution(&field)?));
        }
        let random = variations.iter().any(|(_, d)| !matches!(d, Distribution::Grid(_)));
        let samples = match (random, spec.samples) {
            (true, Some(n)) if n >= 1 => n,
            (true, _) => {
                return Err(ValidationError::new("/samples", "a uniform or normal variation needs samples >= 1"))
            }
            (false, None | Some(1)) => 1,
            (false, Some(_)) => {
                return Err(ValidationError::new("/samples", "samples applies to uniform or normal variations only"))
            }
        };
        let grid = variations.iter().try_fold(1usize, |n, (_, d)| match d {
            Distribution::Grid(values) => n.checked_mul(values.len()),
            _ => Some(n),
        });
        let max = limits.cases;
        let total = grid
            .and_then(|g| g.checked_mul(samples))
            .filter(|t| *t <= max)
            .ok_or_else(|| ValidationError::new("/variations", format!("the campaign has more than {max} cases")))?;
        let costliest = costliest_case(spec)?;
        let (per_case, varied) = (costliest.0, &costliest.1);
        let steps = total as f64 * per_case as f64;
        if steps > limits.total_steps {
            let field = match (varied.first(), spec.samples) {
                (_, Some(_)) => "/samples".to_owned(),
                (Some(i), None) => format!("/variations/{i}"),
                (None, None) => "/variations".to_owned(),
            };
            return Err(ValidationError::new(
                &field,
                format!(
                    "{total} cases of up to {per_case} steps exceed the budget of {:e} steps per campaign",
                    limits.total_steps
                ),
            ));
        }
        Ok(Self {
            base,
            variations,
            samples,
            seed: spec.seed,
            grid: grid.unwrap_or(1),
            success: spec.success,
            scenario,
            costliest,
        })
    }

    /// Number of cases.
    pub fn len(&self) -> usize {
        self.grid * self.samples
    }

    /// Whether the campaign has no case.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The integration steps of the costliest case, and the variations that set them
    /// ([`costliest_case`], computed once when the plan is made).
    pub fn costliest_case(&self) -> (u64, &[usize]) {
        (self.costliest.0, &self.costliest.1)
    }

    /// The base scenario, before any variation.
    pub fn base_scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// Case `index`: grid variations by mixed radix (the last one fastest), random
    /// ones drawn from the ChaCha8 stream `index` of the campaign's seed.
    pub fn case(&self, index: usize) -> Case {
        assert!(index < self.len(), "case {index} of {}", self.len());
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        rng.set_stream(index as u64);
        let mut grid_rest = index / self.samples;
        let mut grid_values: Vec<Value> = Vec::new();
        // Mixed radix digits come out last variation first.
        for (_, distribution) in self.variations.iter().rev() {
            if let Distribution::Grid(values) = distribution {
                grid_values.push(values[grid_rest % values.len()].clone());
                grid_rest /= values.len();
            }
        }
        let values: Vec<Value> = self
            .variations
            .iter()
            .map(|(_, distribution)| match distribution {
                Distribution::Grid(_) => grid_values.pop().expect("one value per grid variation"),
                Distribution::Uniform(lo, hi) => Value::from(if lo == hi { *lo } else { rng.random_range(*lo..*hi) }),
                Distribution::Normal(n) => {
                    Value::from(rand_distr::Normal::new(n.mean, n.sd).expect("checked sd").sample(&mut rng))
                }
            })
            .collect();
        let mut document = Value::Object(self.base.clone());
        for ((paths, _), value) in self.variations.iter().zip(&values) {
            for path in paths.as_slice() {
                *document.pointer_mut(path).expect("checked path") = value.clone();
            }
        }
        let parameters =
            self.variations.iter().zip(values).map(|((paths, _), v)| (paths.name().to_owned(), v)).collect();
        let Value::Object(document) = document else { unreachable!("the base is an object") };
        Case { index, parameters, scenario: Scenario::from_complete(document) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(json: &str) -> Result<CampaignPlan, ValidationError> {
        CampaignPlan::new(&serde_json::from_str(json).unwrap())
    }

    #[test]
    fn grid_is_a_cartesian_product() {
        let p = plan(r#"{"variations": [{"path": "/gains/zeta", "values": [30, 50]}, {"path": "/controller", "values": ["ftc", "baseline", "ftc"]}]}"#).unwrap();
        assert_eq!(p.len(), 6);
        let cases: Vec<_> = (0..6).map(|i| p.case(i)).collect();
        assert_eq!(cases[0].parameters[0].1, 30);
        assert_eq!(cases[2].parameters[1].1, "ftc");
        assert_eq!(cases[3].parameters[0].1, 50);
        assert_eq!(cases[4].scenario.as_ref().unwrap().controller, crate::ControllerKind::Baseline);
        assert_eq!(cases[4].scenario.as_ref().unwrap().gains.zeta, 50.0);
    }

    #[test]
    fn draws_are_reproducible_per_case_and_seed() {
        let doc = r#"{"variations": [{"path": ["/faults/n/points/1/0", "/faults/n/points/2/0"], "uniform": [10, 30]}, {"path": "/gains/zeta", "normal": {"mean": 50, "sd": 5}}], "samples": 20, "seed": 7}"#;
        let (a, b) = (plan(doc).unwrap(), plan(doc).unwrap());
        assert_eq!(a.len(), 20);
        let draws = |p: &CampaignPlan| (0..20).map(|i| p.case(i).parameters).collect::<Vec<_>>();
        assert_eq!(draws(&a), draws(&b));
        assert_eq!(a.case(13).parameters, b.case(13).parameters, "a case depends on its index only");
        let other = plan(&doc.replace("\"seed\": 7", "\"seed\": 8")).unwrap();
        assert_ne!(draws(&a), draws(&other));
        for i in 0..20 {
            let onset = a.case(i).parameters[0].1.as_f64().unwrap();
            assert!((10.0..30.0).contains(&onset));
            let faults = a.case(i).scenario.unwrap().faults;
            assert_eq!(faults.n.at(onset - 1e-9), 1.0);
            assert_eq!(faults.n.at(onset + 1e-9), 0.6, "the jump moved to the drawn onset");
        }
        let distinct: std::collections::HashSet<String> = draws(&a).iter().map(|p| p[0].1.to_string()).collect();
        assert_eq!(distinct.len(), 20);
    }

    #[test]
    fn the_total_steps_count_the_costliest_case_not_the_base() {
        let limits = PlanLimits { cases: 100, total_steps: 1e6 };
        let within = |json: &str| CampaignPlan::within(&serde_json::from_str(json).unwrap(), limits);
        let base = r#"{"scenario": {"duration": 10}, "variations": [{"path": "/gains/zeta", "values": [30, 50]}]}"#;
        assert!(within(base).is_ok(), "2 cases of 10,000 steps");
        let finer = r#"{"scenario": {"duration": 10}, "variations": [{"path": ["/step", "/comm_step"], "values": [0.001, 1e-5]}]}"#;
        let err = within(finer).unwrap_err();
        assert_eq!(err.field, "/variations/0", "a variation to 1e-5 s makes a case of 1e6 steps");
        assert!(err.message.contains("2 cases of up to 1000000 steps"), "{}", err.message);
        let drawn = r#"{"scenario": {"duration": 10, "output_interval": 1}, "variations": [{"path": "/duration", "uniform": [5, 600]}], "samples": 2}"#;
        assert_eq!(within(drawn).unwrap_err().field, "/samples", "the upper bound of a draw counts");
    }

    #[test]
    fn bad_campaigns_name_the_field() {
        let err = |json: &str| plan(json).unwrap_err().field;
        assert_eq!(err(r#"{"variations": [{"path": "", "values": [1]}]}"#), "/variations/0/path");
        assert_eq!(err(r#"{"variations": [{"path": [], "values": [1]}]}"#), "/variations/0/path");
        assert_eq!(
            err(r#"{"variations": [{"path": ["/gains/zeta", "/gains/x"], "values": [1]}]}"#),
            "/variations/0/path"
        );
        assert_eq!(err(r#"{"variations": [{"path": "/gains/nope", "values": [1]}]}"#), "/variations/0/path");
        assert_eq!(err(r#"{"variations": [{"path": "/gains/zeta", "values": []}]}"#), "/variations/0/values");
        assert_eq!(
            err(r#"{"variations": [{"path": "/gains/zeta", "uniform": [3, 1]}], "samples": 2}"#),
            "/variations/0/uniform"
        );
        assert_eq!(
            err(r#"{"variations": [{"path": "/gains/zeta", "values": [1], "uniform": [0, 1]}]}"#),
            "/variations/0"
        );
        assert_eq!(err(r#"{"variations": [{"path": "/gains/zeta", "uniform": [1, 3]}]}"#), "/samples");
        assert_eq!(err(r#"{"scenario": {"step": -1}}"#), "/scenario/step");
        assert_eq!(
            err(r#"{"variations": [{"path": "/gains/zeta", "uniform": [1, 3]}], "samples": 20000}"#),
            "/variations"
        );
        assert_eq!(
            err(
                r#"{"variations": [{"path": "/gains/zeta", "uniform": [1, 3]}], "samples": 5000, "scenario": {"step": 0.0001}}"#
            ),
            "/samples"
        );
        assert_eq!(err(r#"{"success": {"max_rms_error": {"chi": -1}}}"#), "/success/max_rms_error/chi");
    }

    #[test]
    fn an_invalid_draw_is_an_invalid_case() {
        let p = plan(r#"{"variations": [{"path": "/gains/zeta", "values": [50, -1]}]}"#).unwrap();
        assert!(p.case(0).scenario.is_ok());
        assert_eq!(p.case(1).scenario.unwrap_err().field, "/gains/zeta");
    }
}
