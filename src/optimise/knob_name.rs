//! A knob recorded by its name (`mesh.half_backlash_mm`) in serialised
//! specs (`#[serde(with = "crate::optimise::knob_name")]`).

use crate::study::Knob;
use serde::{Deserialize, Deserializer, Serializer};

pub fn serialize<S: Serializer>(k: &Knob, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(k.name())
}

pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Knob, D::Error> {
    let name = String::deserialize(d)?;
    Knob::by_name(&name)
        .ok_or_else(|| serde::de::Error::custom(format!("unknown study key `{name}`")))
}
