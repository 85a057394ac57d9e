//! The support graph of a structure: fragments (nodes) joined by bonds, some of them bonded
//! to the world (anchors), with its islands kept up to date as bonds break.
//!
//! The layout is NVIDIA Blast's support graph (Blast SDK, `NvBlastSupportGraph`): a
//! compressed adjacency, with for node `i` the entries `offsets[i]..offsets[i + 1]` of
//! `adjacent_nodes` and `adjacent_bonds`. A bond to the world has [`WORLD`] as its second
//! node and appears in its fragment's adjacency only. Islands are the connected parts of
//! the fragments over the bonds that are alive; the world joins nothing, so two anchored
//! walls are two islands, each anchored.
//!
//! Breaking bonds recomputes only the islands they were in: a flood fill over each such
//! island's nodes (as Blast's family graph does), in time proportional to its size. The
//! part holding the island's smallest node keeps the island's id; every other part gets a
//! new id, in order of its smallest node, so the ids depend only on the bonds broken.

use crate::bonds::Bond;
use std::fmt;

/// The node index that stands for the world in a bond: a bond `[i, WORLD]` anchors
/// fragment `i`.
pub const WORLD: u32 = u32::MAX;

/// Why bonds do not make a [`SupportGraph`].
#[derive(Clone, Debug, PartialEq)]
pub enum SupportGraphError {
    /// More nodes than `u32` indices can address (less one, for [`WORLD`]).
    TooManyNodes {
        /// How many nodes were asked for.
        nodes: usize,
    },
    /// A bond names a node that does not exist, or joins a node to itself, or has the world
    /// first.
    BadNodes {
        /// The bond.
        bond: usize,
        /// Its nodes.
        nodes: [u32; 2],
    },
    /// A bond's area is not positive and finite, or its centroid or normal is not finite.
    BadGeometry {
        /// The bond.
        bond: usize,
    },
}

impl fmt::Display for SupportGraphError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SupportGraphError::TooManyNodes { nodes } => {
                write!(f, "{nodes} nodes are more than a support graph can index")
            }
            SupportGraphError::BadNodes { bond, nodes } => write!(
                f,
                "bond {bond} joins nodes {} and {}, which is not a bond between two fragments or a fragment and the world",
                nodes[0], nodes[1]
            ),
            SupportGraphError::BadGeometry { bond } => write!(
                f,
                "bond {bond} has a non-positive or non-finite area, or a non-finite centroid or normal"
            ),
        }
    }
}

impl std::error::Error for SupportGraphError {}

/// How an island split when bonds broke.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IslandSplit {
    /// The island that split; it keeps the part with its smallest node.
    pub island: u32,
    /// The islands made of its other parts, in order of their smallest node.
    pub new_islands: Vec<u32>,
}

/// Fragments, the bonds between them and to the world, and the islands they make.
#[derive(Clone, Debug)]
pub struct SupportGraph {
    bonds: Vec<Bond>,
    alive: Vec<bool>,
    alive_count: usize,
    offsets: Vec<u32>,
    adjacent_nodes: Vec<u32>,
    adjacent_bonds: Vec<u32>,
    island: Vec<u32>,
    island_count: u32,
    /// Scratch of the flood fill: the last fill that reached each node.
    seen: Vec<u32>,
    fill: u32,
}

impl SupportGraph {
    /// The graph of `node_count` fragments joined by `bonds` (from
    /// [`crate::fragment_bonds`], and anchors with [`WORLD`] as second node), all alive.
    ///
    /// # Errors
    /// [`SupportGraphError`] names the first bad bond.
    pub fn new(node_count: usize, bonds: Vec<Bond>) -> Result<SupportGraph, SupportGraphError> {
        if node_count >= WORLD as usize {
            return Err(SupportGraphError::TooManyNodes { nodes: node_count });
        }
        for (b, bond) in bonds.iter().enumerate() {
            check_bond(b, bond, node_count)?;
        }
        let (offsets, adjacent_nodes, adjacent_bonds) = adjacency(node_count, &bonds);
        let mut graph = SupportGraph {
            alive: vec![true; bonds.len()],
            alive_count: bonds.len(),
            bonds,
            offsets,
            adjacent_nodes,
            adjacent_bonds,
            island: vec![0; node_count],
            island_count: u32::from(node_count > 0),
            seen: vec![0; node_count],
            fill: 0,
        };
        // All nodes start as one island, split into its connected parts.
        graph.split_island(0);
        Ok(graph)
    }

    /// How many fragments there are.
    pub fn node_count(&self) -> usize {
        self.island.len()
    }

    /// Every bond, alive or broken, by index.
    pub fn bonds(&self) -> &[Bond] {
        &self.bonds
    }

    /// Whether bond `bond` holds.
    pub fn is_alive(&self, bond: u32) -> bool {
        self.alive[bond as usize]
    }

    /// How many bonds hold.
    pub fn alive_bond_count(&self) -> usize {
        self.alive_count
    }

    /// The neighbours of `node` across bonds that hold, with those bonds: `(node, bond)`,
    /// where the node is [`WORLD`] for an anchor.
    pub fn neighbours(&self, node: u32) -> impl Iterator<Item = (u32, u32)> + '_ {
        let range = self.offsets[node as usize] as usize..self.offsets[node as usize + 1] as usize;
        self.adjacent_nodes[range.clone()]
            .iter()
            .zip(&self.adjacent_bonds[range])
            .filter(|(_, &b)| self.alive[b as usize])
            .map(|(&n, &b)| (n, b))
    }

    /// The island of `node`.
    pub fn island_of(&self, node: u32) -> u32 {
        self.island[node as usize]
    }

    /// How many island ids have been given; an id stays in use once given (islands only
    /// split).
    pub fn island_count(&self) -> usize {
        self.island_count as usize
    }

    /// The island of every node, by node.
    pub fn islands(&self) -> &[u32] {
        &self.island
    }

    /// Whether each island, by id, is bonded to the world by a bond that holds.
    pub fn anchored_islands(&self) -> Vec<bool> {
        let mut anchored = vec![false; self.island_count()];
        for (bond, &alive) in self.bonds.iter().zip(&self.alive) {
            if alive && bond.fragments[1] == WORLD {
                anchored[self.island[bond.fragments[0] as usize] as usize] = true;
            }
        }
        anchored
    }

    /// Breaks `bonds` (those already broken are skipped) and splits the islands they held
    /// together; returns the splits, in order of the islands' ids.
    ///
    /// # Panics
    /// If a bond index is out of range.
    pub fn break_bonds(&mut self, bonds: &[u32]) -> Vec<IslandSplit> {
        let mut touched = Vec::new();
        for &b in bonds {
            if std::mem::replace(&mut self.alive[b as usize], false) {
                self.alive_count -= 1;
                let [a, c] = self.bonds[b as usize].fragments;
                if c != WORLD {
                    touched.push((self.island[a as usize], a));
                }
            }
        }
        touched.sort_unstable();
        touched.dedup_by_key(|t| t.0);
        touched
            .into_iter()
            .filter_map(|(island, _)| self.split_island(island))
            .collect()
    }

    /// Refills `island` from each of its nodes in order; the parts after the first get
    /// new ids.
    fn split_island(&mut self, island: u32) -> Option<IslandSplit> {
        let nodes: Vec<u32> = (0..self.node_count() as u32)
            .filter(|&n| self.island[n as usize] == island)
            .collect();
        self.fill = self.fill.wrapping_add(1);
        if self.fill == 0 {
            self.seen.fill(0);
            self.fill = 1;
        }
        let fill = self.fill;
        let mut new_islands = Vec::new();
        for &n in &nodes {
            if self.seen[n as usize] == fill {
                continue;
            }
            let id = if self.seen[nodes[0] as usize] == fill {
                let id = self.island_count;
                self.island_count += 1;
                new_islands.push(id);
                id
            } else {
                island
            };
            self.flood_marked(n, fill, id);
        }
        (!new_islands.is_empty()).then_some(IslandSplit {
            island,
            new_islands,
        })
    }

    fn flood_marked(&mut self, start: u32, fill: u32, id: u32) {
        let mut stack = vec![start];
        self.seen[start as usize] = fill;
        while let Some(n) = stack.pop() {
            self.island[n as usize] = id;
            for k in self.offsets[n as usize] as usize..self.offsets[n as usize + 1] as usize {
                let m = self.adjacent_nodes[k];
                if m != WORLD
                    && self.alive[self.adjacent_bonds[k] as usize]
                    && self.seen[m as usize] != fill
                {
                    self.seen[m as usize] = fill;
                    stack.push(m);
                }
            }
        }
    }
}

fn check_bond(b: usize, bond: &Bond, node_count: usize) -> Result<(), SupportGraphError> {
    let [a, c] = bond.fragments;
    if a as usize >= node_count || a == c || (c != WORLD && c as usize >= node_count) {
        return Err(SupportGraphError::BadNodes {
            bond: b,
            nodes: bond.fragments,
        });
    }
    let finite = bond
        .centroid
        .iter()
        .chain(&bond.normal)
        .all(|v| v.is_finite());
    if !(bond.area > 0.0 && bond.area.is_finite() && finite) {
        return Err(SupportGraphError::BadGeometry { bond: b });
    }
    Ok(())
}

/// The compressed adjacency: offsets, then neighbour and bond per entry, in bond order.
fn adjacency(node_count: usize, bonds: &[Bond]) -> (Vec<u32>, Vec<u32>, Vec<u32>) {
    let mut offsets = vec![0u32; node_count + 1];
    for bond in bonds {
        for &n in &bond.fragments {
            if n != WORLD {
                offsets[n as usize + 1] += 1;
            }
        }
    }
    for i in 0..node_count {
        offsets[i + 1] += offsets[i];
    }
    let total = offsets[node_count] as usize;
    let mut next = offsets.clone();
    let mut adjacent_nodes = vec![0u32; total];
    let mut adjacent_bonds = vec![0u32; total];
    for (b, bond) in bonds.iter().enumerate() {
        let [a, c] = bond.fragments;
        for (from, to) in [(a, c), (c, a)] {
            if from != WORLD {
                let k = next[from as usize] as usize;
                next[from as usize] += 1;
                adjacent_nodes[k] = to;
                adjacent_bonds[k] = b as u32;
            }
        }
    }
    (offsets, adjacent_nodes, adjacent_bonds)
}
