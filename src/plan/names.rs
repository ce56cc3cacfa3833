//! How a plan's fields are written in JSON: formats, filters and wraps by their command-line
//! names; errors and colors with JSON's lack of NaN and infinity spelled out (null).

use serde::{Deserialize, Deserializer, Serializer};

macro_rules! by_name {
    ($m:ident, $T:ty) => {
        pub(super) mod $m {
            use super::*;
            pub fn serialize<S: Serializer>(v: &$T, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_str(v.name())
            }
            pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<$T, D::Error> {
                let name = String::deserialize(d)?;
                name.parse().map_err(serde::de::Error::custom)
            }
        }
    };
}

by_name!(format, crate::Format);
by_name!(filter, crate::Filter);

/// An optional filter by name (null: none).
pub(super) mod opt_filter {
    use super::*;
    use crate::Filter;
    pub fn serialize<S: Serializer>(v: &Option<Filter>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(f) => s.serialize_str(f.name()),
            None => s.serialize_none(),
        }
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Filter>, D::Error> {
        Option::<String>::deserialize(d)?
            .map(|n| n.parse().map_err(serde::de::Error::custom))
            .transpose()
    }
}

/// Wrap modes by name, a list.
pub(super) mod wraps {
    use super::*;
    use crate::Wrap;
    use serde::Serialize;
    pub fn serialize<S: Serializer>(v: &[Wrap], s: S) -> Result<S::Ok, S::Error> {
        v.iter().map(|w| w.name()).collect::<Vec<_>>().serialize(s)
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Wrap>, D::Error> {
        let names = Vec::<String>::deserialize(d)?;
        names
            .iter()
            .map(|n| n.parse().map_err(serde::de::Error::custom))
            .collect()
    }
}

/// An error that may be infinite (a NaN where the truth is a number): null in JSON.
pub(super) mod inf_as_null {
    use super::*;
    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_finite() {
            s.serialize_f64(*v)
        } else {
            s.serialize_none()
        }
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
    }
}

/// An optional bound: null for none.
pub(super) mod finite_or_null {
    use super::*;
    pub fn serialize<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(v) if v.is_finite() => s.serialize_f64(*v),
            _ => s.serialize_none(),
        }
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
        Option::<f64>::deserialize(d)
    }
}

/// A color whose channels may be NaN (a NaN border): null channels.
pub(super) mod vec4_nan_null {
    use super::*;
    use glam::Vec4;
    use serde::Serialize;
    pub fn serialize<S: Serializer>(v: &Vec4, s: S) -> Result<S::Ok, S::Error> {
        let c: Vec<Option<f32>> = v
            .to_array()
            .iter()
            .map(|c| (!c.is_nan()).then_some(*c))
            .collect();
        c.serialize(s)
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec4, D::Error> {
        let c = <[Option<f32>; 4]>::deserialize(d)?;
        Ok(Vec4::from_array(c.map(|c| c.unwrap_or(f32::NAN))))
    }
}
