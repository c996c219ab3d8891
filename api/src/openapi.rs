//! The OpenAPI 3.1 document: metadata, the request-body schema of a scenario document,
//! and the problem responses the operations share.

use std::collections::BTreeMap;

use axum::http::StatusCode;
use serde_json::json;
use utoipa::openapi::content::Content;
use utoipa::openapi::header::HeaderBuilder;
use utoipa::openapi::response::{Response, ResponseBuilder};
use utoipa::openapi::schema::{Object, ObjectBuilder, Schema, Type};
use utoipa::openapi::{Ref, RefOr};
use utoipa::{IntoResponses, OpenApi, PartialSchema, ToSchema};

use ftc::channels::{PerActuator, PerState};
use ftc::faults::{ActuatorFault, SensorFault};
use ftc::signal::Signal;
use ftc::Scenario;

use crate::error::{Problem, PROBLEM_JSON};

pub mod plants;

/// Metadata of the document; the paths come from the router (see [`crate::app()`]).
#[derive(OpenApi)]
#[openapi(
    info(
        title = "ftc-api",
        description = "Runs the closed-loop scenarios of Zhou & Xu (2015), robust fault-tolerant control of a non-affine UAV, and returns trajectories and metrics. Angles are in radians, all quantities SI.",
        license(name = "MIT OR Apache-2.0", identifier = "MIT OR Apache-2.0"),
    ),
    tags(
        (name = "service", description = "Health of the service"),
        (name = "presets", description = "Named scenarios to start from"),
        (name = "simulations", description = "Closed-loop runs"),
        (name = "fmus", description = "The FMUs, FMI 2.0 and FMI 3.0, each with Model Exchange and Co-Simulation"),
        (name = "campaigns", description = "Fault campaigns: many seeded variations of a scenario, run as durable jobs"),
        (name = "benchmarks", description = "The benchmark suite's scorecard of our designs, run as durable jobs"),
        (name = "figures", description = "SVG figures in the paper's layout"),
    ),
    components(schemas(Problem, ActuatorFault, SensorFault)),
    modifiers(&BearerAuth)
)]
pub struct ApiDoc;

/// Name of the security scheme of the mutating campaign operations.
pub const BEARER: &str = "bearer";

/// The security scheme `bearer`: the token of `--api-token` / `FTC_API_TOKEN`, when the service has one.
pub struct BearerAuth;

impl utoipa::Modify for BearerAuth {
    fn modify(&self, api: &mut utoipa::openapi::OpenApi) {
        use utoipa::openapi::security::{HttpAuthScheme, HttpBuilder, SecurityScheme};
        let scheme = HttpBuilder::new()
            .scheme(HttpAuthScheme::Bearer)
            .description(Some(
                "The token of `--api-token` / `FTC_API_TOKEN`. Without one configured the service asks for none; with one, the operations that create, cancel or resume campaigns need it (and every `/v1` read but health with `--api-token-reads`); a missing or wrong token gets 401 problem+json.",
            ))
            .build();
        api.components.get_or_insert_with(Default::default).add_security_scheme(BEARER, SecurityScheme::Http(scheme));
    }
}

/// The document as YAML, the form committed as `openapi.yaml`.
pub fn to_yaml(api: &utoipa::openapi::OpenApi) -> String {
    api.to_yaml().expect("an OpenAPI document serializes to YAML")
}

/// An Arrow IPC stream (`application/vnd.apache.arrow.stream`): binary, read with any
/// Arrow library (pyarrow `ipc.open_stream`, polars `read_ipc_stream`).
pub struct ArrowStream;

impl PartialSchema for ArrowStream {
    fn schema() -> RefOr<Schema> {
        ObjectBuilder::new()
            .schema_type(Type::String)
            .content_media_type(ftc::arrow::MEDIA_TYPE)
            .description(Some("An Arrow IPC stream (binary)"))
            .build()
            .into()
    }
}

impl ToSchema for ArrowStream {}

/// A scenario document as sent by a client: every field optional, missing fields
/// from the preset, sections merged key by key, signals replaced whole (`docs/reference.md`).
pub struct ScenarioDocument;

/// The component name utoipa gives a channel container `P` of `T` where a field uses it: `P_T`.
fn section<P: ToSchema, T: ToSchema>() -> String {
    format!("{}_{}", P::name(), T::name())
}

/// The sections of a scenario that merge key by key and require every key in their
/// complete form (`initial`, `reference` and `disturbance`, `faults`, `actuator_faults`,
/// `sensor_faults`): a document needs their partial forms. `gains`, `plant` and `noise`
/// default every field already.
fn partial_sections() -> [String; 5] {
    [
        section::<PerState<f64>, f64>(),
        section::<PerState<Signal>, Signal>(),
        section::<PerActuator<Signal>, Signal>(),
        section::<PerActuator<ActuatorFault>, ActuatorFault>(),
        section::<PerState<SensorFault>, SensorFault>(),
    ]
}

/// Name of the partial schema of the component `name`.
fn partial_name(name: &str) -> String {
    format!("{name}Document")
}

/// `object` with no required property, and references to sections pointing at their partial forms.
fn partial(mut object: Object) -> Object {
    let partial = partial_sections();
    object.required.clear();
    for property in object.properties.values_mut() {
        if let RefOr::Ref(reference) = property {
            if let Some(name) = partial.iter().find(|name| reference.ref_location.ends_with(&format!("/{name}"))) {
                *reference = Ref::from_schema_name(partial_name(name));
            }
        }
    }
    object
}

impl PartialSchema for ScenarioDocument {
    fn schema() -> RefOr<Schema> {
        let RefOr::T(Schema::Object(scenario)) = Scenario::schema() else { unreachable!("a scenario is an object") };
        let mut object = partial(scenario);
        let preset = ObjectBuilder::new()
            .schema_type(Type::String)
            .enum_values(Some(ftc::preset::names()))
            .default(Some(ftc::preset::DEFAULT.into()))
            .description(Some("The preset the missing fields come from (GET /v1/presets lists them)."));
        object.properties.insert("preset".to_owned(), preset.build().into());
        object.examples = vec![
            json!({}),
            json!({"duration": 5, "output_interval": 0.05}),
            json!({"controller": "baseline", "output_interval": 0.1}),
            json!({"preset": "paper-sampled-bounded", "duration": 10}),
            json!({"duration": 30, "output_interval": 0.1, "faults": {"n": {"points": [[0, 1], [5, 1], [5, 0.5]]}}, "gains": {"m_max": 0.3}}),
        ];
        object.description = Some(
            "A scenario document: every field is optional; missing fields come from `preset`, the sections (plant, initial, reference, faults, disturbance, gains, noise, actuator_faults, sensor_faults) merge key by key, signals replace whole. `{}` is the paper's scenario.".to_owned(),
        );
        object.into()
    }
}

impl ToSchema for ScenarioDocument {
    /// The scenario's components, and beside each section's complete form (the component
    /// utoipa generated for the field, its values inline) the partial form.
    fn schemas(schemas: &mut Vec<(String, RefOr<Schema>)>) {
        schemas.push((Scenario::name().into_owned(), Scenario::schema()));
        Scenario::schemas(schemas);
        for name in partial_sections() {
            let complete = schemas.iter().find_map(|(component, schema)| match schema {
                RefOr::T(Schema::Object(object)) if *component == name => Some(object.clone()),
                _ => None,
            });
            let complete = complete.unwrap_or_else(|| panic!("the scenario has a section {name}"));
            schemas.push((partial_name(&name), partial(complete).into()));
        }
    }
}

/// A problem+json response with the given description.
fn problem(description: &str) -> Response {
    ResponseBuilder::new()
        .description(description)
        .content(PROBLEM_JSON, Content::new(Some(Ref::from_schema_name(Problem::name()))))
        .build()
}

/// The responses as an OpenAPI map, keyed by status code.
/// The `Retry-After` header of a 503 or 429.
fn retry_after() -> RefOr<utoipa::openapi::Header> {
    HeaderBuilder::new()
        .schema(Some(ObjectBuilder::new().schema_type(Type::Integer).build()))
        .description(Some("Seconds to wait before retrying"))
        .build()
        .into()
}

fn responses(list: &[(StatusCode, Response)]) -> BTreeMap<String, RefOr<Response>> {
    list.iter().map(|(status, response)| (status.as_u16().to_string(), response.clone().into())).collect()
}

/// What reading a JSON body can fail with, before its content is checked.
fn body_problems() -> [(StatusCode, Response); 3] {
    [
        (StatusCode::BAD_REQUEST, problem("The body is not JSON; `field` is where the parser stopped")),
        (StatusCode::PAYLOAD_TOO_LARGE, problem("The body exceeds the size limit")),
        (StatusCode::UNSUPPORTED_MEDIA_TYPE, problem("The body is not sent as `application/json`")),
    ]
}

/// The responses of an operation that reads a JSON body and stores it as a durable job
/// (a campaign or a benchmark run) when the body is not JSON: 400, 413, 415.
pub struct BodyProblems;

impl IntoResponses for BodyProblems {
    fn responses() -> BTreeMap<String, RefOr<Response>> {
        responses(&body_problems())
    }
}

/// The response of a list operation whose `offset` or `limit` is out of range.
pub struct PagingProblem;

impl IntoResponses for PagingProblem {
    fn responses() -> BTreeMap<String, RefOr<Response>> {
        responses(&[(StatusCode::UNPROCESSABLE_ENTITY, problem("`offset` or `limit` is malformed or out of range"))])
    }
}

/// What an operation that runs a posted scenario can fail with.
pub struct ScenarioProblems;

impl IntoResponses for ScenarioProblems {
    fn responses() -> BTreeMap<String, RefOr<Response>> {
        let mut overloaded =
            problem("Every worker is busy and the queue is full, or the run did not finish in time; retry later");
        overloaded.headers.insert("Retry-After".to_owned(), retry_after());
        let mut list = body_problems().to_vec();
        list.extend([
            (
                StatusCode::UNPROCESSABLE_ENTITY,
                problem("The scenario is invalid (unknown field, out-of-range or non-finite value) or exceeds the compute budget; `field` names it"),
            ),
            (StatusCode::SERVICE_UNAVAILABLE, overloaded),
        ]);
        responses(&list)
    }
}

/// The response of an operation that names something that may not exist.
pub struct NotFoundProblem;

impl IntoResponses for NotFoundProblem {
    fn responses() -> BTreeMap<String, RefOr<Response>> {
        responses(&[(StatusCode::NOT_FOUND, problem("No such thing; `detail` says what exists or how to build it"))])
    }
}

/// The response of an operation that needs the API token, when one is configured.
pub struct UnauthorizedProblem;

/// The response of an operation on the job store while its database does not answer.
pub struct StoreProblem;

impl IntoResponses for StoreProblem {
    fn responses() -> BTreeMap<String, RefOr<Response>> {
        let mut unavailable = problem(
            "The job store's database does not answer (`store-unavailable`); retry after `Retry-After` seconds, or on another replica",
        );
        unavailable.headers.insert("Retry-After".to_owned(), retry_after());
        responses(&[(StatusCode::SERVICE_UNAVAILABLE, unavailable)])
    }
}

impl IntoResponses for UnauthorizedProblem {
    fn responses() -> BTreeMap<String, RefOr<Response>> {
        let mut unauthorized =
            problem("The service has an API token and the request did not send it as `Authorization: Bearer TOKEN`");
        unauthorized.headers.insert(
            "WWW-Authenticate".to_owned(),
            HeaderBuilder::new().schema(Some(ObjectBuilder::new().schema_type(Type::String).build())).build().into(),
        );
        responses(&[(StatusCode::UNAUTHORIZED, unauthorized)])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ftc::gains::Gains;
    use ftc::noise::Noise;
    use ftc::uav::UavParams;

    #[test]
    fn a_scenario_document_requires_nothing_and_has_every_field() {
        let RefOr::T(Schema::Object(document)) = ScenarioDocument::schema() else { panic!("an object") };
        let RefOr::T(Schema::Object(scenario)) = Scenario::schema() else { panic!("an object") };
        assert!(document.required.is_empty());
        assert_eq!(document.properties.keys().collect::<Vec<_>>(), scenario.properties.keys().collect::<Vec<_>>());
        let mut schemas = Vec::new();
        ScenarioDocument::schemas(&mut schemas);
        let names: Vec<&str> = schemas.iter().map(|(name, _)| name.as_str()).collect();
        for name in [
            "PerState_f64Document",
            "PerState_SignalDocument",
            "PerActuator_SignalDocument",
            "PerActuator_ActuatorFaultDocument",
            "PerState_SensorFaultDocument",
            "Scenario",
            "Signal",
        ] {
            assert!(names.contains(&name), "{name} in {names:?}");
        }
        for (name, schema) in &schemas {
            if let (true, RefOr::T(Schema::Object(object))) = (name.ends_with("Document"), schema) {
                assert!(object.required.is_empty(), "{name} requires {:?}", object.required);
            }
        }
        for (name, schema) in
            [("Gains", Gains::schema()), ("UavParams", UavParams::schema()), ("Noise", Noise::schema())]
        {
            let RefOr::T(Schema::Object(section)) = schema else { panic!("{name} is an object") };
            assert!(section.required.is_empty(), "{name} defaults every field, so it needs no partial form");
        }
    }
}
