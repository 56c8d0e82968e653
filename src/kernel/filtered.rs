//! The filtered scalar: a lazy exact number with a certified interval.
//!
//! In the style of CGAL's `Lazy_exact_nt`: every [`Filtered`] value carries a
//! binary64 interval `[lo, hi]` that is guaranteed to contain its exact value,
//! and an expression DAG (shared, reference-counted nodes) from which the exact
//! value is computed on demand, at most once per node. Signs and comparisons
//! are decided on the intervals whenever they are conclusive and fall back to
//! the exact value otherwise, so every predicate has the same answer as in the
//! exact kernel, usually at floating-point cost.
//!
//! The intervals are those of `super::interval` (outward-rounded binary64
//! bounds; exact results of operations on two points stay points). A result
//! that is a point needs no DAG: its exact value is `v`.
//!
//! Nodes are built per *expression*, not per operation, where the algorithms
//! use one: the [`Scalar`] hooks `det2`, `dot3` and `mul_add` are one node
//! each, and a line intersection or a central projection is one shared
//! [`Construction`] record whose coordinates are one node each (the interval
//! is computed from the inputs' intervals in one go; the exact parameter `t`
//! once, on first demand). Ties that hold by construction are decided
//! without exact work (see `Filtered::known_equal`).
//!
//! Exact values are [`Fraction`]s (`num 2^e / odd`, never reduced by a gcd;
//! binary64 inputs are dyadic), converted to reduced rationals only when a
//! value leaves the kernel ([`Scalar::to_rational`]).
//!
//! Exact evaluation walks the DAG in post-order with an explicit stack, and
//! deep nodes are dropped the same way, so no depth overflows the call
//! stack. The depth is still bounded by [`MAX_DEPTH`] (2^16): a node that
//! would be deeper is evaluated at once and stored as a leaf, which bounds
//! the work a single undecided sign can trigger. (An earlier cap of 48 forced
//! most clipping outputs into rationals; see docs/speed-vs-error.md.)
//!
//! A value may also be *deferred* (`Lazy::Deferred`): its interval comes
//! from a certified first pass in [`Probe`]s (see `crate::shadow::two_pass`), and its
//! exact value is value `i` of a [`Deferred`] recomputation of the whole pair
//! in this kernel, made on first demand. Such values cost one reference
//! count each, no node.
//!
//! `orient2d` and `orient3d` are filtered without building DAG nodes. On
//! binary64 points (in the adaptive predicates' safe range) the rounded
//! determinant is compared with Shewchuk's static error bound, and when that
//! cannot decide, his adaptive predicate finishes exactly. On other inputs
//! the determinant is evaluated on the coordinates' intervals, then on the
//! exact fractions.

use super::constructions::{self, Plane};
use super::fraction::Fraction;
use super::interval::{
    count_decided, count_exact, count_interval, dot3_interval, orient2d_enclosed, orient2d_points,
    orient3d_adaptive, orient3d_enclosed, orient3d_static, robust_points, Interval,
};
use super::{Deferred, Point2, Point3, Probe, Rational, Scalar, Sign};
use std::borrow::Cow;
use std::cmp::Ordering;
use std::fmt;
use std::ops::{Add, Div, Mul, Neg, Sub};
use std::sync::{Arc, OnceLock};

/// Largest depth of an expression DAG; deeper nodes are evaluated eagerly.
/// Evaluation and dropping are iterative, so the bound only limits how much
/// work one undecided sign can trigger.
const MAX_DEPTH: u32 = 1 << 16;

// ---------------------------------------------------------------------------
// The expression DAG

/// An operand of a DAG node: a binary64 value (exact as it is, no node
/// needed), a shared node, or a deferred value.
enum Child {
    Float(f64),
    Node(Arc<Node>),
    Deferred(Arc<Deferred<Filtered>>, u32),
}

impl Child {
    fn node(&self) -> Option<&Node> {
        match self {
            Child::Node(n) => Some(n),
            _ => None,
        }
    }

    /// The exact value; a node's must already be evaluated or cheap to get.
    fn exact(&self) -> Cow<'_, Fraction> {
        match self {
            Child::Float(v) => Cow::Owned(Fraction::from_f64(*v)),
            Child::Node(n) => Cow::Borrowed(n.exact()),
            Child::Deferred(d, i) => deferred_value(d, *i as usize).exact(),
        }
    }
}

/// What a value has besides its interval.
#[derive(Clone)]
enum Lazy {
    /// Nothing: the interval is a point, the exact value.
    Point,
    /// A DAG node for the exact value.
    Node(Arc<Node>),
    /// Value `i` of a certified first pass, recomputed on demand.
    Deferred(Arc<Deferred<Filtered>>, u32),
}

/// Value `i` of a deferred recomputation.
fn deferred_value(d: &Deferred<Filtered>, i: usize) -> &Filtered {
    match d.get(i) {
        Some(v) => v,
        // The first pass was certified, so the filtered kernel takes the
        // same branches and yields as many values; anything else is a bug in
        // a kernel, not a property of the input.
        None => panic!("internal error: a certified first pass and its recomputation differ"),
    }
}

enum Op {
    /// A leaf whose exact value was given (or computed) at construction.
    Known,
    Neg(Child),
    Add(Child, Child),
    Sub(Child, Child),
    Mul(Child, Child),
    Div(Child, Child),
    /// `a d - b c` for `[a, b, c, d]`.
    Det2([Child; 4]),
    /// `a0 b0 + a1 b1 + a2 b2` for `[a0, a1, a2, b0, b1, b2]`.
    Dot3([Child; 6]),
    /// `a + b c` for `[a, b, c]`.
    MulAdd([Child; 3]),
    /// Coordinate `i` of a construction shared with its other coordinates.
    Coord(Arc<Construction>, usize),
    /// Value `i` of a certified first pass, recomputed on demand.
    Deferred(Arc<Deferred<Filtered>>, usize),
}

/// What a [`Construction`] computes.
#[derive(Clone, Copy, PartialEq, Eq)]
enum ConstructionKind {
    /// [`constructions::line_intersection`] of lines `a b` and `c d`; inputs
    /// `[ax, ay, bx, by, cx, cy, dx, dy]`.
    LineMeet,
    /// [`constructions::central_projection`] of `x` from `q` onto the plane
    /// `n . p = o`; inputs `[nx, ny, nz, o, qx, qy, qz, xx, xy, xz]`.
    Projection,
}

/// A construction with several output coordinates: one shared record of its
/// inputs, so a constructed point costs one node per coordinate instead of
/// one per arithmetic operation. Both kinds are `base + t (end - base)` for
/// a parameter `t` that the coordinates share; exactly, `t` is computed
/// once, on the first demand for a coordinate, and each coordinate only
/// when it is itself demanded.
struct Construction {
    kind: ConstructionKind,
    inputs: Vec<Filtered>,
    t: OnceLock<Filtered>,
}

impl Construction {
    /// The parameter, as a lazy value over the inputs, built on first demand
    /// (in the filtered arithmetic, so that steps exact in binary64 stay
    /// free); the exact path evaluates it.
    fn t(&self) -> &Filtered {
        self.t.get_or_init(|| {
            let q = |i: usize| self.inputs[i].clone();
            let p2 = |i: usize| Point2::new(q(i), q(i + 1));
            let p3 = |i: usize| Point3::new(q(i), q(i + 1), q(i + 2));
            match self.kind {
                ConstructionKind::LineMeet => {
                    let (a, b, c, d) = (p2(0), p2(2), p2(4), p2(6));
                    let s = d.sub(&c);
                    c.sub(&a).cross(&s) / b.sub(&a).cross(&s)
                }
                ConstructionKind::Projection => {
                    let n = p3(0);
                    let (qq, x) = (p3(4), p3(7));
                    (q(3) - n.dot(&qq)) / n.dot(&x.sub(&qq))
                }
            }
        })
    }

    /// Exact coordinate `i`: `base_i + t (end_i - base_i)`. The filter built
    /// the construction only after deciding that the denominator of `t` is
    /// not zero.
    fn coordinate(&self, i: usize) -> Fraction {
        let (base, end) = match self.kind {
            // a + t (b - a), a = inputs 0..2, b = inputs 2..4
            ConstructionKind::LineMeet => (i, 2 + i),
            // q + t (x - q), q = inputs 4..7, x = inputs 7..10
            ConstructionKind::Projection => (4 + i, 7 + i),
        };
        if self.kind == ConstructionKind::Projection {
            // dyadic inputs and an axis-aligned plane: in machine integers
            let fast = || {
                let mut parts = [(0i128, 0i64); 10];
                if self.inputs.len() != parts.len() {
                    return None;
                }
                for (p, v) in parts.iter_mut().zip(&self.inputs) {
                    *p = v.dyadic()?;
                }
                super::wide::projected_coordinate(&parts, i)
            };
            if let Some(q) = fast() {
                return q;
            }
        }
        let (b, e) = (&self.inputs[base], &self.inputs[end]);
        let v = Filtered::mul_add(b, &(e.clone() - b.clone()), self.t());
        v.exact().into_owned()
    }
}

struct Node {
    op: Op,
    /// Longest path to a leaf (0 for leaves), at most [`MAX_DEPTH`].
    depth: u32,
    /// The exact value, once computed.
    exact: OnceLock<Fraction>,
}

impl Node {
    fn known(q: Fraction) -> Node {
        Node {
            op: Op::Known,
            depth: 0,
            exact: OnceLock::from(q),
        }
    }

    /// The exact value. Unevaluated descendants are evaluated first, in
    /// post-order with an explicit stack, so no recursion deeper than one
    /// level happens however deep the DAG is.
    fn exact(&self) -> &Fraction {
        if let Some(q) = self.exact.get() {
            return q;
        }
        let mut stack: Vec<(&Node, bool)> = vec![(self, false)];
        while let Some((n, children_done)) = stack.pop() {
            if n.exact.get().is_some() {
                continue;
            }
            if children_done {
                let _ = n.exact.set(evaluate(&n.op));
            } else {
                stack.push((n, true));
                for c in n.children() {
                    if c.exact.get().is_none() {
                        stack.push((c, false));
                    }
                }
            }
        }
        self.exact.get_or_init(|| evaluate(&self.op))
    }

    fn children(&self) -> impl Iterator<Item = &Node> {
        let inputs: &[Filtered] = match &self.op {
            Op::Coord(c, _) => &c.inputs,
            _ => &[],
        };
        self.op
            .operands()
            .into_iter()
            .flatten()
            .filter_map(Child::node)
            .chain(inputs.iter().filter_map(|f| f.node().map(|n| &**n)))
    }
}

impl Op {
    /// The operands (at most six), in order.
    fn operands(&self) -> [Option<&Child>; 6] {
        let mut out = [None; 6];
        let cs: &[Child] = match self {
            Op::Known | Op::Coord(..) | Op::Deferred(..) => &[],
            Op::Neg(a) => std::slice::from_ref(a),
            Op::Add(a, b) | Op::Sub(a, b) | Op::Mul(a, b) | Op::Div(a, b) => {
                out[0] = Some(a);
                out[1] = Some(b);
                return out;
            }
            Op::Det2(c) => &c[..],
            Op::Dot3(c) => &c[..],
            Op::MulAdd(c) => &c[..],
        };
        for (o, c) in out.iter_mut().zip(cs) {
            *o = Some(c);
        }
        out
    }
}

/// Depth above which a node is dropped iteratively.
const RECURSIVE_DROP_DEPTH: u32 = 64;

impl Drop for Node {
    /// Deep DAGs (long clipping chains) are dropped with an explicit stack:
    /// the default recursive drop could overflow the stack on a chain of
    /// thousands of nodes. Shallow nodes keep the default (bounded) recursion.
    fn drop(&mut self) {
        if self.depth <= RECURSIVE_DROP_DEPTH {
            return;
        }
        let mut stack: Vec<Arc<Node>> = Vec::new();
        take_children(&mut self.op, &mut stack);
        while let Some(a) = stack.pop() {
            if let Some(mut n) = Arc::into_inner(a) {
                take_children(&mut n.op, &mut stack);
            }
        }
    }
}

fn take_children(op: &mut Op, stack: &mut Vec<Arc<Node>>) {
    let mut push = |c: Child| {
        if let Child::Node(n) = c {
            stack.push(n);
        }
    };
    match std::mem::replace(op, Op::Known) {
        Op::Known | Op::Deferred(..) => {}
        Op::Neg(a) => push(a),
        Op::Add(a, b) | Op::Sub(a, b) | Op::Mul(a, b) | Op::Div(a, b) => {
            push(a);
            push(b);
        }
        Op::Det2(c) => c.into_iter().for_each(push),
        Op::Dot3(c) => c.into_iter().for_each(push),
        Op::MulAdd(c) => c.into_iter().for_each(push),
        Op::Coord(c, _) => {
            if let Some(c) = Arc::into_inner(c) {
                c.inputs.into_iter().chain(c.t.into_inner()).for_each(|f| {
                    if let Lazy::Node(n) = f.lazy {
                        stack.push(n);
                    }
                });
            }
        }
    }
}

/// The exact value of an operation on evaluated operands. A known leaf
/// always holds its value; 0 is returned for it only to stay total.
fn evaluate(op: &Op) -> Fraction {
    match op {
        Op::Known => Fraction::zero(),
        Op::Neg(a) => a.exact().neg(),
        Op::Add(a, b) => a.exact().add(&b.exact()),
        Op::Sub(a, b) => a.exact().sub(&b.exact()),
        Op::Mul(a, b) => a.exact().mul(&b.exact()),
        Op::Div(a, b) => a.exact().div(&b.exact()),
        Op::Det2(c) => {
            let [a, b, x, d] = c;
            a.exact().mul(&d.exact()).sub(&b.exact().mul(&x.exact()))
        }
        Op::Dot3(c) => {
            let [a0, a1, a2, b0, b1, b2] = c;
            a0.exact()
                .mul(&b0.exact())
                .add(&a1.exact().mul(&b1.exact()))
                .add(&a2.exact().mul(&b2.exact()))
        }
        Op::MulAdd(c) => {
            let [a, b, x] = c;
            a.exact().add(&b.exact().mul(&x.exact()))
        }
        Op::Coord(c, i) => c.coordinate(*i),
        Op::Deferred(d, i) => deferred_value(d, *i).exact().into_owned(),
    }
}

/// A lazy exact number: a certified binary64 interval and an expression DAG
/// for the exact [`Rational`] value, computed only when the interval cannot
/// decide a sign or comparison (see the module documentation).
///
/// A value whose interval is a point `[v, v]` has no node at all (its exact
/// value is `v`), so exact operations on binary64 values allocate nothing.
#[derive(Clone)]
pub struct Filtered {
    interval: Interval,
    lazy: Lazy,
}

impl Filtered {
    /// A leaf holding an exact value.
    fn leaf(q: Rational) -> Filtered {
        let interval = Interval::of_rational(&q);
        if interval.is_point() {
            return Filtered::point(interval.lo);
        }
        Filtered {
            interval,
            lazy: Lazy::Node(Arc::new(Node::known(Fraction::from_rational(&q)))),
        }
    }

    /// The exact value as `(m, e)`, for `m 2^e` with `m` odd or zero, when
    /// it is known without evaluating anything and dyadic with
    /// `|m| < 2^100` (a binary64 value, or a dyadic leaf).
    fn dyadic(&self) -> Option<(i128, i64)> {
        match &self.lazy {
            Lazy::Point => super::wide::parts(self.interval.lo),
            Lazy::Node(n) if matches!(n.op, Op::Known) => n.exact.get()?.dyadic_parts(),
            _ => None,
        }
    }

    /// A binary64 value.
    fn point(v: f64) -> Filtered {
        Filtered {
            interval: Interval::point(v),
            lazy: Lazy::Point,
        }
    }

    /// The result of an operation with enclosure `interval`.
    fn build(interval: Interval, op: Op, depth: u32) -> Filtered {
        if interval.is_point() {
            return Filtered::point(interval.lo);
        }
        if depth > MAX_DEPTH {
            let q = evaluate(&op);
            let leaf_interval = Interval::of_rational(&q.to_rational()).intersect(interval);
            if leaf_interval.is_point() {
                return Filtered::point(leaf_interval.lo);
            }
            return Filtered {
                interval: leaf_interval,
                lazy: Lazy::Node(Arc::new(Node::known(q))),
            };
        }
        Filtered {
            interval,
            lazy: Lazy::Node(Arc::new(Node {
                op,
                depth,
                exact: OnceLock::new(),
            })),
        }
    }

    /// A fused operation on borrowed operands: one node for the whole
    /// expression (its interval computed from the operands' intervals, the
    /// same way the separate operations would).
    fn fused<const K: usize>(
        operands: [&Filtered; K],
        interval: Interval,
        op: fn([Child; K]) -> Op,
    ) -> Filtered {
        if interval.is_point() {
            return Filtered::point(interval.lo);
        }
        let depth = 1 + operands.iter().map(|o| o.depth()).max().unwrap_or(0);
        let children = operands.map(|o| o.clone().into_child());
        Filtered::build(interval, op(children), depth)
    }

    /// The coordinates (with enclosures `intervals`) of a construction on
    /// `inputs`: binary64 points need no node; the others share one record.
    fn construct<const K: usize>(
        kind: ConstructionKind,
        inputs: &[&Filtered],
        intervals: [Interval; K],
    ) -> [Filtered; K] {
        let depth = 1 + inputs.iter().map(|o| o.depth()).max().unwrap_or(0);
        let mut shared: Option<Arc<Construction>> = None;
        let mut k = 0;
        intervals.map(|iv| {
            let i = k;
            k += 1;
            if iv.is_point() {
                return Filtered::point(iv.lo);
            }
            let c = shared.get_or_insert_with(|| {
                Arc::new(Construction {
                    kind,
                    inputs: inputs.iter().map(|o| (*o).clone()).collect(),
                    t: OnceLock::new(),
                })
            });
            Filtered::build(iv, Op::Coord(Arc::clone(c), i), depth)
        })
    }

    fn into_child(self) -> Child {
        match self.lazy {
            Lazy::Point => Child::Float(self.interval.lo),
            Lazy::Node(n) => Child::Node(n),
            Lazy::Deferred(d, i) => Child::Deferred(d, i),
        }
    }

    /// The DAG node, if the value has one.
    fn node(&self) -> Option<&Arc<Node>> {
        match &self.lazy {
            Lazy::Node(n) => Some(n),
            _ => None,
        }
    }

    fn binary(self, other: Filtered, interval: Interval, op: fn(Child, Child) -> Op) -> Filtered {
        let depth = 1 + self.depth().max(other.depth());
        Filtered::build(interval, op(self.into_child(), other.into_child()), depth)
    }

    /// The exact value (computed on first use).
    fn exact(&self) -> Cow<'_, Fraction> {
        match &self.lazy {
            Lazy::Point => Cow::Owned(Fraction::from_f64(self.interval.lo)),
            Lazy::Node(n) => Cow::Borrowed(n.exact()),
            Lazy::Deferred(d, i) => {
                let v = deferred_value(d, *i as usize);
                // both enclosures hold the same exact value, so they meet
                // (a recomputation whose values were shifted or changed
                // would fail this, rather than answer wrongly)
                if v.interval.lo > self.interval.hi || v.interval.hi < self.interval.lo {
                    panic!("internal error: a deferred value left its first-pass enclosure");
                }
                v.exact()
            }
        }
    }

    /// Whether both values are the same DAG node (or deferred value).
    fn same_node(&self, other: &Filtered) -> bool {
        match (&self.lazy, &other.lazy) {
            (Lazy::Node(a), Lazy::Node(b)) => Arc::ptr_eq(a, b),
            (Lazy::Deferred(a, i), Lazy::Deferred(b, j)) => Arc::ptr_eq(a, b) && i == j,
            _ => false,
        }
    }

    /// Whether the values are known to be equal without exact evaluation:
    /// the same node, equal binary64 points, or the same coordinate of two
    /// central projections that must agree. (`false` means "not known".)
    ///
    /// Coordinate `i` of the projection of `x` from `q` onto `n . p = o` is
    /// `q_i + t (x_i - q_i)` with `t = (o - n . q) / (n . x - n . q)`, so two
    /// projections from the same `q` onto the same plane have the same
    /// coordinate `i` when `x_i` and `n . x` are the same. Images of box
    /// vertices that differ in one coordinate only tie like this all the
    /// time.
    fn known_equal(&self, other: &Filtered) -> bool {
        let cheap_eq = |a: &Filtered, b: &Filtered| {
            (a.interval.is_point() && a.interval == b.interval) || a.same_node(b)
        };
        if cheap_eq(self, other) {
            return true;
        }
        let (Some(a), Some(b)) = (self.node(), other.node()) else {
            return false;
        };
        let (Op::Coord(ca, i), Op::Coord(cb, j)) = (&a.op, &b.op) else {
            return false;
        };
        if i != j
            || !matches!(
                (ca.kind, cb.kind),
                (ConstructionKind::Projection, ConstructionKind::Projection)
            )
        {
            return false;
        }
        let (u, v) = (&ca.inputs, &cb.inputs);
        if !(0..7).all(|k| cheap_eq(&u[k], &v[k])) || !cheap_eq(&u[7 + i], &v[7 + i]) {
            return false;
        }
        // n . x against n . x', decided only if the intervals can
        let nx = |w: &[Filtered]| Filtered::dot3([&w[0], &w[1], &w[2]], [&w[7], &w[8], &w[9]]);
        let (p, q) = (nx(u), nx(v));
        p.interval.is_point() && p.interval == q.interval
    }

    /// The enclosing interval `(lo, hi)`: `lo <= value <= hi`. Both bounds are
    /// finite, or they are `-inf` and `+inf`.
    pub fn interval(&self) -> (f64, f64) {
        (self.interval.lo, self.interval.hi)
    }

    /// Whether the exact value has been computed (or was given, or is the
    /// binary64 value of a point interval).
    pub fn is_evaluated(&self) -> bool {
        match &self.lazy {
            Lazy::Point => true,
            Lazy::Node(n) => n.exact.get().is_some(),
            Lazy::Deferred(d, i) => {
                d.is_computed() && d.get(*i as usize).is_none_or(|v| v.is_evaluated())
            }
        }
    }

    /// Whether the exact value waits for the recomputation of a certified
    /// first pass (see `crate::shadow::two_pass`) that has not been made yet.
    pub fn is_deferred(&self) -> bool {
        match &self.lazy {
            Lazy::Deferred(d, _) => !d.is_computed(),
            Lazy::Node(n) => matches!(&n.op, Op::Deferred(d, _) if !d.is_computed()),
            Lazy::Point => false,
        }
    }

    /// Depth of the expression DAG (0 for a leaf).
    pub fn depth(&self) -> u32 {
        match &self.lazy {
            Lazy::Point => 0,
            Lazy::Node(n) => n.depth,
            Lazy::Deferred(..) => 1,
        }
    }
}

impl fmt::Debug for Filtered {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut d = f.debug_struct("Filtered");
        d.field("lo", &self.interval.lo)
            .field("hi", &self.interval.hi);
        if self.is_evaluated() {
            d.field("exact", &format_args!("{}", self.exact().to_rational()));
        } else {
            d.field("exact", &format_args!("<lazy, depth {}>", self.depth()));
        }
        d.finish()
    }
}

/// The four arithmetic operators, each the same two steps: the enclosure by
/// the interval operation of the same name, then a node of the DAG.
macro_rules! binary_operator {
    ($trait:ident, $method:ident, $op:expr) => {
        impl $trait for Filtered {
            type Output = Filtered;
            fn $method(self, o: Filtered) -> Filtered {
                let iv = self.interval.$method(o.interval);
                self.binary(o, iv, $op)
            }
        }
    };
}

binary_operator!(Add, add, Op::Add);
binary_operator!(Sub, sub, Op::Sub);
binary_operator!(Mul, mul, Op::Mul);
binary_operator!(Div, div, Op::Div);

impl Neg for Filtered {
    type Output = Filtered;
    fn neg(self) -> Filtered {
        let iv = self.interval.neg();
        let depth = 1 + self.depth();
        Filtered::build(iv, Op::Neg(self.into_child()), depth)
    }
}

impl PartialEq for Filtered {
    fn eq(&self, other: &Filtered) -> bool {
        let (a, b) = (self.interval, other.interval);
        if a.hi < b.lo || b.hi < a.lo {
            count_interval();
            return false;
        }
        if self.known_equal(other) {
            count_interval();
            return true; // equal points, the same node, or equal by construction
        }
        count_exact();
        *self.exact() == *other.exact()
    }
}

/// The sign of an exact value.
fn sign_of(q: &Fraction) -> Sign {
    match q.signum() {
        Ordering::Greater => Sign::Positive,
        Ordering::Less => Sign::Negative,
        Ordering::Equal => Sign::Zero,
    }
}

impl Scalar for Filtered {
    const EXACT: bool = true;
    const NAME: &'static str = "filtered";

    const UNIT_SCALE: bool = true;

    type Probe = Probe;

    const PROBE_FIRST: bool = true;

    fn to_probe(&self) -> Probe {
        Probe::of_interval(self.interval)
    }

    fn from_probe(p: &Probe, later: &Arc<Deferred<Filtered>>, index: usize) -> Filtered {
        let interval = p.to_interval();
        if interval.is_point() {
            return Filtered::point(interval.lo);
        }
        let lazy = match u32::try_from(index) {
            Ok(i) => Lazy::Deferred(Arc::clone(later), i),
            Err(_) => Lazy::Node(Arc::new(Node {
                op: Op::Deferred(Arc::clone(later), index),
                depth: 1,
                exact: OnceLock::new(),
            })),
        };
        Filtered { interval, lazy }
    }

    fn zero() -> Self {
        Filtered::point(0.0)
    }

    fn one() -> Self {
        Filtered::point(1.0)
    }

    fn from_rational(q: &Rational) -> Self {
        Filtered::leaf(q.clone())
    }

    fn to_f64(&self) -> f64 {
        if self.interval.is_point() {
            self.interval.lo
        } else {
            self.exact().nearest_f64()
        }
    }

    fn to_rational(&self) -> Option<Rational> {
        Some(self.exact().to_rational())
    }

    fn sign(&self) -> Sign {
        if let Some(s) = count_decided(self.interval.sign()) {
            return s;
        }
        count_exact();
        sign_of(&self.exact())
    }

    fn apart(&self, other: &Self) -> bool {
        let (a, b) = (self.interval, other.interval);
        a.hi < b.lo || b.hi < a.lo
    }

    fn det2(a: &Self, b: &Self, c: &Self, d: &Self) -> Self {
        let iv = a.interval.mul(d.interval).sub(b.interval.mul(c.interval));
        Filtered::fused([a, b, c, d], iv, Op::Det2)
    }

    fn dot3(a: [&Self; 3], b: [&Self; 3]) -> Self {
        let iv = dot3_interval(a.map(|v| v.interval), b.map(|v| v.interval));
        Filtered::fused([a[0], a[1], a[2], b[0], b[1], b[2]], iv, Op::Dot3)
    }

    fn mul_add(a: &Self, b: &Self, c: &Self) -> Self {
        let iv = a.interval.add(b.interval.mul(c.interval));
        Filtered::fused([a, b, c], iv, Op::MulAdd)
    }

    fn line_meet(
        a: &Point2<Self>,
        b: &Point2<Self>,
        c: &Point2<Self>,
        d: &Point2<Self>,
    ) -> Option<Point2<Self>> {
        // The formula of `constructions::line_meet_formula`, on intervals.
        let (ax, ay) = (a.x.interval, a.y.interval);
        let (rx, ry) = (b.x.interval.sub(ax), b.y.interval.sub(ay));
        let (sx, sy) = (
            d.x.interval.sub(c.x.interval),
            d.y.interval.sub(c.y.interval),
        );
        let den = rx.mul(sy).sub(ry.mul(sx));
        match den.sign() {
            Some(Sign::Zero) => return None,
            None => return constructions::line_meet_formula(a, b, c, d),
            Some(_) => count_interval(),
        }
        let (ux, uy) = (c.x.interval.sub(ax), c.y.interval.sub(ay));
        let t = ux.mul(sy).sub(uy.mul(sx)).div(den);
        let x = ax.add(rx.mul(t));
        let y = ay.add(ry.mul(t));
        let inputs = [&a.x, &a.y, &b.x, &b.y, &c.x, &c.y, &d.x, &d.y];
        let [x, y] = Filtered::construct(ConstructionKind::LineMeet, &inputs, [x, y]);
        Some(Point2::new(x, y))
    }

    fn project(plane: &Plane<Self>, q: &Point3<Self>, x: &Point3<Self>) -> Option<Point3<Self>> {
        // The formula of `constructions::projection_formula`, on intervals.
        let n = [&plane.normal.x, &plane.normal.y, &plane.normal.z].map(|v| v.interval);
        let qi = [&q.x, &q.y, &q.z].map(|v| v.interval);
        let xi = [&x.x, &x.y, &x.z].map(|v| v.interval);
        let dir = [0, 1, 2].map(|i| xi[i].sub(qi[i]));
        let dot = |u: [Interval; 3]| dot3_interval(n, u);
        let den = dot(dir);
        match den.sign() {
            Some(Sign::Zero) => return None,
            None => return constructions::projection_formula(plane, q, x),
            Some(_) => count_interval(),
        }
        let t = plane.offset.interval.sub(dot(qi)).div(den);
        let coords = [0, 1, 2].map(|i| qi[i].add(dir[i].mul(t)));
        let inputs = [
            &plane.normal.x,
            &plane.normal.y,
            &plane.normal.z,
            &plane.offset,
            &q.x,
            &q.y,
            &q.z,
            &x.x,
            &x.y,
            &x.z,
        ];
        let [px, py, pz] = Filtered::construct(ConstructionKind::Projection, &inputs, coords);
        Some(Point3::new(px, py, pz))
    }

    fn dot3_minus_sign(a: [&Self; 3], b: [&Self; 3], c: &Self) -> Sign {
        let iv = dot3_interval(a.map(|v| v.interval), b.map(|v| v.interval)).sub(c.interval);
        if let Some(s) = count_decided(iv.sign()) {
            return s;
        }
        (Self::dot3(a, b) - c.clone()).sign()
    }

    fn cmp_to(&self, other: &Self) -> Ordering {
        let (a, b) = (self.interval, other.interval);
        if a.hi < b.lo {
            count_interval();
            return Ordering::Less;
        }
        if a.lo > b.hi {
            count_interval();
            return Ordering::Greater;
        }
        if self.known_equal(other) {
            count_interval();
            return Ordering::Equal;
        }
        count_exact();
        self.exact().cmp(&other.exact())
    }

    fn orient2d(a: &Point2<Self>, b: &Point2<Self>, c: &Point2<Self>) -> Sign {
        let iv = |p: &Point2<Filtered>| [p.x.interval, p.y.interval];
        let p = [iv(a), iv(b), iv(c)];
        if robust_points(&[p[0][0], p[0][1], p[1][0], p[1][1], p[2][0], p[2][1]]) {
            let (s, by_filter) = orient2d_points(p.map(|q| q.map(|x| x.lo)));
            if by_filter {
                count_interval();
            } else {
                count_exact();
            }
            return s;
        }
        // (b - a) x (c - a), as the default evaluates it, with no DAG nodes
        if let Some(s) = count_decided(orient2d_enclosed(p)) {
            return s;
        }
        count_exact();
        let e = |v: &Filtered| v.exact().into_owned();
        let (ax, ay) = (e(&a.x), e(&a.y));
        let (ux, uy) = (e(&b.x).sub(&ax), e(&b.y).sub(&ay));
        let (vx, vy) = (e(&c.x).sub(&ax), e(&c.y).sub(&ay));
        sign_of(&ux.mul(&vy).sub(&uy.mul(&vx)))
    }

    fn orient3d(a: &Point3<Self>, b: &Point3<Self>, c: &Point3<Self>, d: &Point3<Self>) -> Sign {
        let iv = |p: &Point3<Filtered>| [p.x.interval, p.y.interval, p.z.interval];
        let p = [iv(a), iv(b), iv(c), iv(d)];
        let flat: [Interval; 12] = std::array::from_fn(|i| p[i / 3][i % 3]);
        let points = robust_points(&flat);
        if points {
            let [pa, pb, pc, pd] = p.map(|q| q.map(|x| x.lo));
            if let Some(s) = count_decided(orient3d_static(pa, pb, pc, pd)) {
                return s;
            }
        }
        // (u x v) . w, as orient3d_by_determinant evaluates it
        if let Some(s) = count_decided(orient3d_enclosed(p)) {
            return s;
        }
        count_exact();
        if points {
            return orient3d_adaptive(p.map(|q| q.map(|x| x.lo)));
        }
        // det[b - a, c - a, d - a] = ((b - a) x (c - a)) . (d - a), exactly
        let e = |p: &Point3<Filtered>| [&p.x, &p.y, &p.z].map(|v| v.exact().into_owned());
        let (pa, pb, pc, pd) = (e(a), e(b), e(c), e(d));
        let u = [0, 1, 2].map(|i| pb[i].sub(&pa[i]));
        let v = [0, 1, 2].map(|i| pc[i].sub(&pa[i]));
        let w = [0, 1, 2].map(|i| pd[i].sub(&pa[i]));
        let n = [
            u[1].mul(&v[2]).sub(&u[2].mul(&v[1])),
            u[2].mul(&v[0]).sub(&u[0].mul(&v[2])),
            u[0].mul(&v[1]).sub(&u[1].mul(&v[0])),
        ];
        sign_of(&n[0].mul(&w[0]).add(&n[1].mul(&w[1])).add(&n[2].mul(&w[2])))
    }
}

#[cfg(test)]
mod tests;
