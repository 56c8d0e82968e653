//! All pairs of a scene, in two passes for a kernel that has a cheaper
//! first-pass scalar (the filtered kernel: [`Scalar::PROBE_FIRST`]).
//!
//! Pass one runs the occluder's view and the pair in [`Scalar::Probe`]
//! (certified binary64 enclosures without an exact DAG: `kernel::Probe`) inside
//! [`certified`]. If every decision was certain, the probe took the branches
//! of the exact kernel, so its result is the exact result up to its numbers,
//! which enclose the exact ones. The pair is then returned in the kernel's
//! own scalar with those enclosures and with exact values deferred
//! ([`Deferred`]): asked for, they are recomputed by pass two on this one
//! pair, all at once. If some decision was not certain (a degeneracy or a
//! near one), pass two runs on the pair at once and its result is returned,
//! and the occluder's later pairs skip pass one. Either way the result is
//! identical to the exact kernel's.
//!
//! Other kernels run the single pass directly.

use crate::kernel::{certified, Deferred, Scalar};
use crate::model::scene::Scene;
use crate::shadow::origins::{rebuild, LoopOrigins};
use crate::shadow::pipeline::{
    occluder_view, pair_shadow, pair_shadow_recomputed, pair_shadow_traced, OccluderView,
    PairOptions, PairShadow, ShadowError,
};
use crate::shadow::silhouette::Silhouette;
use std::cell::Cell;
use std::sync::{Arc, OnceLock};

thread_local! {
    static PAIRS: Cell<(u64, u64)> = const { Cell::new((0, 0)) };
}

/// Pairs computed by [`scene_pairs`] in two passes on the calling thread
/// since the last call: `(certified by the first pass, redone by the
/// second)`. (With `parallel`, pairs run on the rayon pool's threads.)
pub fn take_pass_stats() -> (u64, u64) {
    PAIRS.with(|c| c.replace((0, 0)))
}

fn count_pair(certified: bool) {
    PAIRS.with(|c| {
        let (a, b) = c.get();
        c.set(if certified { (a + 1, b) } else { (a, b + 1) });
    });
}

/// The view of one occluder for the pairs: from a certified first pass, or
/// (when none was certified) in the kernel's own scalar.
enum View<N: Scalar> {
    Probe(OccluderView<N::Probe>),
    Own(OccluderView<N>),
}

/// Every pair of `scene`, receivers major, in scene order (on the rayon
/// pool when `parallel`), by one pass or, for a kernel with
/// [`Scalar::PROBE_FIRST`], by the two passes of the module documentation.
pub fn scene_pairs<N: Scalar>(
    scene: &Scene<N>,
    options: impl Into<PairOptions>,
    parallel: bool,
) -> Result<Vec<PairShadow<N>>, ShadowError> {
    collected(|sink| scene_pairs_each(scene, options, parallel, usize::MAX, sink))
}

/// The chunks that `each` hands its sink, in order, as one list.
pub(crate) fn collected<N>(
    each: impl FnOnce(
        &mut dyn FnMut(Vec<PairShadow<N>>) -> Result<(), ShadowError>,
    ) -> Result<(), ShadowError>,
) -> Result<Vec<PairShadow<N>>, ShadowError> {
    let mut all = Vec::new();
    each(&mut |chunk| {
        all.extend(chunk);
        Ok(())
    })?;
    Ok(all)
}

/// The pairs of [`scene_pairs`], in the same order, handed to `sink` in
/// consecutive chunks of at most `chunk` pairs (each chunk computed on the
/// rayon pool when `parallel`), so that a caller that writes each chunk
/// and drops it holds at most one chunk of pairs at a time. Stops at the
/// first error in pair order (a shadow error, or the sink's own); the
/// chunks before it have been handed over.
pub fn scene_pairs_each<N: Scalar, E: From<ShadowError>>(
    scene: &Scene<N>,
    options: impl Into<PairOptions>,
    parallel: bool,
    chunk: usize,
    sink: impl FnMut(Vec<PairShadow<N>>) -> Result<(), E>,
) -> Result<(), E> {
    scene_pairs_mapped(scene, options, parallel, chunk, |p| p, sink)
}

/// [`scene_pairs_each`] with each pair turned into `map(pair)` as soon as
/// it is computed, on the thread that computed it (the sink receives the
/// mapped chunks). A caller that only wants each pair's text, say, makes it
/// there and drops the pair there: the pair's memory is then freed by the
/// thread that allocated it (handing pairs to other threads to be written
/// and freed made the threads contend for the allocator's locks).
pub fn scene_pairs_mapped<N: Scalar, T: Send, E: From<ShadowError>>(
    scene: &Scene<N>,
    options: impl Into<PairOptions>,
    parallel: bool,
    chunk: usize,
    map: impl Fn(PairShadow<N>) -> T + Sync,
    mut sink: impl FnMut(Vec<T>) -> Result<(), E>,
) -> Result<(), E> {
    let options = options.into();
    let chunk = chunk.max(1);
    let no = scene.occluders.len();
    if scene.receivers.len() > 1 || no <= chunk {
        return block_pairs(scene, 0, options, parallel, chunk, &map, &mut sink);
    }
    // One receiver: the pairs of each block of `chunk` occluders are one
    // chunk, computed on a copy of the block's geometry, so that nothing
    // computed for a block (its views, the exact face planes asked for,
    // the scene of its deferred values) outlives the block. (With several
    // receivers the views serve every receiver and are kept for the run.)
    let mut o0 = 0;
    while o0 < no {
        let o1 = (o0 + chunk).min(no);
        let block = scene.geometry_of(o0..o1);
        block_pairs(&block, o0, options, parallel, chunk, &map, &mut sink)?;
        o0 = o1;
    }
    Ok(())
}

/// The pairs of `scene` in chunks, as [`scene_pairs_each`], for a scene
/// whose occluder `i` is occluder `offset + i` of the caller's: the pairs
/// and errors handed on are numbered the caller's way.
fn block_pairs<N: Scalar, T: Send, E: From<ShadowError>>(
    scene: &Scene<N>,
    offset: usize,
    options: PairOptions,
    parallel: bool,
    chunk: usize,
    map: &(impl Fn(PairShadow<N>) -> T + Sync),
    sink: &mut impl FnMut(Vec<T>) -> Result<(), E>,
) -> Result<(), E> {
    let no = scene.occluders.len();
    let total = scene.receivers.len() * no;
    let renumbered = |e: ShadowError| E::from(e.renumbered(offset));
    let mut in_chunks =
        |f: &(dyn Fn(usize) -> Result<PairShadow<N>, ShadowError> + Sync)| -> Result<(), E> {
            let mut start = 0;
            while start < total {
                let end = start + chunk.min(total - start);
                let pairs = indexed(start..end, parallel, |k| {
                    f(k).map(|mut p| {
                        p.occluder += offset;
                        map(p)
                    })
                })
                .map_err(renumbered)?;
                sink(pairs)?;
                start = end;
            }
            Ok(())
        };
    let own_view = |i: usize| occluder_view(i, &scene.occluders[i].polyhedron, &scene.light);
    if !N::PROBE_FIRST {
        let views = indexed(0..no, parallel, own_view).map_err(renumbered)?;
        return in_chunks(&|k| pair_shadow(scene, k / no, k % no, &views[k % no], options));
    }
    let probe = scene.map_geometry(|v| v.to_probe());
    let views = indexed(0..no, parallel, |i| {
        let poly = &probe.occluders[i].polyhedron;
        if let Some(Ok(v)) = first_pass(|| occluder_view(i, poly, &probe.light)) {
            return Ok(View::<N>::Probe(v));
        }
        own_view(i).map(View::Own)
    })
    .map_err(renumbered)?;
    // Views in the kernel's own scalar for occluders whose pairs need pass
    // two, computed once each on first need; after one pair of an occluder
    // needed it, its other pairs skip the first pass.
    let own_views: Vec<OnceLock<Result<OccluderView<N>, ShadowError>>> =
        (0..no).map(|_| OnceLock::new()).collect();
    let shared = OnceLock::new();
    in_chunks(&|k| {
        let (ri, oi) = (k / no, k % no);
        let view = match &views[oi] {
            View::Own(v) => v,
            View::Probe(pv) => {
                if own_views[oi].get().is_none() {
                    let p = first_pass(|| pair_shadow_traced(&probe, ri, oi, pv, options, true));
                    count_pair(matches!(p, Some(Ok(_))));
                    if let Some(Ok((p, origins))) = p {
                        let shared = || shared.get_or_init(|| Arc::new(scene.geometry()));
                        let redo = match origins {
                            Some(o) => Redo::Origins(o),
                            None => Redo::Pair(pv.sil1.clone(), pv.sil2.clone()),
                        };
                        return Ok(deferred_pair(&p, shared, ri, oi, options, redo));
                    }
                }
                match own_views[oi].get_or_init(|| own_view(oi)) {
                    Ok(v) => v,
                    Err(e) => return Err(e.clone()),
                }
            }
        };
        pair_shadow(scene, ri, oi, view, options)
    })
}

/// `f()` in the first pass: its result if every decision in it was certain.
///
/// After an uncertain decision the probe answers like the f64 kernel and
/// goes on, so the algorithms may meet inconsistent answers. They are
/// written to return errors then, not to panic; should one still panic, the
/// pair is redone by the second pass (where unwinding is available: fuzz
/// builds abort on any panic, so the fuzzers still report it).
fn first_pass<T>(f: impl FnOnce() -> T) -> Option<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| certified(f))) {
        Ok((out, true)) => Some(out),
        _ => None,
    }
}

/// `f(k)` for every `k` of `range`, in order, computed on the rayon pool
/// when `parallel`; or the first error in that order (the serial loop stops
/// at it).
fn indexed<T: Send, E: Send>(
    range: std::ops::Range<usize>,
    parallel: bool,
    f: impl Fn(usize) -> Result<T, E> + Sync,
) -> Result<Vec<T>, E> {
    use rayon::prelude::*;
    if parallel {
        let all: Vec<Result<T, E>> = range.into_par_iter().map(&f).collect();
        all.into_iter().collect()
    } else {
        range.map(f).collect()
    }
}

/// How the exact values of a certified first-pass pair are computed.
enum Redo {
    /// From where its loops' vertices come from (`crate::shadow::origins`):
    /// only the output vertices are constructed.
    Origins(LoopOrigins),
    /// By running the pair again, with the first pass's silhouettes of the
    /// occluder (certified, combinatorial: the exact ones).
    Pair(Silhouette, Silhouette),
}

/// A certified first-pass pair in the kernel's scalar: the probe's
/// enclosures, with exact values deferred to `redo` (on the copy of the
/// scene that `scene` gives). A pair without numbers (no loops: most
/// rejected pairs) needs no recomputation, nor the copy.
fn deferred_pair<'a, N: Scalar>(
    p: &PairShadow<N::Probe>,
    scene: impl FnOnce() -> &'a Arc<Scene<N>>,
    ri: usize,
    oi: usize,
    options: PairOptions,
    redo: Redo,
) -> PairShadow<N> {
    if p.has_no_numbers() {
        // (no number to map: the closure is never called)
        return p.map(|_| N::zero());
    }
    let scene = Arc::clone(scene());
    let case = p.case;
    let later = Arc::new(Deferred::new(move || {
        let s = &*scene;
        let pair = match &redo {
            Redo::Origins(o) => match rebuild(s, ri, oi, case, o) {
                Some(pair) => Ok(pair),
                // (excluded by the certified first pass; see `rebuild`)
                None => pair_shadow_recomputed(s, ri, oi, options, None),
            },
            Redo::Pair(s1, s2) => {
                pair_shadow_recomputed(s, ri, oi, options, Some((s1.clone(), s2.clone())))
            }
        };
        let mut values = Vec::new();
        if let Ok(pair) = pair {
            pair.map(|v| {
                values.push(v.clone());
                v.clone()
            });
        }
        values
    }));
    let mut index = 0;
    p.map(|v| {
        let out = N::from_probe(v, &later, index);
        index += 1;
        out
    })
}
