//! Assembly: matrix slots reserved once, a sparsity pattern built once per
//! topology, values refilled in place every Newton iteration.
//!
//! A component reserves `(row, col)` pairs at setup and receives a
//! [`Slot`] for each. Once every component has reserved, the pattern is
//! sorted into compressed-sparse-column form and every slot is resolved to
//! its position in the value array. Entries that touch the reference node
//! resolve to a trash position past the end, so stamping never branches on
//! the ground node.

/// Names of the reference node (of every domain).
pub const GROUND_NAMES: [&str; 2] = ["0", "gnd"];

/// True for a reference-node name (case-insensitive).
pub fn is_ground(name: &str) -> bool {
    GROUND_NAMES.iter().any(|g| g.eq_ignore_ascii_case(name))
}

/// An unknown of the global system, or the reference node.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Unknown(pub(crate) u32);

impl Unknown {
    /// The reference node `0` of every domain (not an unknown).
    pub const GROUND: Unknown = Unknown(u32::MAX);
    /// True for the reference node.
    #[inline]
    pub fn is_ground(self) -> bool {
        self == Unknown::GROUND
    }
    /// Index in the solution vector, `None` for the reference node.
    #[inline]
    pub fn index(self) -> Option<usize> {
        if self.is_ground() {
            None
        } else {
            Some(self.0 as usize)
        }
    }
    /// The position in a vector that has one trash entry at `n` for ground.
    #[inline]
    pub(crate) fn pos(self, n: usize) -> usize {
        if self.is_ground() {
            n
        } else {
            self.0 as usize
        }
    }
}

/// A reserved matrix entry; resolved to a value position after setup.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Slot(pub(crate) u32);

/// Collects slot reservations, then builds the CSC pattern.
#[derive(Debug, Default)]
pub(crate) struct PatternBuilder {
    entries: Vec<(u32, u32)>, // (col, row); u32::MAX = ground
}

impl PatternBuilder {
    pub fn reserve(&mut self, row: Unknown, col: Unknown) -> Slot {
        let s = Slot(self.entries.len() as u32);
        self.entries.push((col.0, row.0));
        s
    }

    /// Build the pattern for an `n × n` system. Returns it with the slot map.
    pub fn build(self, n: usize) -> Pattern {
        let inside = |&&(c, r): &&(u32, u32)| c != u32::MAX && r != u32::MAX;
        // Rows bucketed by column (a counting sort: columns hold a few
        // entries each), then each column sorted and deduplicated. Every
        // diagonal is present: gmin, pivoting and Matrix Market export all
        // want it, and it costs n entries.
        let mut start = vec![0usize; n + 1];
        for &(c, _) in self.entries.iter().filter(inside) {
            start[c as usize + 1] += 1;
        }
        for j in 0..n {
            start[j + 1] += start[j] + 1;
        }
        let mut fill = start.clone();
        let mut rows = vec![0u32; start[n]];
        for j in 0..n {
            rows[fill[j]] = j as u32;
            fill[j] += 1;
        }
        for &(c, r) in self.entries.iter().filter(inside) {
            rows[fill[c as usize]] = r;
            fill[c as usize] += 1;
        }
        drop(fill);
        let mut col_ptr = vec![0usize; n + 1];
        let mut row_idx = Vec::with_capacity(rows.len());
        for j in 0..n {
            let col = &mut rows[start[j]..start[j + 1]];
            col.sort_unstable();
            let before = row_idx.len();
            for &r in col.iter() {
                let r = r as usize;
                if row_idx.len() == before || row_idx.last() != Some(&r) {
                    row_idx.push(r);
                }
            }
            col_ptr[j + 1] = row_idx.len();
        }
        let nnz = row_idx.len();
        let find = |c: u32, r: u32| -> usize {
            if c == u32::MAX || r == u32::MAX {
                return nnz; // trash
            }
            let (a, b) = (col_ptr[c as usize], col_ptr[c as usize + 1]);
            a + row_idx[a..b]
                .binary_search(&(r as usize))
                .expect("every reserved entry is in the pattern")
        };
        let slot_pos = self.entries.iter().map(|&(c, r)| find(c, r)).collect();
        let diag_pos = (0..n as u32).map(|i| find(i, i)).collect();
        Pattern {
            n,
            col_ptr,
            row_idx,
            slot_pos,
            diag_pos,
        }
    }
}

/// A CSC sparsity pattern with the resolved slot positions.
#[derive(Debug, Clone)]
pub struct Pattern {
    /// Dimension.
    pub n: usize,
    /// Column pointers (length `n+1`).
    pub col_ptr: Vec<usize>,
    /// Row indices, sorted within each column.
    pub row_idx: Vec<usize>,
    pub(crate) slot_pos: Vec<usize>,
    pub(crate) diag_pos: Vec<usize>,
}

impl Pattern {
    /// Number of structural non-zeros.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// Write a matrix with this pattern in Matrix Market coordinate format.
    pub fn write_matrix_market(&self, values: &[f64], out: &mut impl std::io::Write) -> std::io::Result<()> {
        writeln!(out, "%%MatrixMarket matrix coordinate real general")?;
        writeln!(out, "{} {} {}", self.n, self.n, self.nnz())?;
        for j in 0..self.n {
            let (a, b) = (self.col_ptr[j], self.col_ptr[j + 1]);
            for (r, v) in self.row_idx[a..b].iter().zip(&values[a..b]) {
                writeln!(out, "{} {} {:e}", r + 1, j + 1, v)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slots_resolve_to_sorted_positions_and_ground_to_trash() {
        let mut b = PatternBuilder::default();
        let s1 = b.reserve(Unknown(1), Unknown(0));
        let s2 = b.reserve(Unknown(0), Unknown(0));
        let s3 = b.reserve(Unknown::GROUND, Unknown(1));
        let s4 = b.reserve(Unknown(1), Unknown(0)); // duplicate
        let p = b.build(2);
        assert_eq!(p.col_ptr, vec![0, 2, 3]);
        assert_eq!(p.row_idx, vec![0, 1, 1]);
        assert_eq!(p.slot_pos[s1.0 as usize], 1);
        assert_eq!(p.slot_pos[s2.0 as usize], 0);
        assert_eq!(p.slot_pos[s3.0 as usize], 3);
        assert_eq!(p.slot_pos[s4.0 as usize], 1);
        assert_eq!(p.diag_pos, vec![0, 2]);
    }
}
