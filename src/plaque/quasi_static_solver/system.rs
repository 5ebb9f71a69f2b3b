//! The assembled tangent and its sparse Cholesky factor (faer: AMD ordering, supernodal LLᵀ).
//!
//! The pattern is the mesh's node adjacency (every node pair that shares a quad, a full 2×2 block
//! each), fixed while the mesh is: constraints never change it, because each node's two unknowns
//! are rotated into its own frame (tangent, normal) and a constrained one keeps its row and column
//! with a zero coupling and a unit-scaled diagonal. So the symbolic analysis (the ordering and the
//! elimination tree) is done once, and each refactor is numeric only.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par, Side};

/// Why a factorisation failed.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum FactorError {
    /// A pivot was not positive: the tangent is not positive definite (an unstable state, or a
    /// part of the tissue that nothing holds). `dof` is the unknown where it showed.
    NotPositive { dof: usize },
    /// faer's own failure (memory, index overflow).
    Other(String),
}

/// faer's workspace for the factorisation and the solves (it has no `Debug`).
struct Workspace(MemBuffer);

impl std::fmt::Debug for Workspace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Workspace")
    }
}

/// The tangent K (lower triangle used) over 2 unknowns per node, and its factor.
#[derive(Debug)]
pub(crate) struct Tangent {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// Values of the full pattern (only entries with row ≥ column are filled).
    pub(crate) values: Vec<f64>,
    /// The ordering and the supernodal structure, computed once for the pattern.
    symbolic: SymbolicCholesky<usize>,
    /// Values of the factor L, reused by every refactor.
    factor_values: Vec<f64>,
    /// Whether `factor_values` holds the factor of the current values.
    factored: bool,
    /// Workspace of the factorisation and the solves, allocated once.
    scratch: Workspace,
    /// Values of the factor L (its structural non-zeros).
    factor_len: usize,
    /// Numeric factorisations done.
    pub(crate) factorisations: usize,
}

impl Tangent {
    /// The pattern of `nodes` nodes whose neighbours (nodes sharing a quad, itself included) are
    /// `neighbours`, each list sorted.
    pub(crate) fn new(neighbours: &[Vec<usize>]) -> Result<Self, FactorError> {
        let nodes = neighbours.len();
        let n = 2 * nodes;
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0);
        for nb in neighbours {
            for _ in 0..2 {
                for &k in nb {
                    row_idx.push(2 * k);
                    row_idx.push(2 * k + 1);
                }
                col_ptr.push(row_idx.len());
            }
        }
        let pattern = SymbolicSparseColMat::new_checked(n, n, col_ptr.clone(), None, row_idx.clone());
        // Supernodal whatever faer's flop-ratio test says: at h = 2 µm it picked the simplicial
        // factor, whose column-by-column solves were 45 % of a quasi-static stroke.
        let params = CholeskySymbolicParams { supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL, ..Default::default() };
        let symbolic = factorize_symbolic_cholesky(pattern.as_ref(), Side::Lower, Default::default(), params).map_err(|e| FactorError::Other(format!("{e:?}")))?;
        let factor_len = symbolic.len_val();
        let req = StackReq::any_of(&[symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()), symbolic.solve_in_place_scratch::<f64>(1, Par::Seq)]);
        let scratch = Workspace(MemBuffer::try_new(req).map_err(|e| FactorError::Other(format!("{e:?}")))?);
        let values = vec![0.0; row_idx.len()];
        Ok(Self { n, col_ptr, row_idx, values, symbolic, factor_values: vec![0.0; factor_len], factored: false, scratch, factor_len, factorisations: 0 })
    }

    /// Zeroes the values.
    pub(crate) fn clear(&mut self) {
        self.values.iter_mut().for_each(|v| *v = 0.0);
    }

    /// Index of entry (row, col) in `values`, if in the pattern.
    #[inline]
    fn position(&self, row: usize, col: usize) -> Option<usize> {
        let (a, b) = (self.col_ptr[col], self.col_ptr[col + 1]);
        let rows = &self.row_idx[a..b];
        rows.binary_search(&row).ok().map(|p| a + p)
    }

    /// Where the block of the node pair (k, l) sits in `values`: for each of its two columns
    /// 2l + d, the entry of row 2k (row 2k + 1 follows it), `usize::MAX` if not in the pattern.
    /// The pattern is fixed, so the assembly looks these up once per quad, not once per refactor.
    pub(crate) fn block_slots(&self, k: usize, l: usize) -> [usize; 2] {
        [0, 1].map(|d| self.position(2 * k, 2 * l + d).unwrap_or(usize::MAX))
    }

    /// Adds the 2×2 block `b` (b[e][d]: row dof 2k + e, column dof 2l + d) of the node pair (k, l)
    /// at its `slots` ([`Self::block_slots`]), lower triangle only.
    #[inline]
    pub(crate) fn add_block_at(&mut self, slots: [usize; 2], k: usize, l: usize, b: [[f64; 2]; 2]) {
        for (d, &base) in slots.iter().enumerate() {
            let col = 2 * l + d;
            if base == usize::MAX {
                continue;
            }
            for (e, row) in b.iter().enumerate() {
                if 2 * k + e >= col {
                    self.values[base + e] += row[d];
                }
            }
        }
    }

    /// Sets the diagonal entry of unknown `dof`.
    pub(crate) fn set_diagonal(&mut self, dof: usize, v: f64) {
        if let Some(p) = self.position(dof, dof) {
            self.values[p] = v;
        }
    }

    /// Factors the current values.
    pub(crate) fn factor(&mut self) -> Result<(), FactorError> {
        let pattern = unsafe { faer::sparse::SymbolicSparseColMatRef::new_unchecked(self.n, self.n, &self.col_ptr, None, &self.row_idx) };
        let mat = SparseColMatRef::new(pattern, &self.values);
        self.factored = false;
        self.factorisations += 1;
        let stack = MemStack::new(&mut self.scratch.0);
        match self.symbolic.factorize_numeric_llt(&mut self.factor_values, mat, Side::Lower, Default::default(), Par::Seq, stack, Default::default()) {
            Ok(_) => {
                self.factored = true;
                Ok(())
            }
            Err(faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot { index }) => Err(FactorError::NotPositive { dof: index }),
        }
    }

    /// Whether a factor is held.
    pub(crate) fn has_factor(&self) -> bool {
        self.factored
    }

    /// Solves K y = b in place with the held factor; false when none is held.
    pub(crate) fn solve(&mut self, b: &mut [f64]) -> bool {
        if !self.factored {
            return false;
        }
        let stack = MemStack::new(&mut self.scratch.0);
        LltRef::new(&self.symbolic, &self.factor_values).solve_in_place_with_conj(Conj::No, MatMut::from_column_major_slice_mut(b, self.n, 1), Par::Seq, stack);
        true
    }

    /// Bytes held by the pattern, the values and the factor (estimated from its value count).
    pub(crate) fn memory_bytes(&self) -> usize {
        self.col_ptr.len() * 8 + self.row_idx.len() * 8 + self.values.len() * 8 + self.factor_len * 8
    }

    /// Structural non-zeros of the factor L.
    pub(crate) fn factor_nonzeros(&self) -> usize {
        self.factor_len
    }
}
