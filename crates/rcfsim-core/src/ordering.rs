//! Fill-reducing orders besides faer's COLAMD.
//!
//! [`nested_dissection`] splits the graph recursively by a middle level of a
//! breadth-first search from a pseudo-peripheral vertex (George's level-set
//! dissection), ordering the two halves first and the separator last. Its
//! elimination tree is shallow (log₂ n deep on a ladder, where a
//! minimum-degree order makes one chain of n columns), so the serial
//! dependency through the triangular solves is short and the processor
//! overlaps their work. The sparse LU tries it beside COLAMD and keeps the
//! one that serves better (see `linsolve`).

use crate::matrix::Pattern;

/// A nested-dissection order of the symmetrised graph of `p`: position `k`
/// of the result holds the column eliminated `k`-th.
pub fn nested_dissection(p: &Pattern) -> Vec<usize> {
    let n = p.n;
    // The symmetrised graph without self loops, in compressed rows:
    // the neighbours of `v` are `adj[start[v]..start[v + 1]]`.
    let mut start = vec![0usize; n + 1];
    for j in 0..n {
        for &i in &p.row_idx[p.col_ptr[j]..p.col_ptr[j + 1]] {
            if i != j {
                start[i + 1] += 1;
                start[j + 1] += 1;
            }
        }
    }
    for v in 0..n {
        start[v + 1] += start[v];
    }
    let mut fill = start.clone();
    let mut adj = vec![0u32; start[n]];
    for j in 0..n {
        for &i in &p.row_idx[p.col_ptr[j]..p.col_ptr[j + 1]] {
            if i != j {
                adj[fill[i]] = j as u32;
                fill[i] += 1;
                adj[fill[j]] = i as u32;
                fill[j] += 1;
            }
        }
    }
    // Sorted and without repeats, compacted in place.
    let mut kept = 0;
    for v in 0..n {
        let (a, b) = (start[v], start[v + 1]);
        adj[a..b].sort_unstable();
        start[v] = kept;
        let mut last = None;
        for k in a..b {
            if last != Some(adj[k]) {
                last = Some(adj[k]);
                adj[kept] = adj[k];
                kept += 1;
            }
        }
    }
    start[n] = kept;
    adj.truncate(kept);
    let neighbours = |v: usize| adj[start[v]..start[v + 1]].iter().map(|&w| w as usize);
    const NONE: usize = usize::MAX;
    let mut part = vec![NONE; n];
    let mut level = vec![NONE; n];
    let mut next_part = 0usize;
    enum Job {
        Split(Vec<usize>),
        Emit(Vec<usize>),
    }
    // Connected components are the first parts.
    let mut jobs: Vec<Job> = Vec::new();
    for s0 in 0..n {
        if part[s0] != NONE {
            continue;
        }
        let id = next_part;
        next_part += 1;
        part[s0] = id;
        let mut comp = vec![s0];
        let mut k = 0;
        while k < comp.len() {
            let v = comp[k];
            k += 1;
            for w in neighbours(v) {
                if part[w] == NONE {
                    part[w] = id;
                    comp.push(w);
                }
            }
        }
        jobs.push(Job::Split(comp));
    }
    jobs.reverse();
    let mut order = Vec::with_capacity(n);
    // Breadth-first levels within part `id` from `start`.
    let bfs = |start: usize, id: usize, part: &[usize], level: &mut [usize], verts: &[usize]| -> Vec<usize> {
        for &v in verts {
            level[v] = NONE;
        }
        let mut q = vec![start];
        level[start] = 0;
        let mut k = 0;
        while k < q.len() {
            let v = q[k];
            k += 1;
            for w in neighbours(v) {
                if part[w] == id && level[w] == NONE {
                    level[w] = level[v] + 1;
                    q.push(w);
                }
            }
        }
        q
    };
    while let Some(job) = jobs.pop() {
        let verts = match job {
            Job::Emit(v) => {
                order.extend(v);
                continue;
            }
            Job::Split(v) => v,
        };
        if verts.len() <= 8 {
            order.extend(verts);
            continue;
        }
        let id = part[verts[0]];
        let q = bfs(verts[0], id, &part, &mut level, &verts);
        if q.len() < verts.len() {
            // A half need not be connected: split it into its pieces.
            let piece_id = next_part;
            next_part += 1;
            let rest: Vec<usize> = verts.iter().copied().filter(|&v| level[v] == NONE).collect();
            for &v in &rest {
                part[v] = piece_id;
            }
            jobs.push(Job::Split(rest));
            let reached = q.clone();
            jobs.push(Job::Split(reached));
            continue;
        }
        let far = *q.last().expect("a part is never empty");
        let q = bfs(far, id, &part, &mut level, &verts);
        let depth = level[*q.last().expect("non-empty")];
        if depth < 2 {
            order.extend(q);
            continue;
        }
        // The level before which half the vertices lie.
        let mut counts = vec![0usize; depth + 1];
        for &v in &q {
            counts[level[v]] += 1;
        }
        let (mut acc, mut mid) = (0usize, depth / 2);
        for (l, c) in counts.iter().enumerate() {
            if acc + c > q.len() / 2 {
                mid = l;
                break;
            }
            acc += c;
        }
        let mid = mid.clamp(1, depth - 1);
        let (a_id, b_id) = (next_part, next_part + 1);
        next_part += 2;
        let (mut a, mut b, mut sep) = (Vec::new(), Vec::new(), Vec::new());
        for &v in &q {
            match level[v].cmp(&mid) {
                std::cmp::Ordering::Less => {
                    part[v] = a_id;
                    a.push(v);
                }
                std::cmp::Ordering::Greater => {
                    part[v] = b_id;
                    b.push(v);
                }
                std::cmp::Ordering::Equal => {
                    part[v] = NONE - 1;
                    sep.push(v);
                }
            }
        }
        jobs.push(Job::Emit(sep));
        jobs.push(Job::Split(b));
        jobs.push(Job::Split(a));
    }
    assert_eq!(order.len(), n, "nested dissection orders every vertex once");
    order
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::matrix::{PatternBuilder, Unknown};

    #[test]
    fn grids_and_disconnected_graphs_are_ordered_completely() {
        for (w, h) in [(32, 32), (7, 50), (100, 3)] {
            let mut b = PatternBuilder::default();
            let id = |i: usize, j: usize| Unknown((i * h + j) as u32);
            for i in 0..w {
                for j in 0..h {
                    if i + 1 < w {
                        b.reserve(id(i, j), id(i + 1, j));
                    }
                    if j + 1 < h {
                        b.reserve(id(i, j), id(i, j + 1));
                    }
                }
            }
            // Plus an isolated pair and a lone vertex.
            let n = w * h + 3;
            b.reserve(Unknown((w * h) as u32), Unknown((w * h + 1) as u32));
            let p = b.build(n);
            let mut o = nested_dissection(&p);
            o.sort_unstable();
            assert_eq!(o, (0..n).collect::<Vec<_>>(), "{w}x{h}");
        }
    }

    #[test]
    fn a_path_is_split_in_the_middle_and_every_vertex_ordered_once() {
        let n = 100;
        let mut b = PatternBuilder::default();
        for i in 0..n - 1 {
            b.reserve(Unknown(i as u32), Unknown(i as u32 + 1));
            b.reserve(Unknown(i as u32 + 1), Unknown(i as u32));
        }
        let p = b.build(n);
        let o = nested_dissection(&p);
        let mut seen = o.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..n).collect::<Vec<_>>());
        // The last vertex eliminated is the top separator, near the middle.
        let last = *o.last().unwrap();
        assert!((40..60).contains(&last), "top separator {last}");
    }
}
