//! Topology of the kinematic chain (seed sections 2.1 and 2.7): links are graph nodes, pairs
//! are labelled edges (R or P).

use nalgebra::DMatrix;
use serde::Serialize;

/// Kind of a lower pair.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum PairKind {
    /// Revolute (a flexure hinge in the compliant mechanism).
    R,
    /// Prismatic (the cable-driven slider).
    P,
}

/// An edge of the chain's graph.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Pair {
    /// Name of the joint (M0, M, F, A, A0, B, P).
    pub name: String,
    /// The two links it joins, 0-based indices into [`KinematicChain::links`].
    pub links: (usize, usize),
    /// R or P.
    pub kind: PairKind,
}

/// Which six-link one-DOF chain a graph is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum ChainType {
    /// The two ternary links are not adjacent.
    Stephenson,
    /// The two ternary links share a pair.
    Watt,
    /// Anything else.
    Other,
}

/// A kinematic chain as a graph.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct KinematicChain {
    /// Link names (the seed numbers them 1..6).
    pub links: Vec<String>,
    /// Pairs.
    pub pairs: Vec<Pair>,
}

impl KinematicChain {
    /// The micro-lancet's Stephenson chain: frame 1, 2 = M0M, 3 = MF, 4 = ABF, 5 = slider,
    /// 6 = AA0 (seed Figures 5-6).
    pub fn lancet() -> Self {
        let links = ["1", "2", "3", "4", "5", "6"].iter().map(|s| s.to_string()).collect();
        let pair = |name: &str, i: usize, j: usize, kind| Pair { name: name.into(), links: (i - 1, j - 1), kind };
        KinematicChain {
            links,
            pairs: vec![
                pair("M0", 1, 2, PairKind::R),
                pair("M", 2, 3, PairKind::R),
                pair("F", 3, 4, PairKind::R),
                pair("A", 4, 6, PairKind::R),
                pair("A0", 6, 1, PairKind::R),
                pair("B", 4, 5, PairKind::R),
                pair("P", 5, 1, PairKind::P),
            ],
        }
    }

    /// Number of links ℓ.
    pub fn link_count(&self) -> usize {
        self.links.len()
    }

    /// Number of pairs m.
    pub fn pair_count(&self) -> usize {
        self.pairs.len()
    }

    /// Symmetric link-link adjacency matrix (1 where a pair joins two links).
    pub fn adjacency_matrix(&self) -> DMatrix<u8> {
        let n = self.link_count();
        let mut m = DMatrix::zeros(n, n);
        for p in &self.pairs {
            m[(p.links.0, p.links.1)] = 1;
            m[(p.links.1, p.links.0)] = 1;
        }
        m
    }

    /// Link-pair incidence matrix (rows links, columns pairs).
    pub fn incidence_matrix(&self) -> DMatrix<u8> {
        let mut m = DMatrix::zeros(self.link_count(), self.pair_count());
        for (j, p) in self.pairs.iter().enumerate() {
            m[(p.links.0, j)] = 1;
            m[(p.links.1, j)] = 1;
        }
        m
    }

    /// Degree (number of pairs) of each link: 2 binary, 3 ternary.
    pub fn link_degrees(&self) -> Vec<usize> {
        let mut deg = vec![0; self.link_count()];
        for p in &self.pairs {
            deg[p.links.0] += 1;
            deg[p.links.1] += 1;
        }
        deg
    }

    /// Planar mobility by Grübler-Kutzbach, M = 3(ℓ − 1) − 2 j₁ (all lower pairs are one-DOF).
    pub fn mobility(&self) -> i64 {
        3 * (self.link_count() as i64 - 1) - 2 * self.pair_count() as i64
    }

    /// Independent loops by Euler's formula, L = m − ℓ + 1 (eq. 13).
    pub fn independent_loops(&self) -> i64 {
        self.pair_count() as i64 - self.link_count() as i64 + 1
    }

    /// Ternary links (degree 3).
    pub fn ternary_links(&self) -> Vec<usize> {
        self.link_degrees().iter().enumerate().filter(|(_, d)| **d == 3).map(|(i, _)| i).collect()
    }

    /// Stephenson, Watt or other, by whether the two ternary links are adjacent.
    pub fn classify(&self) -> ChainType {
        let t = self.ternary_links();
        let degrees_ok = self.link_count() == 6 && self.pair_count() == 7 && t.len() == 2;
        if !degrees_ok || self.mobility() != 1 {
            return ChainType::Other;
        }
        if self.adjacency_matrix()[(t[0], t[1])] == 1 {
            ChainType::Watt
        } else {
            ChainType::Stephenson
        }
    }

    /// Links adjacent to `link`.
    pub fn neighbours(&self, link: usize) -> Vec<usize> {
        let adj = self.adjacency_matrix();
        (0..self.link_count()).filter(|&j| adj[(link, j)] == 1).collect()
    }

    /// Section 2.7's choice: with `frame` fixed, the candidate input links are the binary links
    /// adjacent to the frame, the candidate output links the floating binary links (adjacent
    /// to neither the frame). Returns (inputs, outputs) as link indices.
    pub fn input_output_candidates(&self, frame: usize) -> (Vec<usize>, Vec<usize>) {
        let deg = self.link_degrees();
        let adj = self.adjacency_matrix();
        let inputs = (0..self.link_count()).filter(|&j| j != frame && adj[(frame, j)] == 1 && deg[j] == 2).collect();
        let outputs = (0..self.link_count()).filter(|&j| j != frame && adj[(frame, j)] == 0 && deg[j] == 2).collect();
        (inputs, outputs)
    }
}

fn has_triangle(adj: &[[bool; 6]; 6]) -> bool {
    (0..6).any(|i| (i + 1..6).any(|j| adj[i][j] && (j + 1..6).any(|k| adj[j][k] && adj[i][k])))
}

fn connected(adj: &[[bool; 6]; 6]) -> bool {
    let mut seen = [false; 6];
    let mut stack = vec![0];
    seen[0] = true;
    while let Some(i) = stack.pop() {
        for j in 0..6 {
            if adj[i][j] && !seen[j] {
                seen[j] = true;
                stack.push(j);
            }
        }
    }
    seen.iter().all(|&s| s)
}

fn canonical_form(edges: &[(usize, usize)]) -> Vec<(usize, usize)> {
    let mut best: Option<Vec<(usize, usize)>> = None;
    let mut perm = [0usize, 1, 2, 3, 4, 5];
    permute(&mut perm, 0, &mut |p| {
        let mut e: Vec<(usize, usize)> = edges.iter().map(|&(a, b)| (p[a].min(p[b]), p[a].max(p[b]))).collect();
        e.sort_unstable();
        if best.as_ref().is_none_or(|b| e < *b) {
            best = Some(e);
        }
    });
    best.unwrap_or_default()
}

fn permute(p: &mut [usize; 6], k: usize, f: &mut impl FnMut(&[usize; 6])) {
    if k == p.len() {
        f(p);
        return;
    }
    for i in k..p.len() {
        p.swap(k, i);
        permute(p, k + 1, f);
        p.swap(k, i);
    }
}

/// All non-isomorphic planar chains of six links and seven one-DOF pairs with mobility one:
/// simple connected graphs with every link at least binary and no rigid three-link loop.
/// Exactly two exist, Watt's and Stephenson's (seed section 2.7).
pub fn enumerate_six_link_one_dof_chains() -> Vec<KinematicChain> {
    let all_edges: Vec<(usize, usize)> = (0..6).flat_map(|i| (i + 1..6).map(move |j| (i, j))).collect();
    let mut classes: Vec<Vec<(usize, usize)>> = Vec::new();
    let total = all_edges.len();
    for mask in 0u32..(1 << total) {
        if mask.count_ones() != 7 {
            continue;
        }
        let edges: Vec<(usize, usize)> = (0..total).filter(|&k| mask & (1 << k) != 0).map(|k| all_edges[k]).collect();
        let mut adj = [[false; 6]; 6];
        let mut deg = [0; 6];
        for &(a, b) in &edges {
            adj[a][b] = true;
            adj[b][a] = true;
            deg[a] += 1;
            deg[b] += 1;
        }
        if deg.iter().any(|&d| d < 2) || !connected(&adj) || has_triangle(&adj) {
            continue;
        }
        let canon = canonical_form(&edges);
        if !classes.contains(&canon) {
            classes.push(canon);
        }
    }
    classes
        .into_iter()
        .map(|edges| KinematicChain {
            links: (1..=6).map(|i| i.to_string()).collect(),
            pairs: edges.iter().enumerate().map(|(k, &(a, b))| Pair { name: format!("j{}", k + 1), links: (a, b), kind: PairKind::R }).collect(),
        })
        .collect()
}
