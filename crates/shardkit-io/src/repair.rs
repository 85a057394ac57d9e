//! The full repair of a dirty mesh: merge duplicate vertices, drop degenerate and
//! duplicate faces and close holes (the core's [`shardkit::repair`]), and orient the
//! faces coherently, each closed component outward.
//!
//! Orientation walks triangles across manifold point edges (two triangles), flipping a
//! neighbour that uses the shared edge in the same direction; it works on point ids,
//! never on coordinates, except for the sign of each closed component's volume.

use shardkit::{repair, Mesh, MeshBuffers, RepairError, RepairOptions, Weld};
use std::collections::HashMap;

/// What [`repair_mesh`] did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FullRepairReport {
    /// Points joined into another by welding (positions within the weld tolerance).
    pub points_welded: usize,
    /// Triangles that welding collapsed to an edge or a point, removed.
    pub collapsed_removed: usize,
    /// Zero-area triangles of three distinct points, removed by splitting a neighbour.
    pub slivers_split: usize,
    /// Vertices removed because another had the same position, normal and UV.
    pub vertices_merged: usize,
    /// Zero-area triangles removed.
    pub degenerate_removed: usize,
    /// Triangles removed because another used the same three points.
    pub duplicates_removed: usize,
    /// Holes closed.
    pub holes_closed: usize,
    /// Triangles added to close them.
    pub triangles_added: usize,
    /// Holes left open (too large, or not a simple loop).
    pub holes_left: usize,
    /// Triangles whose winding was reversed.
    pub triangles_flipped: usize,
}

/// Merges vertices with bit-identical position, normal and UV (-0.0 and 0.0 alike);
/// returns the mesh and how many vertices went.
pub fn merge_vertices(mesh: &Mesh) -> (Mesh, usize) {
    let fold = |c: f32| if c == 0.0 { 0 } else { c.to_bits() };
    let mut map: HashMap<[u32; 8], u32> = HashMap::with_capacity(mesh.vertex_count());
    let mut remap = Vec::with_capacity(mesh.vertex_count());
    let mut keep = Vec::new();
    for v in 0..mesh.vertex_count() {
        let p = mesh.positions()[v];
        let n = mesh.normals().map_or([0.0; 3], |n| n[v]);
        let t = mesh.uvs().map_or([0.0; 2], |t| t[v]);
        let key = [p[0], p[1], p[2], n[0], n[1], n[2], t[0], t[1]].map(fold);
        let next = keep.len() as u32;
        let id = *map.entry(key).or_insert_with(|| {
            keep.push(v);
            next
        });
        remap.push(id);
    }
    let merged = mesh.vertex_count() - keep.len();
    if merged == 0 {
        return (mesh.clone(), 0);
    }
    let b = mesh.to_buffers();
    let out = MeshBuffers {
        positions: keep.iter().map(|&v| b.positions[v]).collect(),
        normals: b.normals.map(|n| keep.iter().map(|&v| n[v]).collect()),
        uvs: b.uvs.map(|t| keep.iter().map(|&v| t[v]).collect()),
        indices: b.indices.iter().map(|&i| remap[i as usize]).collect(),
        materials: b.materials,
    };
    // Same vertex data as a valid mesh, fewer vertices: cannot fail.
    match Mesh::from_buffers(out) {
        Ok(m) => (m, merged),
        Err(_) => (mesh.clone(), 0),
    }
}

/// Orients the faces of every component coherently, and every closed component so that
/// its volume is positive; returns the mesh and how many triangles were flipped.
pub fn orient_coherently(mesh: &Mesh) -> (Mesh, usize) {
    let pid = mesh.point_ids();
    let tris: Vec<[u32; 3]> = mesh
        .triangles()
        .iter()
        .map(|t| t.map(|v| pid[v as usize]))
        .collect();
    let key = |a: u32, b: u32| ((a.min(b) as u64) << 32) | a.max(b) as u64;
    // Undirected edge → the triangles using it (first two) and how many do.
    let mut edges: HashMap<u64, ([u32; 2], u32)> = HashMap::with_capacity(tris.len() * 2);
    for (t, p) in tris.iter().enumerate() {
        for k in 0..3 {
            let e = edges
                .entry(key(p[k], p[(k + 1) % 3]))
                .or_insert(([0; 2], 0));
            if e.1 < 2 {
                e.0[e.1 as usize] = t as u32;
            }
            e.1 += 1;
        }
    }
    // Whether triangle t uses a → b (as given).
    let forward =
        |t: usize, a: u32, b: u32| (0..3).any(|k| tris[t][k] == a && tris[t][(k + 1) % 3] == b);
    let mut flip = vec![false; tris.len()];
    let mut seen = vec![false; tris.len()];
    let positions = mesh.positions();
    for start in 0..tris.len() {
        if seen[start] {
            continue;
        }
        seen[start] = true;
        let mut component = vec![start];
        let mut queue = vec![start];
        let mut closed = true;
        while let Some(t) = queue.pop() {
            let p = tris[t];
            for k in 0..3 {
                let (a, b) = (p[k], p[(k + 1) % 3]);
                let Some(&(pair, count)) = edges.get(&key(a, b)) else {
                    continue;
                };
                if count != 2 {
                    closed = false;
                    continue;
                }
                let u = if pair[0] as usize == t {
                    pair[1]
                } else {
                    pair[0]
                } as usize;
                if u == t {
                    continue;
                }
                // Consistent when u uses b → a; else u must flip relative to t.
                let same_direction = forward(u, a, b);
                let want = flip[t] ^ same_direction;
                if !seen[u] {
                    seen[u] = true;
                    flip[u] = want;
                    component.push(u);
                    queue.push(u);
                }
            }
        }
        if closed {
            let mut six_vol = 0.0f64;
            for &t in &component {
                let v = mesh.triangles()[t].map(|i| positions[i as usize].map(|c| c as f64));
                let d = v[0][0] * (v[1][1] * v[2][2] - v[1][2] * v[2][1])
                    - v[0][1] * (v[1][0] * v[2][2] - v[1][2] * v[2][0])
                    + v[0][2] * (v[1][0] * v[2][1] - v[1][1] * v[2][0]);
                six_vol += if flip[t] { -d } else { d };
            }
            if six_vol < 0.0 {
                for &t in &component {
                    flip[t] = !flip[t];
                }
            }
        }
    }
    let flipped = flip.iter().filter(|&&f| f).count();
    if flipped == 0 {
        return (mesh.clone(), 0);
    }
    let mut b = mesh.to_buffers();
    for (t, c) in b.indices.chunks_exact_mut(3).enumerate() {
        if flip[t] {
            c.swap(1, 2);
        }
    }
    match Mesh::from_buffers(b) {
        Ok(m) => (m, flipped),
        Err(_) => (mesh.clone(), 0),
    }
}

/// Welds points (`options.weld`), merges vertices, drops degenerate and duplicate
/// faces, orients coherently, closes holes of at most `options.max_hole_edges` edges,
/// and orients closed components outward. Welding comes first, so a seam that differs
/// by rounding is joined rather than filled as a hole.
///
/// # Errors
/// [`RepairError::NothingLeft`] when every triangle is degenerate or a duplicate.
pub fn repair_mesh(
    mesh: &Mesh,
    options: &RepairOptions,
) -> Result<(Mesh, FullRepairReport), RepairError> {
    let (dropped, first) = repair(
        mesh,
        &RepairOptions {
            max_hole_edges: 0,
            weld: options.weld,
        },
    )?;
    let (merged, vertices_merged) = merge_vertices(&dropped);
    let (oriented, flips_before) = orient_coherently(&merged);
    let (closed, second) = repair(
        &oriented,
        &RepairOptions {
            weld: Weld::Off,
            ..*options
        },
    )?;
    let (out, flips_after) = orient_coherently(&closed);
    Ok((
        out,
        FullRepairReport {
            points_welded: first.points_welded,
            collapsed_removed: first.collapsed_removed,
            slivers_split: first.slivers_split,
            vertices_merged,
            degenerate_removed: first.degenerate_removed + second.degenerate_removed,
            duplicates_removed: first.duplicates_removed + second.duplicates_removed,
            holes_closed: second.holes_closed,
            triangles_added: second.triangles_added,
            holes_left: second.holes_left,
            triangles_flipped: flips_before + flips_after,
        },
    ))
}
