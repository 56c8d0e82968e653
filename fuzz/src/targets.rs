//! The fuzz targets' entry points (bytes to a decoded input to its check),
//! the crash context that prints the input of a failing check, and
//! [`describe`] for the regression tests.

use crate::{checks::*, inputs::*};
use arbitrary::{Arbitrary, Unstructured};
use std::cell::RefCell;
use std::fmt;

// ---------------------------------------------------------------------------
// Crash context: print the input (as Debug) when a check panics.

thread_local! {
    static CONTEXT: RefCell<Option<Box<dyn fmt::Debug>>> = const { RefCell::new(None) };
}

/// Runs `f` with a copy of `input` registered as the current input: if `f`
/// panics, the panic hook prints the input's `Debug` (Rust constructor
/// syntax) before the libFuzzer hook aborts. Formatting happens only on panic.
///
/// `f` runs on the one thread of a private rayon pool, so the crate's
/// parallel loops run inline there: a target uses one core (campaigns run
/// one process per core, `-fork=N`), and the few pairs of a small scene
/// are not worth handing to other threads.
pub fn with_input<T: fmt::Debug + Clone + Send + Sync + 'static>(
    input: &T,
    f: impl FnOnce() + Send,
) {
    static POOL: std::sync::OnceLock<rayon::ThreadPool> = std::sync::OnceLock::new();
    let pool = POOL.get_or_init(|| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .expect("a one-thread rayon pool")
    });
    pool.install(|| with_input_here(input, f));
}

pub(crate) fn with_input_here<T: fmt::Debug + Clone + 'static>(input: &T, f: impl FnOnce()) {
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            CONTEXT.with(|c| {
                if let Ok(c) = c.try_borrow() {
                    if let Some(input) = c.as_ref() {
                        eprintln!("\n==== penumbra-fuzz input (Debug) ====\n{input:?}\n====");
                    }
                }
            });
            previous(info);
        }));
    });
    struct Reset;
    impl Drop for Reset {
        fn drop(&mut self) {
            CONTEXT.with(|c| *c.borrow_mut() = None);
        }
    }
    CONTEXT.with(|c| *c.borrow_mut() = Some(Box::new(input.clone())));
    let _reset = Reset;
    f();
}

pub(crate) fn decode<'a, T: Arbitrary<'a>>(data: &'a [u8]) -> Option<T> {
    T::arbitrary_take_rest(Unstructured::new(data)).ok()
}

/// The `small_polyhedra` target on raw bytes.
pub fn fuzz_small_polyhedra(data: &[u8]) {
    if let Some(input) = decode::<SmallScene>(data) {
        with_input(&input, || check_small_scene(&input));
    }
}

/// The `classification` target on raw bytes.
pub fn fuzz_classification(data: &[u8]) {
    if let Some(input) = decode::<Classify>(data) {
        with_input(&input, || check_classification(&input));
    }
}

/// The `scene_json` target on raw bytes.
pub fn fuzz_scene_json(data: &[u8]) {
    if data.len() > MAX_JSON_BYTES {
        return;
    }
    if let Ok(text) = std::str::from_utf8(data) {
        with_input(&text.to_string(), || check_scene_json(text));
    }
}

/// The `light` target on raw bytes.
pub fn fuzz_light(data: &[u8]) {
    if let Some(input) = decode::<SmallScene>(data) {
        with_input(&input, || check_light(&input));
    }
}

/// The Debug text of a target's input (what a crash prints).
pub fn describe(target: &str, data: &[u8]) -> String {
    match target {
        "small_polyhedra" => format!("{:?}", decode::<SmallScene>(data)),
        "classification" => format!("{:?}", decode::<Classify>(data)),
        "light" => format!("{:?}", decode::<SmallScene>(data)),
        _ => format!("{:?}", String::from_utf8_lossy(data)),
    }
}
