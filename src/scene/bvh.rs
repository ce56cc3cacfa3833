//! A bounding volume hierarchy over a mesh's triangles, in f64: binned SAH construction (12
//! bins on the longest centroid axis, leaves of at most 4 triangles), nearest-hit traversal
//! front to back with a stack. Why our own and not the `bvh` crate: that one works on
//! nalgebra points (a dependency that costs more build time than this file), and the scene's
//! rays are f64 (the renderer traces in f64 so that footprints and the reference agree);
//! `tests/all/mesh.rs` holds this against brute force on 10^5 random rays and
//! `benches/scenes.rs` reports its ray throughput.

use glam::DVec3;

/// An axis-aligned box.
#[derive(Clone, Copy, Debug)]
pub(super) struct Aabb {
    pub lo: DVec3,
    pub hi: DVec3,
}

impl Aabb {
    pub(super) const EMPTY: Aabb = Aabb {
        lo: DVec3::splat(f64::INFINITY),
        hi: DVec3::splat(f64::NEG_INFINITY),
    };

    pub(super) fn grow(self, p: DVec3) -> Aabb {
        Aabb {
            lo: self.lo.min(p),
            hi: self.hi.max(p),
        }
    }

    pub(super) fn join(self, b: Aabb) -> Aabb {
        Aabb {
            lo: self.lo.min(b.lo),
            hi: self.hi.max(b.hi),
        }
    }

    fn area(self) -> f64 {
        let e = (self.hi - self.lo).max(DVec3::ZERO);
        2.0 * (e.x * e.y + e.y * e.z + e.z * e.x)
    }

    /// Entry distance of the ray `o + t d` (`inv` = 1 / d) within `(0, t_max)`, or none.
    /// Slab test; a NaN from `0 * inf` (origin on a slab, direction along it) is ignored by
    /// `max`/`min`, which treats that axis as unbounded.
    fn enter(&self, o: DVec3, inv: DVec3, t_max: f64) -> Option<f64> {
        let (t0, t1) = ((self.lo - o) * inv, (self.hi - o) * inv);
        let (near, far) = (t0.min(t1), t0.max(t1));
        let tn = near.x.max(near.y).max(near.z).max(0.0);
        let tf = far.x.min(far.y).min(far.z).min(t_max);
        (tn <= tf).then_some(tn)
    }
}

/// One node: a box and either two children (`count == 0`: `first` is the right child's index,
/// the left follows this node) or `count` triangles from `first` in [`Bvh::order`].
#[derive(Clone, Copy, Debug)]
struct Node {
    bounds: Aabb,
    first: u32,
    count: u32,
}

/// The hierarchy: nodes (the root first) and the triangle order its leaves index.
#[derive(Clone, Debug)]
pub(super) struct Bvh {
    nodes: Vec<Node>,
    /// Triangle indices in leaf order.
    pub order: Vec<u32>,
}

const BINS: usize = 12;
const LEAF: usize = 4;

impl Bvh {
    /// Builds over triangles given by their boxes (every box finite).
    pub(super) fn build(boxes: &[Aabb]) -> Bvh {
        let mut b = Bvh {
            nodes: Vec::with_capacity(2 * boxes.len().max(1)),
            order: (0..boxes.len() as u32).collect(),
        };
        let centroids: Vec<DVec3> = boxes.iter().map(|a| (a.lo + a.hi) * 0.5).collect();
        b.split(boxes, &centroids, 0, boxes.len());
        b
    }

    /// Adds the node of `order[start..end]` and its subtree; returns its index.
    fn split(&mut self, boxes: &[Aabb], cent: &[DVec3], start: usize, end: usize) -> usize {
        let tris = &self.order[start..end];
        let bounds = tris
            .iter()
            .fold(Aabb::EMPTY, |a, &t| a.join(boxes[t as usize]));
        let index = self.nodes.len();
        self.nodes.push(Node {
            bounds,
            first: start as u32,
            count: (end - start) as u32,
        });
        if end - start <= LEAF {
            return index;
        }
        let cb = tris
            .iter()
            .fold(Aabb::EMPTY, |a, &t| a.grow(cent[t as usize]));
        let ext = cb.hi - cb.lo;
        let axis = if ext.x >= ext.y && ext.x >= ext.z {
            0
        } else if ext.y >= ext.z {
            1
        } else {
            2
        };
        if ext[axis] <= 0.0 {
            // Every centroid at one point: no split separates them; a leaf however many.
            return index;
        }
        let bin_of = |t: u32| {
            let f = (cent[t as usize][axis] - cb.lo[axis]) / ext[axis];
            ((f * BINS as f64) as usize).min(BINS - 1)
        };
        let mut bins = [(Aabb::EMPTY, 0usize); BINS];
        for &t in tris {
            let b = &mut bins[bin_of(t)];
            *b = (b.0.join(boxes[t as usize]), b.1 + 1);
        }
        // The SAH cost of splitting after bin i: area-weighted counts of the two sides.
        let mut best = (f64::INFINITY, 0);
        for i in 0..BINS - 1 {
            let side = |r: &[(Aabb, usize)]| {
                r.iter()
                    .fold((Aabb::EMPTY, 0), |(a, n), (b, m)| (a.join(*b), n + m))
            };
            let ((la, ln), (ra, rn)) = (side(&bins[..=i]), side(&bins[i + 1..]));
            if ln == 0 || rn == 0 {
                continue;
            }
            let cost = la.area() * ln as f64 + ra.area() * rn as f64;
            if cost < best.0 {
                best = (cost, i);
            }
        }
        if best.0 >= bounds.area() * (end - start) as f64 && end - start <= 2 * LEAF {
            return index;
        }
        let order = &mut self.order[start..end];
        order.sort_by_key(|&t| bin_of(t) > best.1);
        let mid = start + order.iter().take_while(|&&t| bin_of(t) <= best.1).count();
        self.split(boxes, cent, start, mid);
        let right = self.split(boxes, cent, mid, end);
        self.nodes[index].count = 0;
        self.nodes[index].first = right as u32;
        index
    }

    /// The nearest hit of the ray `o + t d` with `t` in `(0, t_max)`: `hit(triangle, t_max)`
    /// tests one triangle and returns its distance if nearer; the nearest (t, triangle).
    pub(super) fn nearest(
        &self,
        o: DVec3,
        d: DVec3,
        mut hit: impl FnMut(u32, f64) -> Option<f64>,
    ) -> Option<(f64, u32)> {
        let inv = d.recip();
        let mut best: Option<(f64, u32)> = None;
        let t_best = |b: Option<(f64, u32)>| b.map_or(f64::INFINITY, |b| b.0);
        // Nodes still to visit with their entry distances (a tree is at most as deep as it
        // has triangles, so the stack grows on the heap rather than overflow).
        let mut stack: Vec<(u32, f64)> = Vec::with_capacity(64);
        if let Some(t) = self
            .nodes
            .first()
            .and_then(|n| n.bounds.enter(o, inv, f64::INFINITY))
        {
            stack.push((0, t));
        }
        while let Some((node, t_enter)) = stack.pop() {
            if t_enter > t_best(best) {
                continue;
            }
            let n = self.nodes[node as usize];
            if n.count > 0 {
                for &t in &self.order[n.first as usize..(n.first + n.count) as usize] {
                    if let Some(th) = hit(t, t_best(best)) {
                        best = Some((th, t));
                    }
                }
                continue;
            }
            let (l, r) = (node + 1, n.first);
            let tl = self.nodes[l as usize].bounds.enter(o, inv, t_best(best));
            let tr = self.nodes[r as usize].bounds.enter(o, inv, t_best(best));
            // The nearer child on top, visited first.
            match (tl, tr) {
                (Some(a), Some(b)) if a <= b => stack.extend([(r, b), (l, a)]),
                (Some(a), Some(b)) => stack.extend([(l, a), (r, b)]),
                (Some(a), None) => stack.push((l, a)),
                (None, Some(b)) => stack.push((r, b)),
                (None, None) => {}
            }
        }
        best
    }
}
