//! LRU cache of kernel-matrix columns for the SMO solver.
//!
//! Written by hand after libsvm's `Cache` (Chang & Lin): each column is kept
//! as a prefix of the (permuted) training order, columns are evicted least
//! recently used first once the budget (in `f64` entries) is spent, and
//! shrinking's index swaps are mirrored into every cached column.

/// Column cache with an intrusive doubly-linked LRU list; node `l` is the
/// list head (sentinel).
#[derive(Debug)]
pub(crate) struct ColumnCache {
    cols: Vec<Vec<f64>>,
    prev: Vec<usize>,
    next: Vec<usize>,
    /// Unspent budget, in `f64` entries.
    free: usize,
    l: usize,
}

impl ColumnCache {
    /// A cache for `l` columns with a budget of `budget` `f64` entries
    /// (raised to at least two full columns).
    pub(crate) fn new(l: usize, budget: usize) -> Self {
        let mut prev = vec![usize::MAX; l + 1];
        let mut next = vec![usize::MAX; l + 1];
        prev[l] = l;
        next[l] = l;
        ColumnCache {
            cols: vec![Vec::new(); l],
            prev,
            next,
            free: budget.max(2 * l),
            l,
        }
    }

    fn lru_delete(&mut self, h: usize) {
        let (p, n) = (self.prev[h], self.next[h]);
        self.next[p] = n;
        self.prev[n] = p;
    }

    fn lru_insert(&mut self, h: usize) {
        // Insert before the head: most recently used at the tail.
        let l = self.l;
        self.next[h] = l;
        self.prev[h] = self.prev[l];
        let p = self.prev[l];
        self.next[p] = h;
        self.prev[l] = h;
    }

    /// The cached column `idx`, grown to at least `len` entries. Returns the
    /// index from which the caller must fill the entries (`len` when the
    /// column was already complete) and the column prefix of length `len`.
    pub(crate) fn get(&mut self, idx: usize, len: usize) -> (usize, &mut [f64]) {
        let h_len = self.cols[idx].len();
        if h_len > 0 {
            self.lru_delete(idx);
        }
        if len > h_len {
            let more = len - h_len;
            while self.free < more {
                let old = self.next[self.l];
                debug_assert_ne!(old, self.l, "cache budget below one column");
                self.lru_delete(old);
                self.free += self.cols[old].len();
                self.cols[old] = Vec::new();
            }
            self.cols[idx].resize(len, 0.0);
            self.free -= more;
        }
        self.lru_insert(idx);
        (h_len.min(len), &mut self.cols[idx][..len])
    }

    /// Mirrors the swap of training indices `i` and `j`.
    pub(crate) fn swap_index(&mut self, i: usize, j: usize) {
        if i == j {
            return;
        }
        let (ci, cj) = (!self.cols[i].is_empty(), !self.cols[j].is_empty());
        if ci {
            self.lru_delete(i);
        }
        if cj {
            self.lru_delete(j);
        }
        self.cols.swap(i, j);
        if cj {
            self.lru_insert(i);
        }
        if ci {
            self.lru_insert(j);
        }
        let (i, j) = if i < j { (i, j) } else { (j, i) };
        let mut h = self.next[self.l];
        while h != self.l {
            let nh = self.next[h];
            let len = self.cols[h].len();
            if len > i {
                if len > j {
                    self.cols[h].swap(i, j);
                } else {
                    // The column holds i but not j: drop it.
                    self.lru_delete(h);
                    self.free += len;
                    self.cols[h] = Vec::new();
                }
            }
            h = nh;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn evicts_least_recently_used() {
        let mut c = ColumnCache::new(4, 8); // two full columns
        let (s, col) = c.get(0, 4);
        assert_eq!(s, 0);
        col.fill(1.0);
        let (s, col) = c.get(1, 4);
        assert_eq!(s, 0);
        col.fill(2.0);
        // Touch 0, then 2 evicts 1.
        assert_eq!(c.get(0, 4).0, 4);
        assert_eq!(c.get(2, 4).0, 0);
        assert_eq!(c.get(0, 4).0, 4);
        assert_eq!(c.get(1, 4).0, 0);
    }

    #[test]
    fn swap_keeps_columns_consistent() {
        let mut c = ColumnCache::new(3, 9);
        let (_, col) = c.get(0, 3);
        col.copy_from_slice(&[0.0, 1.0, 2.0]);
        c.swap_index(0, 2);
        let (s, col) = c.get(2, 3);
        assert_eq!(s, 3);
        assert_eq!(col, &[2.0, 1.0, 0.0]);
    }
}
