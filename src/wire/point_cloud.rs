//! The particles as Foxglove's `foxglove.PointCloud`, with the base64 its JSON encoding needs.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Foxglove's `foxglove.PointCloud` (JSON encoding: `data` is base64), so a recording opens in Foxglove as is.
/// Recorded on `/particles`: one point per particle standing in the x–z plane of Foxglove's z-up 3D view (the
/// flume's (x, y) is the point (x, 0, y)), with `x`, `y` (= 0), `z` (m), `vx`, `vz` (m/s), `pressure` (Pa, the
/// field to colour by) and `fluid` (1 fluid, 0 boundary), all float32, in frame `flume`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(rename = "foxglove.PointCloud")]
pub struct PointCloud {
    pub timestamp: Timestamp,
    pub frame_id: String,
    pub pose: Pose,
    /// Bytes per point.
    pub point_stride: u32,
    pub fields: Vec<PackedElementField>,
    /// Points, little-endian, base64.
    #[schemars(extend("contentEncoding" = "base64"))]
    pub data: String,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Timestamp {
    pub sec: u32,
    pub nsec: u32,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Pose {
    pub position: Vector3,
    pub orientation: Quaternion,
}

/// A field of each point: name, byte offset, and type (Foxglove's numeric type: 7 = FLOAT32, 8 = FLOAT64).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PackedElementField {
    pub name: String,
    pub offset: u32,
    #[serde(rename = "type")]
    pub type_: u32,
}

impl PointCloud {
    /// The particles now, stamped `stamp_ns` (the recording's log time, which never goes back).
    pub fn of(stamp_ns: u64, ps: &crate::sph::Particles) -> PointCloud {
        const NAMES: [&str; 7] = ["x", "y", "z", "vx", "vz", "pressure", "fluid"];
        let mut bytes = Vec::with_capacity(ps.len() * 4 * NAMES.len());
        for i in 0..ps.len() {
            let fluid = matches!(ps.kind(i), crate::sph::ParticleKind::Fluid);
            for v in [
                ps.x[i],
                0.0,
                ps.y[i],
                ps.vx[i],
                ps.vy[i],
                ps.p[i],
                fluid as u8 as f64,
            ] {
                bytes.extend_from_slice(&(v as f32).to_le_bytes());
            }
        }
        let ns = stamp_ns;
        PointCloud {
            timestamp: Timestamp {
                sec: (ns / 1_000_000_000) as u32,
                nsec: (ns % 1_000_000_000) as u32,
            },
            frame_id: "flume".into(),
            pose: Pose {
                position: Vector3 {
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                },
                orientation: Quaternion {
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                    w: 1.0,
                },
            },
            point_stride: 4 * NAMES.len() as u32,
            fields: NAMES
                .iter()
                .enumerate()
                .map(|(k, n)| PackedElementField {
                    name: n.to_string(),
                    offset: 4 * k as u32,
                    type_: 7,
                })
                .collect(),
            data: base64(&bytes),
        }
    }
}

/// Standard base64 with padding.
pub fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                s.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}
