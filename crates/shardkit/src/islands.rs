//! Separating a mesh into its connected parts (thesis 3.5), and into the solids it
//! bounds (a cavity's inward shell stays with the outward shell around it).
//!
//! Union-find over points (so seam vertices stay together), in O(n α(n)), instead of
//! the thesis's all-pairs vertex comparison. Topology works on indices only; only the
//! grouping of cavities looks at coordinates, through exact point-in-mesh tests.

use crate::mesh::Mesh;
use crate::point_in_mesh::PointInMesh;

/// Disjoint sets with path halving; a union links the larger root under the smaller,
/// which keeps the roots in first-seen order and needs no size array.
pub(crate) struct UnionFind {
    parent: Vec<u32>,
}

impl UnionFind {
    pub fn new(n: usize) -> UnionFind {
        UnionFind {
            parent: (0..n as u32).collect(),
        }
    }

    #[inline]
    pub fn find(&mut self, mut x: u32) -> u32 {
        loop {
            let p = self.parent[x as usize];
            if p == x {
                return x;
            }
            let g = self.parent[p as usize];
            self.parent[x as usize] = g;
            x = g;
        }
    }

    /// Points every element straight at its root. Relies on parents never exceeding
    /// their children, which `union` keeps.
    pub fn flatten(&mut self) {
        for x in 0..self.parent.len() {
            let p = self.parent[x] as usize;
            self.parent[x] = self.parent[p];
        }
    }

    #[inline]
    pub fn union(&mut self, a: u32, b: u32) {
        let (a, b) = (self.find(a), self.find(b));
        if a < b {
            self.parent[b as usize] = a;
        } else if b < a {
            self.parent[a as usize] = b;
        }
    }
}

/// The root point of each triangle's component (a flattened union-find over points).
fn triangle_roots(mesh: &Mesh) -> UnionFind {
    let mut uf = UnionFind::new(mesh.point_count());
    for t in &mesh.triangles {
        let p = t.map(|v| mesh.points[v as usize]);
        uf.union(p[0], p[1]);
        uf.union(p[1], p[2]);
    }
    uf.flatten();
    uf
}

/// For each triangle, the index of its connected component (components numbered by
/// their first triangle), and the number of components. Triangles are connected when
/// they share a point.
pub fn triangle_components(mesh: &Mesh) -> (Vec<u32>, usize) {
    components_of(mesh, &triangle_roots(mesh))
}

/// [`triangle_components`] from the flattened union-find of the mesh's points.
fn components_of(mesh: &Mesh, uf: &UnionFind) -> (Vec<u32>, usize) {
    let mut label = vec![u32::MAX; mesh.point_count()];
    let mut count = 0u32;
    let comp = mesh
        .triangles
        .iter()
        .map(|t| {
            let r = uf.parent[mesh.points[t[0] as usize] as usize] as usize;
            if label[r] == u32::MAX {
                label[r] = count;
                count += 1;
            }
            label[r]
        })
        .collect();
    (comp, count as usize)
}

/// Whether all triangles form one component, from the flattened union-find of the mesh's
/// points (cheaper than counting them).
fn connected(mesh: &Mesh, uf: &UnionFind) -> bool {
    let root = |t: &[u32; 3]| uf.parent[mesh.points[t[0] as usize] as usize];
    match mesh.triangles.first() {
        Some(first) => {
            let r = root(first);
            mesh.triangles.iter().all(|t| root(t) == r)
        }
        None => true,
    }
}

/// Splits a mesh into its connected parts, in the order of their first triangle.
/// A connected mesh comes back as one part, unchanged.
pub fn split_islands(mesh: &Mesh) -> Vec<Mesh> {
    let (comp, count) = triangle_components(mesh);
    if count <= 1 {
        return vec![mesh.clone()];
    }
    parts(mesh, &groups(&comp, count))
}

/// One mesh per group of triangles.
fn parts(mesh: &Mesh, groups: &[Vec<u32>]) -> Vec<Mesh> {
    groups.iter().map(|g| mesh.extract(g)).collect()
}

/// The triangles of each component, in increasing order.
fn groups(comp: &[u32], count: usize) -> Vec<Vec<u32>> {
    let mut groups: Vec<Vec<u32>> = vec![Vec::new(); count];
    for (t, &c) in comp.iter().enumerate() {
        groups[c as usize].push(t as u32);
    }
    groups
}

/// Splits a closed mesh into the solids it bounds: its connected parts, except that a
/// shell facing inward (negative volume: a cavity) stays with the smallest outward shell
/// that contains it, so that a hollow body is one part. A solid floating inside a cavity
/// is a part of its own. Parts come in the order of their first triangle; a connected
/// mesh comes back as one part, unchanged.
///
/// Containment is decided exactly ([`crate::PointInMesh`]) from a vertex of the cavity;
/// an inward shell that no outward shell contains is a part of its own. On an open mesh
/// the volumes mean little: use [`split_islands`] there.
pub fn split_solids(mesh: &Mesh) -> Vec<Mesh> {
    let (comp, count) = triangle_components(mesh);
    if count <= 1 {
        return vec![mesh.clone()];
    }
    parts(mesh, &solid_groups(mesh, &comp, count))
}

/// [`split_solids`] that takes the mesh, so a connected one is not copied.
pub(crate) fn into_solids(mesh: Mesh) -> Vec<Mesh> {
    let uf = triangle_roots(&mesh);
    if connected(&mesh, &uf) {
        return vec![mesh];
    }
    let (comp, count) = components_of(&mesh, &uf);
    parts(&mesh, &solid_groups(&mesh, &comp, count))
}

/// The components' triangles with each cavity merged into the smallest outward component
/// around it (see [`split_solids`]).
fn solid_groups(mesh: &Mesh, comp: &[u32], count: usize) -> Vec<Vec<u32>> {
    let mut groups = groups(comp, count);
    // Signed volumes about the bounds' centre (six times the volume; only signs and
    // order matter).
    let (lo, hi) = mesh.bounds();
    let r = [0, 1, 2].map(|k| (lo[k] as f64 + hi[k] as f64) * 0.5);
    let at = |v: u32| {
        let q = mesh.positions[v as usize];
        [q[0] as f64 - r[0], q[1] as f64 - r[1], q[2] as f64 - r[2]]
    };
    let mut vol = vec![0.0f64; count];
    for (t, &c) in mesh.triangles.iter().zip(comp) {
        let [a, b, d] = t.map(at);
        vol[c as usize] += a[0] * (b[1] * d[2] - b[2] * d[1]) - a[1] * (b[0] * d[2] - b[2] * d[0])
            + a[2] * (b[0] * d[1] - b[1] * d[0]);
    }
    if vol.iter().all(|&v| v >= 0.0) {
        return groups;
    }
    // Outward components, smallest first (ties to the lower index).
    let mut outward: Vec<usize> = (0..count).filter(|&c| vol[c] > 0.0).collect();
    outward.sort_by(|&a, &b| vol[a].total_cmp(&vol[b]).then(a.cmp(&b)));
    let mut tests: Vec<Option<PointInMesh>> = vec![None; count];
    let mut owner: Vec<usize> = (0..count).collect();
    for c in (0..count).filter(|&c| vol[c] < 0.0) {
        for &p in &outward {
            let test = tests[p].get_or_insert_with(|| PointInMesh::new(&mesh.extract(&groups[p])));
            // The first vertex of the cavity the exact test decides (the shells do not
            // touch, so any vertex of it tells).
            let inside = groups[c]
                .iter()
                .flat_map(|&t| mesh.triangles[t as usize])
                .find_map(|v| {
                    let q = mesh.positions[v as usize];
                    test.contains(q.map(f64::from))
                });
            if inside == Some(true) {
                owner[c] = p;
                break;
            }
        }
    }
    for c in 0..count {
        if owner[c] != c {
            let moved = std::mem::take(&mut groups[c]);
            groups[owner[c]].extend(moved);
        }
    }
    groups.retain(|g| !g.is_empty());
    for g in &mut groups {
        g.sort_unstable();
    }
    groups
}
