//! Spans: the intervals of a ray's line that lie inside a solid, the currency of CSG
//! ([`super::Csg`]). A solid's spans along the line q(t) = origin + direction t are the sorted,
//! disjoint intervals [enter, exit] where q(t) is inside it; each end is a [`Boundary`] that
//! remembers which leaf of the CSG tree made it and the local coordinates that leaf's `surface`
//! needs. Union, intersection and difference of two solids are the same operations on their
//! span lists, each a single merge in O(n + m) ([`Spans::union`], [`Spans::intersection`],
//! [`Spans::difference`]).
//!
//! Conventions:
//! - Ends may be infinite (a half-space or a hyperboloid contains half-lines); an infinite end is
//!   never a hit, since hits need t strictly inside the ray's finite-or-infinite range.
//! - The sets are regularised, as CSG solids should be: spans of zero length (a ray tangent to a
//!   sphere, two boxes that only share a face) are dropped, and spans that touch are merged (two
//!   boxes sharing a face have no wall between them).
//! - Only spans that overlap the ray's range [t_min, t_max] are kept ([`Spans::begin`] sets that
//!   window): the operations are pointwise in t, so the others cannot change the result inside the
//!   range. A kept span is complete (a ray starting inside a sphere gets the entry behind it).
//! - No allocation: at most [`MAX_SPANS`] spans are kept. On overflow the list stays exact before
//!   a [`Spans::horizon`] (the entry of the first span that did not fit) and nothing beyond it is
//!   trusted: [`Spans::first_boundary`] reports no hit there. The operations carry the smaller
//!   horizon of their inputs. Overflow needs more than 16 separate pieces of one node along one
//!   ray inside its range (a row of 17 unioned spheres seen end-on); hits past it are lost.

use super::{InfiniteCylinder, LocalHit};
use crate::geometry::Ray;
use std::mem::MaybeUninit;

/// How many spans a list holds.
pub const MAX_SPANS: usize = 16;

/// One end of a span: where the line enters or leaves a solid, and what the leaf that made it
/// needs to compute its surface there.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Boundary {
    /// Distance along the ray; may be -inf (entry) or +inf (exit).
    pub t: f32,
    /// The CSG leaf whose surface this is.
    pub leaf: u32,
    /// [`LocalHit::part`] for the leaf's `surface` (the triangle of a mesh, the region of a clip).
    pub part: u32,
    /// [`LocalHit::u`] and [`LocalHit::v`] for the leaf's `surface`.
    pub u: f32,
    pub v: f32,
}

impl Boundary {
    #[inline(always)]
    pub fn new(t: f32, leaf: u32, u: f32, v: f32) -> Self {
        Boundary {
            t,
            leaf,
            part: 0,
            u,
            v,
        }
    }

    /// A boundary that needs only its distance (sphere, quadric, plane).
    #[inline(always)]
    pub fn at(t: f32, leaf: u32) -> Self {
        Boundary::new(t, leaf, 0.0, 0.0)
    }

    #[inline(always)]
    pub fn with_part(self, part: u32) -> Self {
        Boundary { part, ..self }
    }

    /// What the leaf's `surface` takes.
    #[inline(always)]
    pub fn local_hit(&self) -> LocalHit {
        LocalHit {
            t: self.t,
            u: self.u,
            v: self.v,
            part: self.part,
        }
    }
}

/// The closed interval [enter.t, exit.t] of the line inside a solid, enter.t < exit.t.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Span {
    pub enter: Boundary,
    pub exit: Boundary,
}

/// A sorted list of disjoint, non-touching spans of one ray's line (see the module docs).
#[derive(Clone)]
pub struct Spans {
    /// `items[..len]` are initialised; the rest is not (an evaluation makes several lists per
    /// ray, and filling 16 spans it never reads cost more than the set operations).
    len: usize,
    /// The list is exact for t < horizon (infinite unless it overflowed).
    horizon: f32,
    /// Spans entirely outside [window_min, window_max] are not kept.
    window_min: f32,
    window_max: f32,
    items: [MaybeUninit<Span>; MAX_SPANS],
}

impl std::fmt::Debug for Spans {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Spans")
            .field("spans", &self.as_slice())
            .field("horizon", &self.horizon)
            .finish()
    }
}

impl Default for Spans {
    fn default() -> Self {
        Spans::new()
    }
}

impl Spans {
    /// Empty, keeping spans anywhere on the line.
    pub fn new() -> Self {
        Spans {
            len: 0,
            horizon: f32::INFINITY,
            window_min: f32::NEG_INFINITY,
            window_max: f32::INFINITY,
            items: [MaybeUninit::uninit(); MAX_SPANS],
        }
    }

    /// Empties the list and keeps only spans that overlap the ray's range from now on.
    #[inline]
    pub fn begin(&mut self, ray: &Ray) {
        self.begin_window(ray.t_min, ray.t_max);
    }

    #[inline]
    pub fn begin_window(&mut self, t_min: f32, t_max: f32) {
        self.len = 0;
        self.horizon = f32::INFINITY;
        self.window_min = t_min;
        self.window_max = t_max;
    }

    /// Empties the list, keeping its window.
    #[inline]
    pub fn clear(&mut self) {
        self.len = 0;
        self.horizon = f32::INFINITY;
    }

    #[inline(always)]
    pub fn as_slice(&self) -> &[Span] {
        // SAFETY: items[..len] are initialised (every write of len follows writes of the items
        // below it), and MaybeUninit<Span> has the layout of Span.
        unsafe { std::slice::from_raw_parts(self.items.as_ptr().cast::<Span>(), self.len) }
    }

    #[inline(always)]
    fn as_mut_slice(&mut self) -> &mut [Span] {
        // SAFETY: as in `as_slice`.
        unsafe { std::slice::from_raw_parts_mut(self.items.as_mut_ptr().cast::<Span>(), self.len) }
    }

    #[inline(always)]
    pub fn len(&self) -> usize {
        self.len
    }

    #[inline(always)]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The list is exact for t below this (+inf unless spans were dropped for lack of room).
    #[inline(always)]
    pub fn horizon(&self) -> f32 {
        self.horizon
    }

    /// Appends [enter, exit]. Spans must come in ascending order; an empty, zero-length or NaN span
    /// is ignored, one that touches or overlaps the last is merged into it, one outside the window
    /// or past the horizon is dropped, and one that does not fit sets the horizon.
    #[inline]
    pub fn push(&mut self, enter: Boundary, exit: Boundary) {
        if !(enter.t < exit.t)
            || exit.t < self.window_min
            || enter.t > self.window_max
            || enter.t >= self.horizon
        {
            return;
        }
        if let Some(last) = self.as_mut_slice().last_mut() {
            debug_assert!(enter.t >= last.enter.t, "spans pushed out of order");
            if enter.t <= last.exit.t {
                if exit.t > last.exit.t {
                    last.exit = exit;
                }
                return;
            }
        }
        if self.len == MAX_SPANS {
            self.horizon = enter.t;
            return;
        }
        self.items[self.len] = MaybeUninit::new(Span { enter, exit });
        self.len += 1;
    }

    /// Is t inside one of the spans (ends included)?
    pub fn contains(&self, t: f32) -> bool {
        self.as_slice()
            .iter()
            .any(|s| s.enter.t <= t && t <= s.exit.t)
    }

    /// The first boundary with t strictly inside (t_min, t_max), and whether it is an exit; None
    /// when there is none before the horizon.
    #[inline]
    pub fn first_boundary(&self, t_min: f32, t_max: f32) -> Option<(Boundary, bool)> {
        for span in self.as_slice() {
            for (boundary, exit) in [(span.enter, false), (span.exit, true)] {
                if boundary.t > t_min {
                    return (boundary.t < t_max && boundary.t < self.horizon)
                        .then_some((boundary, exit));
                }
            }
        }
        None
    }

    /// Labels every boundary as made by `leaf`, moving the old leaf into `part` (a CSG used as a
    /// leaf of another: its `surface` needs to know which of its own leaves was hit).
    pub fn relabel(&mut self, leaf: u32) {
        for span in self.as_mut_slice() {
            for boundary in [&mut span.enter, &mut span.exit] {
                boundary.part = boundary.leaf;
                boundary.leaf = leaf;
            }
        }
    }

    /// Distrusts the list from `t` on (a producer that could not look past it), dropping the spans
    /// that start there or later.
    pub fn limit_horizon(&mut self, t: f32) {
        self.horizon = self.horizon.min(t);
        while let Some(last) = self.as_slice().last() {
            if last.enter.t < self.horizon {
                break;
            }
            self.len -= 1;
        }
    }

    /// Replaces every boundary's `part` by `renumber(part)`.
    pub fn renumber_parts(&mut self, renumber: impl Fn(u32) -> u32) {
        for span in self.as_mut_slice() {
            span.enter.part = renumber(span.enter.part);
            span.exit.part = renumber(span.exit.part);
        }
    }

    /// Divides every distance by `length` (spans computed in an object space whose distances are
    /// `length` times the world's) and sets the window to the world ray's range.
    pub fn divide_distances(&mut self, length: f32, ray: &Ray) {
        for span in self.as_mut_slice() {
            span.enter.t /= length;
            span.exit.t /= length;
        }
        self.horizon /= length;
        self.window_min = ray.t_min;
        self.window_max = ray.t_max;
    }

    /// Intersects every span with the single interval [enter, exit], in place: the spans of a
    /// solid clipped by a convex region.
    pub fn clip_to(&mut self, enter: Boundary, exit: Boundary) {
        let mut kept = 0;
        for k in 0..self.len {
            let mut span = self.as_slice()[k];
            if enter.t > span.enter.t {
                span.enter = enter;
            }
            if exit.t < span.exit.t {
                span.exit = exit;
            }
            // Clipping keeps the order and cannot make spans touch; drop the emptied ones.
            if span.enter.t < span.exit.t {
                self.as_mut_slice()[kept] = span;
                kept += 1;
            }
        }
        self.len = kept;
    }

    /// `out` = a ∪ b.
    pub fn union(a: &Spans, b: &Spans, out: &mut Spans) {
        Self::combine(a, b, out, |in_a, in_b| in_a || in_b);
    }

    /// `out` = a ∩ b.
    pub fn intersection(a: &Spans, b: &Spans, out: &mut Spans) {
        Self::combine(a, b, out, |in_a, in_b| in_a && in_b);
    }

    /// `out` = a − b.
    pub fn difference(a: &Spans, b: &Spans, out: &mut Spans) {
        Self::combine(a, b, out, |in_a, in_b| in_a && !in_b);
    }

    /// Copies `other` into self (only the used part of the array).
    #[inline]
    pub fn copy_from(&mut self, other: &Spans) {
        self.len = other.len;
        self.horizon = other.horizon;
        self.window_min = other.window_min;
        self.window_max = other.window_max;
        self.items[..other.len].copy_from_slice(&other.items[..other.len]);
    }

    /// The boundary k of the list, enters at even k and exits at odd k.
    #[inline(always)]
    fn boundary(&self, k: usize) -> Boundary {
        let span = &self.as_slice()[k / 2];
        if k.is_multiple_of(2) {
            span.enter
        } else {
            span.exit
        }
    }

    /// One merge of the two lists' boundaries in order, tracking inside-a and inside-b: a span of
    /// the result starts where `keep` turns true and ends where it turns false. At equal distances
    /// the order does not matter: the in-between states only make zero-length or touching spans,
    /// which `push` drops or merges. `keep(false, false)` must be false.
    #[inline]
    fn combine(a: &Spans, b: &Spans, out: &mut Spans, keep: impl Fn(bool, bool) -> bool) {
        out.len = 0;
        out.horizon = a.horizon.min(b.horizon);
        out.window_min = a.window_min.max(b.window_min);
        out.window_max = a.window_max.min(b.window_max);
        let (count_a, count_b) = (2 * a.len, 2 * b.len);
        let (mut i, mut j) = (0, 0);
        let (mut in_a, mut in_b, mut inside) = (false, false, false);
        let mut start = Boundary::default();
        while i < count_a || j < count_b {
            let take_a = j == count_b || (i < count_a && a.boundary(i).t <= b.boundary(j).t);
            let boundary = if take_a {
                in_a = i.is_multiple_of(2);
                i += 1;
                a.boundary(i - 1)
            } else {
                in_b = j.is_multiple_of(2);
                j += 1;
                b.boundary(j - 1)
            };
            let now = keep(in_a, in_b);
            if now != inside {
                if now {
                    start = boundary;
                } else {
                    out.push(start, boundary);
                }
                inside = now;
            }
        }
    }
}

/// The spans of an infinite cylinder, the solid of points nearer the axis than the radius: one
/// span between the two wall crossings, the whole line for a ray inside and parallel to the axis,
/// none outside. Solved like [`InfiniteCylinder::intersect`], in f64 from the ray point nearest
/// the axis (kept here because only CSG needs it).
pub(super) fn infinite_cylinder_spans(
    cylinder: &InfiniteCylinder,
    ray: &Ray,
    leaf: u32,
    out: &mut Spans,
) {
    out.begin(ray);
    let w = cylinder.axis.as_dvec3();
    let v = ray.direction.as_dvec3();
    let o = ray.origin.as_dvec3() - cylinder.point.as_dvec3();
    let ww = w.length_squared();
    let v_across = v - w * (v.dot(w) / ww);
    let a = v_across.length_squared();
    let o_across = o - w * (o.dot(w) / ww);
    let radius = f64::from(cylinder.radius);
    // The same threshold as the intersection (1e-12 in sin^2 of the angle to the axis).
    if a <= 1e-12 * v.length_squared() {
        if o_across.length_squared() < radius * radius {
            out.push(
                Boundary::at(f32::NEG_INFINITY, leaf),
                Boundary::at(f32::INFINITY, leaf),
            );
        }
        return;
    }
    let shift = -o_across.dot(v_across) / a;
    let nearest = o_across + v_across * shift;
    let half_squared = (radius * radius - nearest.length_squared()) / a;
    if half_squared > 0.0 {
        let half = half_squared.sqrt();
        out.push(
            Boundary::at((shift - half) as f32, leaf),
            Boundary::at((shift + half) as f32, leaf),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use glam::Vec3;

    /// A list from (enter, exit) pairs, each boundary labelled with `leaf`.
    fn spans(pairs: &[(f32, f32)], leaf: u32) -> Spans {
        let mut s = Spans::new();
        for &(a, b) in pairs {
            s.push(Boundary::at(a, leaf), Boundary::at(b, leaf));
        }
        s
    }

    fn pairs(s: &Spans) -> Vec<(f32, f32)> {
        s.as_slice().iter().map(|s| (s.enter.t, s.exit.t)).collect()
    }

    fn apply(op: fn(&Spans, &Spans, &mut Spans), a: &Spans, b: &Spans) -> Spans {
        let mut out = Spans::new();
        op(a, b, &mut out);
        out
    }

    #[test]
    fn push_drops_empty_spans_and_merges_touching_ones() {
        let s = spans(
            &[
                (0.0, 1.0),
                (1.0, 2.0),
                (3.0, 3.0),
                (4.0, 5.0),
                (f32::NAN, 6.0),
            ],
            0,
        );
        assert_eq!(pairs(&s), vec![(0.0, 2.0), (4.0, 5.0)]);
        let mut w = Spans::new();
        w.begin_window(1.5, 4.5);
        for (a, b) in [(0.0, 1.0), (1.0, 2.0), (2.5, 3.0), (5.0, 6.0)] {
            w.push(Boundary::at(a, 0), Boundary::at(b, 0));
        }
        // (0, 1) lies before the window and (5, 6) after it; (1, 2) overlaps and is kept whole.
        assert_eq!(pairs(&w), vec![(1.0, 2.0), (2.5, 3.0)]);
    }

    #[test]
    fn hand_cases_of_the_three_operations() {
        let a = spans(&[(0.0, 2.0), (4.0, 6.0)], 1);
        let b = spans(&[(1.0, 5.0)], 2);
        assert_eq!(
            pairs(&apply(Spans::union, &a, &b)),
            vec![(0.0, 6.0)],
            "the gap (2, 4) is covered by b"
        );
        assert_eq!(
            pairs(&apply(Spans::intersection, &a, &b)),
            vec![(1.0, 2.0), (4.0, 5.0)]
        );
        assert_eq!(
            pairs(&apply(Spans::difference, &a, &b)),
            vec![(0.0, 1.0), (5.0, 6.0)]
        );
        assert_eq!(pairs(&apply(Spans::difference, &b, &a)), vec![(2.0, 4.0)]);
        // Which leaf made each boundary: a's entry at 0, b's entry at 1 (the cut, from b).
        let d = apply(Spans::difference, &a, &b);
        assert_eq!(
            (d.as_slice()[0].enter.leaf, d.as_slice()[0].exit.leaf),
            (1, 2)
        );
        assert_eq!(
            (d.as_slice()[1].enter.leaf, d.as_slice()[1].exit.leaf),
            (2, 1)
        );
    }

    #[test]
    fn shared_faces_are_regularised() {
        let a = spans(&[(1.0, 2.0)], 1);
        let b = spans(&[(2.0, 3.0)], 2);
        // Boxes that share a face: one solid, no wall inside; their intersection is no solid.
        assert_eq!(pairs(&apply(Spans::union, &a, &b)), vec![(1.0, 3.0)]);
        assert!(apply(Spans::intersection, &a, &b).is_empty());
        assert_eq!(pairs(&apply(Spans::difference, &a, &b)), vec![(1.0, 2.0)]);
        // Subtracting a solid that shares the entry face leaves no sliver there.
        let c = spans(&[(1.0, 3.0)], 3);
        assert_eq!(pairs(&apply(Spans::difference, &c, &a)), vec![(2.0, 3.0)]);
        assert!(apply(Spans::difference, &a, &a).is_empty());
    }

    #[test]
    fn infinite_ends_work_like_finite_ones() {
        let half_line = spans(&[(f32::NEG_INFINITY, 3.0)], 1);
        let other = spans(&[(2.0, f32::INFINITY)], 2);
        assert_eq!(
            pairs(&apply(Spans::intersection, &half_line, &other)),
            vec![(2.0, 3.0)]
        );
        assert_eq!(
            pairs(&apply(Spans::union, &half_line, &other)),
            vec![(f32::NEG_INFINITY, f32::INFINITY)]
        );
        assert_eq!(
            pairs(&apply(Spans::difference, &other, &half_line)),
            vec![(3.0, f32::INFINITY)]
        );
        // The whole line has no boundary that could be a hit.
        let all = apply(Spans::union, &half_line, &other);
        assert_eq!(all.first_boundary(0.0, f32::INFINITY), None);
    }

    #[test]
    fn first_boundary_respects_the_open_range() {
        let s = spans(&[(1.0, 2.0), (4.0, 6.0)], 0);
        assert_eq!(
            s.first_boundary(0.0, 10.0).map(|(b, e)| (b.t, e)),
            Some((1.0, false))
        );
        assert_eq!(
            s.first_boundary(1.0, 10.0).map(|(b, e)| (b.t, e)),
            Some((2.0, true))
        );
        assert_eq!(
            s.first_boundary(3.0, 10.0).map(|(b, e)| (b.t, e)),
            Some((4.0, false))
        );
        assert_eq!(s.first_boundary(3.0, 4.0), None, "t_max is excluded");
        assert_eq!(s.first_boundary(6.0, 10.0), None);
    }

    #[test]
    fn overflow_keeps_the_list_exact_before_the_horizon() {
        let mut s = Spans::new();
        for k in 0..MAX_SPANS + 3 {
            let t = 2.0 * k as f32;
            s.push(Boundary::at(t, 0), Boundary::at(t + 1.0, 0));
        }
        assert_eq!(s.len(), MAX_SPANS);
        let horizon = 2.0 * MAX_SPANS as f32;
        assert_eq!(s.horizon(), horizon, "the entry of the first dropped span");
        // Nothing is claimed past the horizon: no hit there, rather than a wrong one.
        assert_eq!(
            s.first_boundary(horizon - 2.5, f32::INFINITY)
                .map(|b| b.0.t),
            Some(horizon - 2.0)
        );
        assert_eq!(s.first_boundary(horizon - 1.0, f32::INFINITY), None);
        // The operations carry the smaller horizon.
        let other = spans(&[(-5.0, 100.0)], 1);
        let i = apply(Spans::intersection, &s, &other);
        assert_eq!(i.horizon(), horizon);
        assert_eq!(i.len(), MAX_SPANS);
        let d = apply(Spans::difference, &other, &s);
        assert!(d.as_slice().iter().all(|span| span.enter.t < horizon));
        assert_eq!(d.first_boundary(horizon - 1.5, f32::INFINITY), None);
    }

    #[test]
    fn clip_to_an_interval() {
        let mut s = spans(&[(0.0, 2.0), (3.0, 5.0), (6.0, 8.0)], 1);
        s.clip_to(Boundary::at(1.0, 2), Boundary::at(4.0, 2));
        assert_eq!(pairs(&s), vec![(1.0, 2.0), (3.0, 4.0)]);
        assert_eq!(
            (s.as_slice()[0].enter.leaf, s.as_slice()[1].exit.leaf),
            (2, 2)
        );
        s.clip_to(Boundary::at(10.0, 2), Boundary::at(f32::INFINITY, 2));
        assert!(s.is_empty());
    }

    #[test]
    fn relabel_and_divide() {
        let mut s = spans(&[(2.0, 4.0)], 3);
        s.relabel(7);
        let span = s.as_slice()[0];
        assert_eq!((span.enter.leaf, span.enter.part), (7, 3));
        s.divide_distances(2.0, &Ray::new(Vec3::ZERO, Vec3::Z));
        assert_eq!(pairs(&s), vec![(1.0, 2.0)]);
    }

    /// Random sorted, disjoint lists (possibly with infinite ends and shared end points), on a
    /// grid of quarter units so that ties between the lists are common.
    fn random_spans(rng: &mut Rng, leaf: u32) -> Spans {
        let count = (rng.next_f32() * 6.0) as usize;
        let mut points: Vec<f32> = (0..2 * count)
            .map(|_| (rng.next_f32() * 40.0).floor() * 0.25)
            .collect();
        points.sort_by(f32::total_cmp);
        if rng.next_f32() < 0.2 && !points.is_empty() {
            points[0] = f32::NEG_INFINITY;
        }
        if rng.next_f32() < 0.2 && !points.is_empty() {
            *points.last_mut().unwrap() = f32::INFINITY;
        }
        let mut s = Spans::new();
        for pair in points.chunks(2) {
            s.push(Boundary::at(pair[0], leaf), Boundary::at(pair[1], leaf));
        }
        s
    }

    fn check_list_invariants(s: &Spans) {
        for span in s.as_slice() {
            assert!(span.enter.t < span.exit.t, "{span:?}");
        }
        for pair in s.as_slice().windows(2) {
            assert!(pair[0].exit.t < pair[1].enter.t, "not disjoint: {pair:?}");
        }
    }

    #[test]
    fn random_operations_agree_with_point_sampling() {
        let mut rng = Rng::new(17, 3);
        type Operation = (fn(&Spans, &Spans, &mut Spans), fn(bool, bool) -> bool);
        let operations: [Operation; 3] = [
            (Spans::union, |a, b| a || b),
            (Spans::intersection, |a, b| a && b),
            (Spans::difference, |a, b| a && !b),
        ];
        for _ in 0..3000 {
            let a = random_spans(&mut rng, 1);
            let b = random_spans(&mut rng, 2);
            for (operation, formula) in operations {
                let result = apply(operation, &a, &b);
                check_list_invariants(&result);
                // Points between the grid values: never on a boundary, so the sets decide.
                for k in -2..44 {
                    let t = k as f32 * 0.25 + 0.125;
                    assert_eq!(
                        result.contains(t),
                        formula(a.contains(t), b.contains(t)),
                        "t = {t}: a {:?} b {:?} -> {:?}",
                        pairs(&a),
                        pairs(&b),
                        pairs(&result)
                    );
                }
                // Every boundary of the result is a boundary of an input, with its leaf.
                for span in result.as_slice() {
                    for boundary in [span.enter, span.exit] {
                        let source = if boundary.leaf == 1 { &a } else { &b };
                        assert!(source
                            .as_slice()
                            .iter()
                            .any(|s| s.enter.t == boundary.t || s.exit.t == boundary.t));
                    }
                }
            }
        }
    }

    #[test]
    fn random_nested_formulas_agree_with_point_sampling() {
        // (a ∪ b) − (c ∩ d) built from the pairwise operations.
        let mut rng = Rng::new(5, 9);
        for _ in 0..2000 {
            let [a, b, c, d] = [1, 2, 3, 4].map(|leaf| random_spans(&mut rng, leaf));
            let left = apply(Spans::union, &a, &b);
            let right = apply(Spans::intersection, &c, &d);
            let result = apply(Spans::difference, &left, &right);
            check_list_invariants(&result);
            for k in -2..44 {
                let t = k as f32 * 0.25 + 0.125;
                let expected =
                    (a.contains(t) || b.contains(t)) && !(c.contains(t) && d.contains(t));
                assert_eq!(result.contains(t), expected, "t = {t}");
            }
        }
    }

    #[test]
    fn infinite_cylinder_spans_cross_the_wall_twice() {
        let cylinder = InfiniteCylinder::new(Vec3::ZERO, Vec3::Z, 1.0).unwrap();
        let mut out = Spans::new();
        // Along x from x = -5 at height 3: inside for x in (-1, 1), t in (4, 6).
        infinite_cylinder_spans(
            &cylinder,
            &Ray::new(Vec3::new(-5.0, 0.0, 3.0), Vec3::X),
            0,
            &mut out,
        );
        let p = pairs(&out);
        assert_eq!(p.len(), 1);
        assert!(
            (p[0].0 - 4.0).abs() < 1e-6 && (p[0].1 - 6.0).abs() < 1e-6,
            "{p:?}"
        );
        // Parallel to the axis: inside everywhere or nowhere.
        infinite_cylinder_spans(
            &cylinder,
            &Ray::new(Vec3::new(0.5, 0.0, 0.0), Vec3::Z),
            0,
            &mut out,
        );
        assert_eq!(pairs(&out), vec![(f32::NEG_INFINITY, f32::INFINITY)]);
        infinite_cylinder_spans(
            &cylinder,
            &Ray::new(Vec3::new(1.5, 0.0, 0.0), Vec3::Z),
            0,
            &mut out,
        );
        assert!(out.is_empty());
    }
}
