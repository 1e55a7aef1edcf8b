//! Serde for the `#[repr(C)]` wire messages the control node keeps in its state: their exact bytes,
//! so a snapshot restores every bit (NaN payloads and signed zeros included) of a held message.

use std::fmt;
use std::marker::PhantomData;

use bytemuck::Pod;
use serde::de::{self, Visitor};
use serde::{Deserializer, Serialize, Serializer};

/// `#[serde(with = "pod_serde")]` on a field of a `Pod` type: writes its bytes.
pub fn serialize<T: Pod, S: Serializer>(value: &T, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_bytes(bytemuck::bytes_of(value))
}

/// Reads what [`serialize`] wrote; the byte count must be the type's size.
pub fn deserialize<'de, T: Pod, D: Deserializer<'de>>(d: D) -> Result<T, D::Error> {
    d.deserialize_bytes(PodVisitor(PhantomData))
}

struct PodVisitor<T>(PhantomData<T>);

impl<T: Pod> Visitor<'_> for PodVisitor<T> {
    type Value = T;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "{} bytes", std::mem::size_of::<T>())
    }

    fn visit_bytes<E: de::Error>(self, bytes: &[u8]) -> Result<T, E> {
        if bytes.len() == std::mem::size_of::<T>() {
            Ok(bytemuck::pod_read_unaligned(bytes))
        } else {
            Err(E::invalid_length(bytes.len(), &self))
        }
    }
}

/// A borrowed `Pod` value that serialises as its bytes (for snapshots taken without copying).
pub struct PodRef<'a, T: Pod>(pub &'a T);

impl<T: Pod> Serialize for PodRef<'_, T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        serialize(self.0, s)
    }
}

/// An owned `Pod` value read from its bytes.
pub struct PodOwned<T: Pod>(pub T);

impl<'de, T: Pod> serde::Deserialize<'de> for PodOwned<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        deserialize(d).map(PodOwned)
    }
}
