//! Separating a mesh into its connected parts (thesis 3.5).
//!
//! Union-find over points (so seam vertices stay together), in O(n α(n)), instead of
//! the thesis's all-pairs vertex comparison. Works on indices only, never coordinates.

use crate::mesh::Mesh;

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
    let uf = triangle_roots(mesh);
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

/// Whether all triangles form one component (cheaper than counting them).
fn connected(mesh: &Mesh) -> bool {
    let uf = triangle_roots(mesh);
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
    parts(mesh, &comp, count)
}

/// [`split_islands`] that takes the mesh, so a connected one is not copied.
pub(crate) fn into_islands(mesh: Mesh) -> Vec<Mesh> {
    if connected(&mesh) {
        return vec![mesh];
    }
    let (comp, count) = triangle_components(&mesh);
    parts(&mesh, &comp, count)
}

fn parts(mesh: &Mesh, comp: &[u32], count: usize) -> Vec<Mesh> {
    let mut groups: Vec<Vec<u32>> = vec![Vec::new(); count];
    for (t, &c) in comp.iter().enumerate() {
        groups[c as usize].push(t as u32);
    }
    groups.iter().map(|g| mesh.extract(g)).collect()
}
