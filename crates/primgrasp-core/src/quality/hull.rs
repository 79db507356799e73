//! Simplicial 6D convex-hull machinery shared by the quality measures: facets with adjacency,
//! the beneath-beyond insertion of one point, facet planes, and the initial simplex.
//!
//! A [`Hull`] is a closed simplicial surface of facets (6 vertex indices into [`Hull::pts`],
//! outward unit normal, offset) around a fixed interior point, with `neighbors[i]` the facet
//! across the ridge opposite `verts[i]`. All facets are oriented alike: the initial simplex's
//! facets are ordered as its boundary, and a new facet is a removed facet with the new point in
//! place of one vertex, which keeps the orientation. [`Hull::insert`] adds a point `w` that lies
//! beyond a given facet:
//!
//! * **Visible facets** are found by a breadth-first search over the adjacency from that facet.
//!   A facet is visible when `w` exceeds its plane by more than the visibility tolerance `tol`.
//!   A facet that `w` is above by less (`0 < b <= tol`, where exact arithmetic would call it
//!   visible) is kept only if that leaves the ridge to its visible neighbour convex within
//!   `tol` ([`Hull::reflex`]); otherwise it is visible too. Facets that `w` is not above are
//!   kept.
//! * **Horizon.** The ridges between a visible and a kept facet are coned to `w`; the new
//!   facets are linked to the kept facets directly, and to each other through their 4-faces:
//!   each 4-face of the horizon must be shared by exactly two horizon ridges (exact keys of 4
//!   sorted indices in a small epoch-stamped hash table: no sorting, no clearing).
//! * **Planes.** A new facet's plane contains the horizon ridge, so its normal lies in the span
//!   of the two normals at that ridge: with `a = n_v . w - d_v > 0` (visible facet) and
//!   `b = n_k . w - d_k` (kept facet), `n = a n_k - b n_v` is orthogonal to the ridge and to
//!   `w - ridge`. For `b <= 0` it is a positive combination of two planes that support every
//!   vertex, so it supports them too: the surface stays convex by construction, and the kept
//!   facets with `0 < b <= tol` are the only source of (bounded) reflex ridges. This costs a few
//!   dot products instead of a 5x6 null-space solve. The plane is accepted only if it passes
//!   through all six of its vertices within [`PLANE_REL`] of the scale (rounding errors would
//!   otherwise accumulate from parent to child); otherwise it is recomputed from the vertices
//!   alone by pivoted Gaussian elimination (see [`plane_through`]).
//!
//! If the 4-faces do not pair up (the visible region is not a topological ball; this can only
//! happen through rounding in near-degenerate input), the new facets are taken back and the
//! insertion falls back to the global rule of the original algorithm: every facet that sees the
//! point is removed and the ridges that occur an odd number of times among the removed facets
//! are coned to the point, which keeps the surface closed (a cycle modulo 2) whatever the
//! visibility pattern; the adjacency is then rebuilt from scratch and the fast path resumes once
//! every ridge again has exactly two facets.
//!
//! Points that are nearly coplanar with facets at about the scale of `tol` can still bend the
//! surface (the classic failure of floating-point hulls). The callers therefore check their
//! result ([`Hull::locally_convex`], or the epsilon certificate) and retry with a smaller
//! visibility tolerance and then with perturbed input; see the epsilon module, "Robustness".

/// A point of R^6 as a plain array (the hull's working type).
pub(crate) type V6 = [f64; 6];

/// No facet / no point.
pub(crate) const NONE: u32 = u32::MAX;

/// Relative size (against the largest entry) below which a pivot or Gram-Schmidt residual of a
/// facet-hyperplane solve counts as zero, switching to the next, more robust solver. This only
/// guards the linear algebra; the geometric decisions use the support tolerance.
const PIVOT_REL: f64 = 1e-14;

/// A plane obtained by combining the two normals at a horizon ridge is kept only if its six
/// vertices lie within `PLANE_REL * scale` of it; otherwise it is recomputed from the vertices.
pub(crate) const PLANE_REL: f64 = 1e-14;

#[inline]
pub(crate) fn dot(a: &V6, b: &V6) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]
}

#[inline]
pub(crate) fn sub(a: &V6, b: &V6) -> V6 {
    [
        a[0] - b[0],
        a[1] - b[1],
        a[2] - b[2],
        a[3] - b[3],
        a[4] - b[4],
        a[5] - b[5],
    ]
}

/// `u -= (q . u) q`
#[inline]
fn project_out(u: &mut V6, q: &V6) {
    let c = dot(q, u);
    for k in 0..6 {
        u[k] -= c * q[k];
    }
}

#[inline]
pub(crate) fn norm(a: &V6) -> f64 {
    dot(a, a).sqrt()
}

/// A unit vector orthogonal to the orthonormal vectors `basis` (fewer than 6 of them): the
/// coordinate axis with the largest residual, projected twice and normalised.
pub(crate) fn complement(basis: &[V6]) -> V6 {
    let mut best = (0, -1.0);
    for j in 0..6 {
        let r = 1.0 - basis.iter().map(|q| q[j] * q[j]).sum::<f64>();
        if r > best.1 {
            best = (j, r);
        }
    }
    let mut u = [0.0; 6];
    u[best.0] = 1.0;
    for _ in 0..2 {
        for q in basis {
            project_out(&mut u, q);
        }
    }
    let l = norm(&u);
    u.map(|x| x / l)
}

/// Index of the largest value (the first one on ties; 0 for an empty iterator).
pub(crate) fn argmax(it: impl Iterator<Item = f64>) -> usize {
    let mut best = (0, f64::NEG_INFINITY);
    for (i, v) in it.enumerate() {
        if v > best.1 {
            best = (i, v);
        }
    }
    best.0
}

/// Sorts five keys with an optimal 9-comparator network (branch-free min/max).
#[inline]
fn sort5(v: &mut [u64; 5]) {
    const NET: [(usize, usize); 9] = [
        (0, 1),
        (3, 4),
        (2, 4),
        (2, 3),
        (1, 4),
        (0, 3),
        (0, 2),
        (1, 3),
        (1, 2),
    ];
    for (a, b) in NET {
        let (x, y) = (v[a], v[b]);
        v[a] = x.min(y);
        v[b] = x.max(y);
    }
}

/// The start of a hull or of an epsilon search.
pub(crate) enum Start {
    /// Seven affinely independent points (indices).
    Simplex([u32; 7]),
    /// The points lie (numerically) in a hyperplane; a unit normal of it with `n . p <= 0` for
    /// all points (up to the rank tolerance).
    Flat(V6),
}

/// Greedy pivoted choice of seven affinely independent points: the one farthest from the mean,
/// then repeatedly the one farthest from the affine hull of those chosen so far (Gram-Schmidt
/// with pivoting on the residual). `Flat` if at some step every residual is at most `rank_tol`.
pub(crate) fn initial_simplex(pts: &[V6], rank_tol: f64) -> Start {
    if pts.is_empty() {
        return Start::Flat(complement(&[]));
    }
    let n = pts.len() as f64;
    let mut mean = [0.0; 6];
    for p in pts {
        for k in 0..6 {
            mean[k] += p[k] / n;
        }
    }
    let mut chosen = [0_u32; 7];
    let first = argmax(pts.iter().map(|p| norm(&sub(p, &mean))));
    chosen[0] = first as u32;
    let base = pts[first];
    let mut residual: Vec<V6> = pts.iter().map(|p| sub(p, &base)).collect();
    let mut basis: Vec<V6> = Vec::with_capacity(6);
    for slot in chosen.iter_mut().skip(1) {
        let best = argmax(residual.iter().map(norm));
        let len = norm(&residual[best]);
        if len <= rank_tol {
            let mut u = complement(&basis);
            if dot(&u, &base) > 0.0 {
                u = u.map(|x| -x);
            }
            return Start::Flat(u);
        }
        // Re-orthogonalise the pivot against the exact basis before adding it.
        let mut q = sub(&pts[best], &base);
        for _ in 0..2 {
            for b in &basis {
                project_out(&mut q, b);
            }
        }
        let ql = norm(&q);
        let q = q.map(|x| x / ql);
        for r in residual.iter_mut() {
            project_out(r, &q);
        }
        basis.push(q);
        *slot = best as u32;
    }
    Start::Simplex(chosen)
}

/// Unit normal and offset of the hyperplane through the six points `pts[verts]`, oriented so
/// that `interior` is beneath it (`n . interior <= d`).
///
/// The normal is the null vector of the 5x6 matrix of vertex differences: Gaussian elimination
/// with partial pivoting with the coordinate `hint` (where the normal is expected to be large)
/// as the free one, then complete pivoting, then twice-iterated Gram-Schmidt as fallbacks when a
/// pivot is negligible. Pivoted elimination is backward stable, so the plane passes through its
/// six vertices to rounding accuracy even for badly shaped facets. The offset is the mean of the
/// six vertex heights.
pub(crate) fn plane_through(
    pts: &[V6],
    verts: &[u32; 6],
    interior: &V6,
    hint: Option<usize>,
) -> (V6, f64) {
    let base = &pts[verts[0] as usize];
    let mut rows = [[0.0; 6]; 5];
    for (row, &v) in rows.iter_mut().zip(&verts[1..]) {
        *row = sub(&pts[v as usize], base);
    }
    let mut n = hint
        .and_then(|h| null_vector_hint(&rows, h))
        .or_else(|| null_vector_lu(rows))
        .unwrap_or_else(|| null_vector_gs(&rows));
    let mut d = verts
        .iter()
        .map(|&v| dot(&n, &pts[v as usize]))
        .sum::<f64>()
        / 6.0;
    if dot(&n, interior) > d {
        n = n.map(|x| -x);
        d = -d;
    }
    (n, d)
}

/// Unit null vector of the 5x6 matrix `a` by Gaussian elimination with complete pivoting.
/// `None` when a pivot is negligible, i.e. the rows are (numerically) dependent.
fn null_vector_lu(mut a: [V6; 5]) -> Option<V6> {
    let amax = a.iter().flatten().fold(0.0_f64, |m, x| m.max(x.abs()));
    if amax.is_nan() || amax <= 0.0 {
        return None;
    }
    let mut cols = [0_usize, 1, 2, 3, 4, 5];
    for k in 0..5 {
        let (mut pr, mut pc, mut pv) = (k, k, 0.0);
        for (r, row) in a.iter().enumerate().skip(k) {
            for (c, x) in row.iter().enumerate().skip(k) {
                if x.abs() > pv {
                    (pr, pc, pv) = (r, c, x.abs());
                }
            }
        }
        if pv <= PIVOT_REL * amax {
            return None;
        }
        a.swap(k, pr);
        if pc != k {
            for row in a.iter_mut() {
                row.swap(k, pc);
            }
            cols.swap(k, pc);
        }
        let pivot_row = a[k];
        for row in a.iter_mut().skip(k + 1) {
            let f = row[k] / pivot_row[k];
            for c in k + 1..6 {
                row[c] -= f * pivot_row[c];
            }
        }
    }
    // Upper-trapezoidal system U x = 0 with the last (free) permuted coordinate set to 1.
    let mut x = [0.0; 6];
    x[5] = 1.0;
    for k in (0..5).rev() {
        let mut s = a[k][5];
        for c in k + 1..5 {
            s += a[k][c] * x[c];
        }
        x[k] = -s / a[k][k];
    }
    let mut n = [0.0; 6];
    for k in 0..6 {
        n[cols[k]] = x[k];
    }
    let l = norm(&n);
    (l.is_finite() && l > 0.0).then(|| n.map(|v| v / l))
}

/// Unit null vector of the 5x6 matrix `a`, with the coordinate `free` set to 1 before
/// normalising: the remaining 5x5 system is solved by Gaussian elimination with partial (row)
/// pivoting. `None` on a negligible pivot.
fn null_vector_hint(a: &[V6; 5], free: usize) -> Option<V6> {
    let amax = a.iter().flatten().fold(0.0_f64, |m, x| m.max(x.abs()));
    // m = [A without column `free` | -A[:, free]]
    let mut m = [[0.0; 6]; 5];
    for (mr, ar) in m.iter_mut().zip(a) {
        let mut c = 0;
        for (j, &x) in ar.iter().enumerate() {
            if j != free {
                mr[c] = x;
                c += 1;
            }
        }
        mr[5] = -ar[free];
    }
    for k in 0..5 {
        let mut pr = k;
        for r in k + 1..5 {
            if m[r][k].abs() > m[pr][k].abs() {
                pr = r;
            }
        }
        if m[pr][k].abs() <= PIVOT_REL * amax {
            return None;
        }
        m.swap(k, pr);
        let pivot_row = m[k];
        let inv = 1.0 / pivot_row[k];
        for row in m.iter_mut().skip(k + 1) {
            let f = row[k] * inv;
            for c in k + 1..6 {
                row[c] -= f * pivot_row[c];
            }
        }
    }
    let mut y = [0.0; 5];
    for k in (0..5).rev() {
        let mut s = m[k][5];
        for c in k + 1..5 {
            s -= m[k][c] * y[c];
        }
        y[k] = s / m[k][k];
    }
    let mut n = [0.0; 6];
    let mut c = 0;
    for (j, nj) in n.iter_mut().enumerate() {
        if j == free {
            *nj = 1.0;
        } else {
            *nj = y[c];
            c += 1;
        }
    }
    let l = norm(&n);
    (l.is_finite() && l > 0.0).then(|| n.map(|v| v / l))
}

/// Unit vector orthogonal to the rows of `rows` by twice-iterated modified Gram-Schmidt and
/// completion with the best coordinate axis. Works for dependent rows too (any of the normals
/// is returned); the last fallback of [`plane_through`].
fn null_vector_gs(rows: &[V6; 5]) -> V6 {
    let mut basis: [V6; 5] = [[0.0; 6]; 5];
    let mut k = 0;
    for row in rows {
        let mut u = *row;
        let len0 = norm(&u);
        for _ in 0..2 {
            for q in &basis[..k] {
                project_out(&mut u, q);
            }
        }
        let len = norm(&u);
        // A (numerically) dependent difference adds no direction; `complement` then picks one
        // of the remaining normals, which still passes through all six points.
        if len > PIVOT_REL * len0 && len > 0.0 {
            basis[k] = u.map(|x| x / len);
            k += 1;
        }
    }
    complement(&basis[..k])
}

/// `det(m)` of a 6x6 matrix (rows) by Gaussian elimination with partial pivoting.
pub(crate) fn det6(mut m: [V6; 6]) -> f64 {
    let mut det = 1.0;
    for k in 0..6 {
        let mut pr = k;
        for r in k + 1..6 {
            if m[r][k].abs() > m[pr][k].abs() {
                pr = r;
            }
        }
        let p = m[pr][k];
        if p == 0.0 {
            return 0.0;
        }
        if pr != k {
            m.swap(k, pr);
            det = -det;
        }
        det *= p;
        let pivot_row = m[k];
        for row in m.iter_mut().skip(k + 1) {
            let f = row[k] / p;
            for c in k + 1..6 {
                row[c] -= f * pivot_row[c];
            }
        }
    }
    det
}

/// Sorted key of the ridge (5-face) of `verts` opposite slot `skip`.
#[inline]
fn ridge_key(verts: &[u32; 6], skip: usize) -> u128 {
    let mut r = [0_u32; 5];
    let mut k = 0;
    for (m, &v) in verts.iter().enumerate() {
        if m != skip {
            r[k] = v;
            k += 1;
        }
    }
    r.sort_unstable();
    r.iter().fold(0_u128, |key, &v| key << 25 | v as u128)
}

/// A facet: vertex indices, the facets across the ridges opposite each vertex, and its plane
/// `normal . x = offset` (outward unit normal), with the per-facet state of the hull in the
/// same two cache lines (plane and visibility scratch in the first, topology in the second).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(crate) struct Facet {
    // `verts` is ordered: all facets of a hull are oriented alike (replacing one vertex by a new
    // point keeps the orientation), so `det(v_1 - c, ..., v_6 - c)` has one sign on a
    // consistently oriented surface and the signed sum measures the enclosed volume even where
    // rounding folds the surface over itself.
    pub normal: V6,
    pub offset: f64,
    /// Height of the point being inserted above this facet (valid when `mark` is current).
    side: f64,
    pub verts: [u32; 6],
    pub neighbors: [u32; 6],
    /// Insertion epoch in which `side` and `visible` were computed.
    mark: u32,
    /// Incremented whenever the slot is freed, so that stale references can be recognised.
    pub generation: u32,
    /// Whether the slot holds a facet of the current surface.
    pub alive: bool,
    visible: bool,
}

impl Facet {
    fn new(verts: [u32; 6], neighbors: [u32; 6], (normal, offset): (V6, f64)) -> Self {
        Facet {
            normal,
            offset,
            side: 0.0,
            verts,
            neighbors,
            mark: 0,
            generation: 0,
            alive: true,
            visible: false,
        }
    }
}

/// A simplicial polytope with facet adjacency; see the module documentation.
pub(crate) struct Hull {
    /// The points that vertex indices refer to (the hull's owner may append to it).
    pub pts: Vec<V6>,
    /// Facet storage; slots of removed facets are reused (see [`Facet::alive`]).
    pub facets: Vec<Facet>,
    free: Vec<u32>,
    /// A point strictly inside (the centroid of the initial simplex); orients every facet.
    pub interior: V6,
    /// Visibility threshold (absolute; see [`Hull::insert`]).
    vis_tol: f64,
    /// Accepted residual of a combined plane (absolute).
    plane_tol: f64,
    /// Whether `neighbors` is valid (false after a failed rebuild; see module docs).
    adjacency_ok: bool,
    /// Whether the fast local insertion may be used (tests switch it off to exercise the global
    /// fallback on its own).
    pub local: bool,
    /// Facets removed by the last [`Hull::insert`] (their slots are free now).
    pub removed: Vec<u32>,
    /// Facets created by the last [`Hull::insert`].
    pub created: Vec<u32>,
    /// Number of insertions that took the global fallback (for tests and diagnostics).
    pub fallbacks: usize,
    // Scratch state of the visibility search.
    epoch: u32,
    horizon: Vec<(u32, u8)>,
    /// Open-addressing table of 4-faces: (key, code, epoch stamp).
    table: Vec<(u128, u32, u32)>,
}

impl Hull {
    /// The simplex on the seven affinely independent points `pts[simplex]`.
    pub fn new(pts: Vec<V6>, simplex: [u32; 7], vis_tol: f64, scale: f64) -> Self {
        let mut interior = [0.0; 6];
        for &i in &simplex {
            for k in 0..6 {
                interior[k] += pts[i as usize][k] / 7.0;
            }
        }
        let mut hull = Hull {
            pts,
            facets: Vec::with_capacity(256),
            free: Vec::new(),
            interior,
            vis_tol,
            plane_tol: PLANE_REL * scale,
            adjacency_ok: true,
            local: true,
            removed: Vec::new(),
            created: Vec::new(),
            fallbacks: 0,
            epoch: 0,
            horizon: Vec::new(),
            table: Vec::new(),
        };
        // Facet i is opposite simplex vertex i; across the ridge opposite vertex j lies facet j.
        for skip in 0..7 {
            let mut verts = [0_u32; 6];
            let mut neighbors = [0_u32; 6];
            let mut k = 0;
            for (j, &v) in simplex.iter().enumerate() {
                if j != skip {
                    verts[k] = v;
                    neighbors[k] = j as u32;
                    k += 1;
                }
            }
            // The boundary of the simplex is sum (-1)^i facet_i: odd facets get two vertices
            // swapped, so that all facets are oriented alike (see `Facet::verts`).
            if skip % 2 == 1 {
                verts.swap(0, 1);
                neighbors.swap(0, 1);
            }
            let plane = plane_through(&hull.pts, &verts, &interior, None);
            hull.push_facet(Facet::new(verts, neighbors, plane));
        }
        hull.created.extend(0..7);
        hull
    }

    fn push_facet(&mut self, mut f: Facet) -> u32 {
        if let Some(id) = self.free.pop() {
            let slot = &mut self.facets[id as usize];
            f.generation = slot.generation;
            *slot = f;
            id
        } else {
            self.facets.push(f);
            (self.facets.len() - 1) as u32
        }
    }

    fn free_facet(&mut self, id: u32) {
        let f = &mut self.facets[id as usize];
        f.alive = false;
        f.visible = false;
        f.generation = f.generation.wrapping_add(1);
        self.free.push(id);
    }

    /// Whether facet `f` is on the surface and has not been freed since it had generation `gen`.
    #[inline]
    pub fn is_current(&self, f: u32, gen: u32) -> bool {
        let g = &self.facets[f as usize];
        g.alive && g.generation == gen
    }

    /// Height of point `p` above facet `f` (positive: beyond).
    #[inline]
    pub fn height(&self, f: u32, p: &V6) -> f64 {
        let g = &self.facets[f as usize];
        dot(&g.normal, p) - g.offset
    }

    /// Beneath-beyond step: add point `pts[wi]`, which lies beyond facet `seed`. Removes every
    /// facet that sees it (and `seed`) and cones the horizon to it; [`Hull::removed`] and
    /// [`Hull::created`] list the facets removed and created. Returns false if nothing was
    /// created (which cannot happen for a point beyond a facet of a closed surface).
    pub fn insert(&mut self, wi: u32, seed: u32) -> bool {
        self.removed.clear();
        self.created.clear();
        if self.local && self.adjacency_ok && self.insert_local(wi, seed) {
            return true;
        }
        self.fallbacks += 1;
        self.insert_global(wi, seed);
        !self.created.is_empty()
    }

    /// The fast path: visibility by breadth-first search, horizon from the adjacency. Returns
    /// false, changing nothing, if the visible region's boundary is not a closed manifold.
    fn insert_local(&mut self, wi: u32, seed: u32) -> bool {
        let w = self.pts[wi as usize];
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 {
            for f in self.facets.iter_mut() {
                f.mark = 0;
            }
            self.table.iter_mut().for_each(|e| e.2 = 0);
            self.epoch = 1;
        }
        let epoch = self.epoch;
        let h = self.height(seed, &w);
        let sf = &mut self.facets[seed as usize];
        sf.mark = epoch;
        sf.visible = true;
        sf.side = h;
        self.removed.push(seed);
        self.horizon.clear();
        let tol = self.vis_tol;
        let mut i = 0;
        while i < self.removed.len() {
            let f = self.removed[i];
            i += 1;
            for slot in 0..6 {
                let g = self.facets[f as usize].neighbors[slot];
                let gf = &mut self.facets[g as usize];
                if gf.mark != epoch {
                    gf.mark = epoch;
                    gf.side = dot(&gf.normal, &w) - gf.offset;
                    gf.visible = gf.side > tol;
                    if gf.visible {
                        self.removed.push(g);
                        continue;
                    }
                } else if gf.visible {
                    continue;
                }
                // A kept facet that the point is slightly above (0 < side <= tol) must not leave
                // a reflex ridge with the visible facet `f`; if it would, it is visible too.
                if gf.side > 0.0 && self.reflex(f, g) > tol {
                    self.facets[g as usize].visible = true;
                    self.removed.push(g);
                }
            }
        }
        for k in 0..self.removed.len() {
            let f = self.removed[k];
            for slot in 0..6 {
                let g = self.facets[f as usize].neighbors[slot];
                if !self.facets[g as usize].visible {
                    self.horizon.push((f, slot as u8));
                }
            }
        }
        // One new facet per horizon ridge: the visible facet with the point in place of the
        // vertex opposite the ridge (which keeps the orientation), linked to the kept facet.
        let first_new = self.created.len();
        for hi in 0..self.horizon.len() {
            let (f, slot) = self.horizon[hi];
            let fv = self.facets[f as usize];
            let g = fv.neighbors[slot as usize];
            let mut verts = fv.verts;
            verts[slot as usize] = wi;
            let mut neighbors = [NONE; 6];
            neighbors[slot as usize] = g;
            let plane = self.combined_plane(&verts, f, g);
            let id = self.push_facet(Facet::new(verts, neighbors, plane));
            let gn = &mut self.facets[g as usize].neighbors;
            if let Some(x) = gn.iter_mut().find(|x| **x == f) {
                *x = id;
            }
            self.created.push(id);
        }
        if !self.link_new_facets(first_new) {
            self.undo_local(first_new);
            return self.abandon_local();
        }
        for k in 0..self.removed.len() {
            let f = self.removed[k];
            self.free_facet(f);
        }
        true
    }

    /// Links the new facets `created[first_new..]` to each other: the new facets `R1 + w` and
    /// `R2 + w` are neighbours across `Q + w` when the horizon ridges `R1` and `R2` share the
    /// 4-face `Q`. Each 4-face (its 4 sorted indices, one exact `u128` key) goes through a small
    /// open-addressing table stamped with the insertion epoch (no clearing, no sorting). False
    /// unless every 4-face occurs exactly twice (a visible region that is not a ball).
    fn link_new_facets(&mut self, first_new: usize) -> bool {
        let m = self.created.len() - first_new;
        let need = (16 * m).next_power_of_two().max(64);
        if self.table.len() < need {
            self.table = vec![(0, 0, 0); need];
        }
        let mask = self.table.len() - 1;
        let bits = self.table.len().trailing_zeros();
        let epoch = self.epoch;
        let mut pairs = 0;
        for ci in 0..m {
            let b = self.created[first_new + ci];
            let wslot = self.horizon[ci].1 as usize;
            // The ridge's vertices with their slots (index << 3 | slot), sorted by index.
            let v = self.facets[b as usize].verts;
            let mut r = [0_u64; 5];
            let mut k = 0;
            for (slot, &x) in v.iter().enumerate() {
                if slot != wslot {
                    r[k] = (x as u64) << 3 | slot as u64;
                    k += 1;
                }
            }
            sort5(&mut r);
            for j in 0..5 {
                let mut key = 0_u128;
                for (k, &x) in r.iter().enumerate() {
                    if k != j {
                        key = key << 32 | (x >> 3) as u128;
                    }
                }
                let code = (ci as u32) << 3 | (r[j] & 7) as u32;
                let h = ((key as u64) ^ ((key >> 64) as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15))
                    .wrapping_mul(0xD6E8_FEB8_6659_FD93);
                let mut idx = (h >> (64 - bits)) as usize;
                loop {
                    let e = &mut self.table[idx];
                    if e.2 != epoch {
                        *e = (key, code, epoch);
                        break;
                    }
                    if e.0 == key {
                        if e.1 == NONE {
                            return false; // a third horizon ridge on this 4-face
                        }
                        let other = e.1;
                        e.1 = NONE;
                        let a = self.created[first_new + (other >> 3) as usize];
                        self.facets[a as usize].neighbors[(other & 7) as usize] = b;
                        self.facets[b as usize].neighbors[(code & 7) as usize] = a;
                        pairs += 1;
                        break;
                    }
                    idx = (idx + 1) & mask;
                }
            }
        }
        2 * pairs == 5 * m
    }

    /// Removes the new facets `created[first_new..]` again, restoring the links they replaced.
    fn undo_local(&mut self, first_new: usize) {
        for ci in (first_new..self.created.len()).rev() {
            let nid = self.created[ci];
            let (f, slot) = self.horizon[ci - first_new];
            let g = self.facets[nid as usize].neighbors[slot as usize];
            if let Some(x) = self.facets[g as usize]
                .neighbors
                .iter_mut()
                .find(|x| **x == nid)
            {
                *x = f;
            }
            self.free_facet(nid);
        }
        self.created.truncate(first_new);
    }

    fn abandon_local(&mut self) -> bool {
        for k in 0..self.removed.len() {
            let f = self.removed[k] as usize;
            self.facets[f].visible = false;
        }
        self.removed.clear();
        false
    }

    /// How far the vertex of the kept facet `k` opposite its ridge with the visible facet `v`
    /// would lie above the new facet through that ridge and the point being inserted (the
    /// combined plane of [`Hull::combined_plane`]): positive for a reflex ridge, which happens
    /// only when the point is above `k` too.
    fn reflex(&self, v: u32, k: u32) -> f64 {
        let (fv, fk) = (&self.facets[v as usize], &self.facets[k as usize]);
        let Some(s) = fk.neighbors.iter().position(|&x| x == v) else {
            return f64::INFINITY;
        };
        let x = &self.pts[fk.verts[s] as usize];
        let (a, b) = (fv.side, fk.side);
        let n: V6 = std::array::from_fn(|c| a * fk.normal[c] - b * fv.normal[c]);
        let len = norm(&n);
        if len.is_nan() || len == 0.0 {
            return f64::INFINITY;
        }
        b * (fv.offset - dot(&fv.normal, x)) / len
    }

    /// Plane of the new facet `verts = [w, ridge]` from the visible facet `v` and the kept facet
    /// `k` at the ridge (module docs); falls back to [`plane_through`] when the combination does
    /// not pass through the six vertices within the plane tolerance.
    fn combined_plane(&self, verts: &[u32; 6], v: u32, k: u32) -> (V6, f64) {
        let (fv, fk) = (&self.facets[v as usize], &self.facets[k as usize]);
        let (a, b) = (fv.side, fk.side);
        let n: V6 = std::array::from_fn(|c| a * fk.normal[c] - b * fv.normal[c]);
        let len = norm(&n);
        if len.is_finite() && len > 0.0 {
            let n = n.map(|x| x / len);
            let h: [f64; 6] = std::array::from_fn(|m| dot(&n, &self.pts[verts[m] as usize]));
            let d = h.iter().sum::<f64>() / 6.0;
            let res = h.iter().fold(0.0_f64, |r, x| r.max((x - d).abs()));
            if res <= self.plane_tol && dot(&n, &self.interior) < d {
                return (n, d);
            }
        }
        let hint = argmax(fv.normal.iter().map(|x| x.abs()));
        plane_through(&self.pts, verts, &self.interior, Some(hint))
    }

    /// The robust path: remove every facet that sees the point, cone the ridges that occur an
    /// odd number of times among them, then rebuild the adjacency.
    fn insert_global(&mut self, wi: u32, seed: u32) {
        let w = self.pts[wi as usize];
        self.removed.clear();
        for f in 0..self.facets.len() as u32 {
            if self.facets[f as usize].alive && (f == seed || self.height(f, &w) > self.vis_tol) {
                self.removed.push(f);
            }
        }
        // (ridge key, removed facet, slot opposite the ridge)
        let mut ridges: Vec<(u128, u32, u8)> = Vec::with_capacity(self.removed.len() * 6);
        for &f in &self.removed {
            let g = &self.facets[f as usize];
            for skip in 0..6 {
                ridges.push((ridge_key(&g.verts, skip), f, skip as u8));
            }
        }
        ridges.sort_unstable();
        let mut new_facets = Vec::new();
        let mut j = 0;
        while j < ridges.len() {
            let mut e = j + 1;
            while e < ridges.len() && ridges[e].0 == ridges[j].0 {
                e += 1;
            }
            if (e - j) % 2 == 1 {
                // As in the local path: the removed facet with the point in place of the vertex
                // opposite the ridge.
                let (_, f, slot) = ridges[j];
                let g = &self.facets[f as usize];
                let mut verts = g.verts;
                verts[slot as usize] = wi;
                let hint = Some(argmax(g.normal.iter().map(|x| x.abs())));
                let plane = plane_through(&self.pts, &verts, &self.interior, hint);
                new_facets.push(Facet::new(verts, [NONE; 6], plane));
            }
            j = e;
        }
        for k in 0..self.removed.len() {
            let f = self.removed[k];
            self.free_facet(f);
        }
        for f in new_facets {
            let id = self.push_facet(f);
            self.created.push(id);
        }
        if self.local {
            self.rebuild_adjacency();
        }
    }

    /// Recomputes every facet's neighbours from the ridges; `adjacency_ok` says whether every
    /// ridge is shared by exactly two facets.
    fn rebuild_adjacency(&mut self) {
        let mut ridges: Vec<(u128, u32)> = Vec::new();
        for f in 0..self.facets.len() {
            if self.facets[f].alive {
                for skip in 0..6 {
                    ridges.push((
                        ridge_key(&self.facets[f].verts, skip),
                        (f * 6 + skip) as u32,
                    ));
                }
            }
        }
        ridges.sort_unstable();
        let n = ridges.len();
        let mut ok = n % 2 == 0;
        for t in (0..n.saturating_sub(1)).step_by(2) {
            let (ka, a) = ridges[t];
            let (kb, b) = ridges[t + 1];
            if ka != kb || (t + 2 < n && ridges[t + 2].0 == ka) {
                ok = false;
                break;
            }
            let (fa, sa) = (a as usize / 6, a as usize % 6);
            let (fb, sb) = (b as usize / 6, b as usize % 6);
            self.facets[fa].neighbors[sa] = fb as u32;
            self.facets[fb].neighbors[sb] = fa as u32;
        }
        self.adjacency_ok = ok;
    }

    /// Whether every ridge is convex within `tol`: for each facet, the vertex of each neighbour
    /// opposite their common ridge is at most `tol` above it. False when the adjacency is not
    /// valid (after a failed rebuild). A closed surface that is locally convex everywhere bounds
    /// a convex polytope, so this detects a surface bent by rounding in `O(facets)`.
    pub fn locally_convex(&self, tol: f64) -> bool {
        if !self.adjacency_ok {
            return false;
        }
        self.alive_facets().all(|f| {
            let ff = &self.facets[f as usize];
            ff.neighbors.iter().all(|&g| {
                let gf = &self.facets[g as usize];
                match gf.neighbors.iter().position(|&x| x == f) {
                    Some(s) => self.height(f, &self.pts[gf.verts[s] as usize]) <= tol,
                    None => false,
                }
            })
        })
    }

    /// Ids of the facets of the current surface.
    pub fn alive_facets(&self) -> impl Iterator<Item = u32> + '_ {
        (0..self.facets.len() as u32).filter(|&f| self.facets[f as usize].alive)
    }
}
