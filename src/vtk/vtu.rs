//! One VTK XML UnstructuredGrid (`.vtu`) of particles: points in the x–z plane (the flume's vertical is VTK's z,
//! up in ParaView), one vertex cell per particle so that every representation draws them, and the arrays base64
//! inline (`format="binary"`, little-endian, `header_type="UInt64"`): the file stays well-formed XML.
//!
//! Written by hand rather than with `vtkio` (0.6.3 is its last release, from 2021, and targets the legacy format
//! first; 0.7 is a release candidate pulling in nom, quick-xml, serde and LZ4/XZ/zlib by default): one
//! UnstructuredGrid of points needs some forty lines of formatting, and the Python tests read every file with
//! VTK's own reader.

use crate::sph::{ParticleKind, Particles, WallId};
use std::fmt::Write;

/// `kind` array codes, written into each file's leading comment too.
pub fn kind_code(k: ParticleKind) -> u8 {
    match k {
        ParticleKind::Fluid => 0,
        ParticleKind::Wall => 1,
        ParticleKind::Mirror => 2,
        ParticleKind::Paddle => 3,
    }
}

/// `wall` array codes (−1: a fluid particle).
pub fn wall_code(w: WallId) -> i8 {
    match w {
        WallId::Left => 0,
        WallId::Bed => 1,
        WallId::Right => 2,
        WallId::Paddle => 3,
        WallId::Beach => 4,
    }
}

/// The legend of the integer arrays, as the files' comment and `docs/paraview.md` state it.
pub const LEGEND: &str =
    "kind: 0 fluid, 1 wall, 2 mirror (ghost behind a wall), 3 paddle; wall: -1 none \
                          (fluid), 0 left, 1 bed, 2 right, 3 paddle, 4 beach";

/// Which fields a file carries: the snapshots all of them, the static boundary its geometry only (its pressure
/// and density change with time: the scene's pressure and load probes measure them).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fields {
    All,
    Geometry,
}

/// The `.vtu` text of particles `select` (indices into `ps`), at pvd time `time_s` (the `TimeValue` field).
pub fn vtu(ps: &Particles, select: &[usize], time_s: f64, fields: Fields) -> String {
    let n = select.len();
    let mut s = String::with_capacity(200 + n * 160);
    let _ = write!(
        s,
        "<?xml version=\"1.0\"?>\n<!-- sphflume particles; points are (x, 0, y): the flume's vertical is z. \
         {LEGEND} -->\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" \
         header_type=\"UInt64\">\n<UnstructuredGrid>\n<FieldData>\n<DataArray type=\"Float64\" \
         Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{time_s:?}</DataArray>\n</FieldData>\n\
         <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">\n"
    );
    let f64s = |f: &dyn Fn(usize) -> [f64; 3], comps: usize| {
        let mut b = Vec::with_capacity(n * comps * 8);
        for &i in select {
            for v in &f(i)[..comps] {
                b.extend_from_slice(&v.to_le_bytes());
            }
        }
        b
    };
    let kind = |i: usize| kind_code(ps.kind(i));
    let wall = |i: usize| match ps.kind(i) {
        ParticleKind::Fluid => -1,
        _ => wall_code(ps.boundary_wall[i]),
    };
    let id: Vec<u8> = select
        .iter()
        .flat_map(|&i| ps.id[i].to_le_bytes())
        .collect();
    let kinds: Vec<u8> = select.iter().map(|&i| kind(i)).collect();
    let walls: Vec<u8> = select.iter().map(|&i| wall(i) as u8).collect();
    if fields == Fields::All {
        // The arrays ParaView colours by and draws glyphs with when the file opens.
        s.push_str("<PointData Scalars=\"pressure\" Vectors=\"velocity\">\n");
        let reals: [(&str, usize, &dyn Fn(usize) -> [f64; 3]); 3] = [
            ("velocity", 3, &|i| [ps.vx[i], 0.0, ps.vy[i]]),
            ("pressure", 1, &|i| [ps.p[i], 0.0, 0.0]),
            ("density", 1, &|i| [ps.rho[i], 0.0, 0.0]),
        ];
        for (name, comps, f) in reals {
            array(&mut s, "Float64", name, comps, &f64s(f, comps));
        }
    } else {
        s.push_str("<PointData>\n");
    }
    array(&mut s, "UInt32", "id", 1, &id);
    array(&mut s, "UInt8", "kind", 1, &kinds);
    array(&mut s, "Int8", "wall", 1, &walls);
    s.push_str("</PointData>\n<Points>\n");
    array(
        &mut s,
        "Float64",
        "Points",
        3,
        &f64s(&|i| [ps.x[i], 0.0, ps.y[i]], 3),
    );
    s.push_str("</Points>\n<Cells>\n");
    let ints =
        |f: &dyn Fn(usize) -> i64| -> Vec<u8> { (0..n).flat_map(|k| f(k).to_le_bytes()).collect() };
    array(&mut s, "Int64", "connectivity", 1, &ints(&|k| k as i64));
    array(&mut s, "Int64", "offsets", 1, &ints(&|k| k as i64 + 1));
    // VTK_VERTEX = 1.
    array(&mut s, "UInt8", "types", 1, &vec![1u8; n]);
    s.push_str("</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    s
}

/// One inline binary DataArray: the UInt64 byte count and the bytes, base64-encoded as one stream (as VTK
/// writes uncompressed data, and reads it).
fn array(s: &mut String, ty: &str, name: &str, comps: usize, bytes: &[u8]) {
    let mut block = (bytes.len() as u64).to_le_bytes().to_vec();
    block.extend_from_slice(bytes);
    let _ = writeln!(
        s,
        "<DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{comps}\" format=\"binary\">{}</DataArray>",
        crate::wire::base64(&block)
    );
}
