//! The bytes of a saved FMU state (`fmi2SerializeFMUstate` / `fmi3SerializeFMUState`): magic, phase, the inputs,
//! then the component's own bit-exact state.

use super::{err, Dynamic, Fault, Model, Snapshot, R};

const SNAPSHOT_MAGIC: &[u8; 8] = b"SPHFMU1\0";

impl Model {
    /// Bytes of a snapshot: magic, phase, the inputs, then the component's own state.
    pub fn serialize(s: &Snapshot) -> Vec<u8> {
        let mut b = SNAPSHOT_MAGIC.to_vec();
        b.push(s.phase);
        let d = s.dynamic;
        for x in [d.x_m, d.u_m_s, d.dx_dt, d.du_dt] {
            b.extend_from_slice(&x.to_le_bytes());
        }
        b.extend_from_slice(&d.status.to_le_bytes());
        b.extend_from_slice(&s.component.save_state());
        b
    }

    /// A snapshot from [`Model::serialize`]'s bytes, restored into a copy of this model's flume.
    pub fn deserialize(&mut self, bytes: &[u8]) -> R<Snapshot> {
        let head = SNAPSHOT_MAGIC.len() + 1 + 4 * 8 + 4;
        if bytes.len() < head || &bytes[..8] != SNAPSHOT_MAGIC {
            return err("not a serialized sphflume FMU state");
        }
        let phase = bytes[8];
        let f = |i: usize| {
            f64::from_le_bytes(bytes[9 + 8 * i..17 + 8 * i].try_into().expect("8 bytes"))
        };
        let status = i32::from_le_bytes(bytes[41..45].try_into().expect("4 bytes"));
        let dynamic = Dynamic {
            x_m: f(0),
            u_m_s: f(1),
            dx_dt: f(2),
            du_dt: f(3),
            status,
        };
        let mut component = self.ensure_built()?.clone();
        component
            .restore_state(&bytes[head..])
            .map_err(|e| Fault::Error(format!("cannot restore the FMU state: {e}")))?;
        Ok(Snapshot {
            dynamic,
            component,
            phase,
        })
    }
}
