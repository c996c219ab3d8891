//! The document's objects keyed by a plant's channels, for every built-in plant.
//!
//! utoipa derives the channel containers (`PerState_*`, `PerActuator_*`) and the noise
//! from their Rust fields, which carry the UAV's names (`V`, `gamma`, `chi`; `T`, `n`,
//! `mu`); the trajectories' schema is the core's, per plant already. On the wire the names are those of the scenario's
//! plant (`docs/plants.md`): the quadrotor's sections read `{"v_x": .., "v_y": .., "v_z":
//! ..}`. Each such object becomes `anyOf` one copy per built-in plant (`ftc plants`),
//! its properties renamed position by position and described by the plant's own channel.
//! utoipa writes a generic container's values inline (`PerState_Signal` holds three copies
//! of `Signal`); each copy of a component becomes a reference to it first.

use utoipa::openapi::schema::{AdditionalProperties, AnyOfBuilder, ArrayItems, Object, Schema};
use utoipa::openapi::{Ref, RefOr};

use ftc::channels::{ChannelInfo, PlantChannels, UAV};
use ftc::plants::BuiltIn;

/// One group of names a plant gives (its states or its actuators): for
/// each of the UAV's names, the plant's name and the description of its property.
type Renaming = Vec<(String, String, String)>;

/// A group's names for every built-in plant, the UAV first.
struct Group {
    plants: Vec<(&'static str, Renaming)>,
}

impl Group {
    fn new(names: impl Fn(&PlantChannels) -> Vec<(String, String)>) -> Self {
        let uav = names(&UAV);
        let plants = BuiltIn::ALL
            .iter()
            .map(|channels| {
                let renaming = uav
                    .iter()
                    .zip(names(channels))
                    .map(|((from, _), (to, description))| (from.clone(), to, description))
                    .collect();
                (channels.plant, renaming)
            })
            .collect();
        Self { plants }
    }

    /// Whether `object` has every one of the UAV's names of the group as a property and
    /// is not one plant's already (titled by its name, as the core's trajectories are).
    fn keys(&self, object: &Object) -> bool {
        object.title.is_none() && self.plants[0].1.iter().all(|(uav, _, _)| object.properties.contains_key(uav))
    }
}

/// A channel's name and its description (not its unit: a container holds values of any
/// unit, such as an LOE factor per actuator).
fn channel(c: &ChannelInfo) -> (String, String) {
    (c.name.to_owned(), c.description.to_owned())
}

/// The groups: the states and the actuators.
fn groups() -> [Group; 2] {
    [Group::new(|c| c.states.iter().map(channel).collect()), Group::new(|c| c.actuators.iter().map(channel).collect())]
}

/// `schema` described by `text`, or unless it says what it is already when `keep`.
fn describe(schema: &mut RefOr<Schema>, text: &str, keep: bool) {
    let description = match schema {
        RefOr::Ref(reference) => {
            if !keep || reference.description.is_empty() {
                reference.description = text.to_owned();
            }
            return;
        }
        RefOr::T(Schema::Object(object)) => &mut object.description,
        RefOr::T(Schema::Array(array)) => &mut array.description,
        RefOr::T(Schema::OneOf(one_of)) => &mut one_of.description,
        RefOr::T(Schema::AnyOf(any_of)) => &mut any_of.description,
        RefOr::T(Schema::AllOf(all_of)) => &mut all_of.description,
        _ => return,
    };
    if !keep || description.is_none() {
        *description = Some(text.to_owned());
    }
}

/// `object` with the properties of `renaming` renamed (in place) and described, the others
/// kept: the UAV's own descriptions stay, another plant's channels are described as its.
fn renamed(object: &Object, plant: &str, renaming: &Renaming) -> Object {
    let rename = |key: &str| renaming.iter().find(|(uav, _, _)| uav == key);
    let mut copy = object.clone();
    copy.description = None;
    copy.title = Some(plant.to_owned());
    copy.properties = object
        .properties
        .iter()
        .map(|(key, schema)| match rename(key) {
            Some((_, name, description)) => {
                let mut schema = schema.clone();
                describe(&mut schema, description, plant == UAV.plant);
                (name.clone(), schema)
            }
            None => (key.clone(), schema.clone()),
        })
        .collect();
    for key in &mut copy.required {
        if let Some((_, name, _)) = rename(key) {
            key.clone_from(name);
        }
    }
    copy
}

/// The schemas directly below `schema`: its properties, the values of its map, its items,
/// its alternatives.
fn children(schema: &mut RefOr<Schema>) -> Vec<&mut RefOr<Schema>> {
    let RefOr::T(schema) = schema else { return vec![] };
    match schema {
        Schema::Object(object) => {
            let additional = match object.additional_properties.as_deref_mut() {
                Some(AdditionalProperties::RefOr(additional)) => Some(additional),
                _ => None,
            };
            object.properties.values_mut().chain(additional).collect()
        }
        Schema::Array(array) => match &mut array.items {
            ArrayItems::RefOrSchema(items) => vec![items.as_mut()],
            ArrayItems::False => vec![],
        },
        Schema::OneOf(one_of) => one_of.items.iter_mut().collect(),
        Schema::AnyOf(any_of) => any_of.items.iter_mut().collect(),
        Schema::AllOf(all_of) => all_of.items.iter_mut().collect(),
        _ => vec![],
    }
}

/// Rewrites every object schema in `schema` (depth first) keyed by a group's names into
/// `anyOf` one copy per plant.
fn rewrite(schema: &mut RefOr<Schema>, groups: &[Group; 2]) {
    children(schema).into_iter().for_each(|child| rewrite(child, groups));
    let RefOr::T(Schema::Object(object)) = schema else { return };
    let Some(group) = groups.iter().find(|group| group.keys(object)) else { return };
    let variants = group.plants.iter().map(|(plant, renaming)| renamed(object, plant, renaming));
    let any_of = variants.fold(AnyOfBuilder::new(), |any_of, variant| any_of.item(Schema::Object(variant)));
    *schema = RefOr::T(any_of.description(object.description.clone()).build().into());
}

/// Every schema below `schema` that is a copy of one of `components` replaced by a
/// reference to it.
fn refer(schema: &mut RefOr<Schema>, components: &[(String, RefOr<Schema>)]) {
    if let Some((name, _)) = components.iter().find(|(_, component)| component == schema) {
        *schema = RefOr::Ref(Ref::from_schema_name(name.clone()));
        return;
    }
    children(schema).into_iter().for_each(|child| refer(child, components));
}

/// The components of `api` keyed by the UAV's channels, for every built-in plant.
pub fn for_every_plant(mut api: utoipa::openapi::OpenApi) -> utoipa::openapi::OpenApi {
    let groups = groups();
    if let Some(components) = api.components.as_mut() {
        let named: Vec<(String, RefOr<Schema>)> =
            components.schemas.iter().map(|(name, schema)| (name.clone(), schema.clone())).collect();
        for schema in components.schemas.values_mut() {
            children(schema).into_iter().for_each(|child| refer(child, &named));
            rewrite(schema, &groups);
        }
    }
    api
}
