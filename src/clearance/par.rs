//! Order-preserving map over indices: on rayon's pool with the `parallel` feature, on the calling
//! thread without it. Every caller maps a pure function of the index and collects in index
//! order (no floating-point reduction across items), so both give bit-identical results; the
//! first error in index order is the one returned either way.

/// `f(0), f(1), …, f(n − 1)`, in that order.
pub(crate) fn map_indices<R: Send>(n: usize, f: impl Fn(usize) -> R + Sync + Send) -> Vec<R> {
    #[cfg(test)]
    if SEQUENTIAL.with(std::cell::Cell::get) {
        return map_sequential(n, f);
    }
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        (0..n).into_par_iter().map(f).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        map_sequential(n, f)
    }
}

/// As [`map_indices`] for a fallible `f`: every item is evaluated, then the first error in
/// index order is returned (rayon's own `collect::<Result<_, _>>` may return any of them).
pub(crate) fn try_map_indices<R: Send, E: Send>(n: usize, f: impl Fn(usize) -> Result<R, E> + Sync + Send) -> Result<Vec<R>, E> {
    map_indices(n, f).into_iter().collect()
}

/// The sequential fallback.
#[cfg(any(test, not(feature = "parallel")))]
fn map_sequential<R>(n: usize, f: impl Fn(usize) -> R) -> Vec<R> {
    (0..n).map(f).collect()
}

#[cfg(test)]
thread_local! {
    /// Set by [`sequentially`]: the calling thread maps with the fallback even when `parallel` is on.
    static SEQUENTIAL: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Runs `f` with every [`map_indices`] on this thread (and, as the fallback runs on this thread,
/// every nested one) taking the sequential fallback: lets a test compare the two paths in one build.
#[cfg(test)]
pub(crate) fn sequentially<T>(f: impl FnOnce() -> T) -> T {
    SEQUENTIAL.with(|s| s.set(true));
    let out = f();
    SEQUENTIAL.with(|s| s.set(false));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::clearance::{sweep, tolerance};
    use crate::scene::{Scene, DEFAULT_SCENE_TOML};

    fn default_scene() -> Scene {
        Scene::from_toml_str(DEFAULT_SCENE_TOML, std::path::Path::new("default.toml")).expect("the bundled scene loads")
    }

    #[test]
    fn the_first_error_in_index_order_is_returned() {
        let r: Result<Vec<usize>, usize> = try_map_indices(100, |i| if i % 7 == 3 { Err(i) } else { Ok(i) });
        assert_eq!(r, Err(3));
    }

    #[test]
    fn sweep_and_monte_carlo_are_identical_on_the_sequential_fallback() {
        let scene = default_scene();
        let sweep_spec = sweep::SweepSpec {
            diameters_um: vec![1700.0, 1900.0],
            offsets_x_um: vec![scene.device.placement.offset_x_um],
            amplitudes_um: vec![5.0, 15.0],
            samples: 101,
            ..sweep::SweepSpec::around(&scene)
        };
        let mc_spec = tolerance::ToleranceSpec { samples: 6, clearance_samples: 41, ..tolerance::ToleranceSpec::default() };
        let run = || (sweep::sweep(&scene, &sweep_spec).expect("sweep"), tolerance::monte_carlo(&scene, &mc_spec).expect("monte carlo"));
        let (par_sweep, par_mc) = run();
        let (seq_sweep, seq_mc) = sequentially(run);
        assert_eq!(par_sweep.to_csv(), seq_sweep.to_csv());
        assert_eq!(par_sweep, seq_sweep);
        assert_eq!(par_mc, seq_mc);
    }
}
