//! No panic crosses into Python: every entry point runs under [`guard`], which turns a
//! panic into a `RuntimeError`. PyO3 would raise `PanicException`, a `BaseException`
//! that `except Exception` misses, so the CLI printed a traceback and the server answered
//! an empty 500. A panic is a defect (bad input is refused with an `InputError` before
//! it can cause one), so it must not read as an `InputError` either.

use pyo3::exceptions::PyRuntimeError;
use pyo3::PyResult;
use std::backtrace::{Backtrace, BacktraceStatus};
use std::cell::RefCell;
use std::panic::{self, AssertUnwindSafe};
use std::sync::Once;

thread_local! {
    /// Where the last panic on this thread happened, and its backtrace when enabled.
    static LAST_PANIC: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// Installs a panic hook that records the panic for [`guard`] instead of printing it:
/// a failing command prints one line, and the exception carries the place. The hook is
/// this extension's own (each Rust library links its own standard library).
pub(crate) fn install_hook() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        panic::set_hook(Box::new(|info| {
            let payload = info.payload();
            let message = (payload.downcast_ref::<&str>().copied())
                .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
                .unwrap_or("a panic without a message");
            let mut text = match info.location() {
                Some(at) => format!("{message} (at {at})"),
                None => message.to_string(),
            };
            let backtrace = Backtrace::capture();
            if backtrace.status() == BacktraceStatus::Captured {
                text.push_str(&format!("\n{backtrace}"));
            }
            LAST_PANIC.with(|last| *last.borrow_mut() = Some(text));
        }));
    });
}

/// Runs `f`, the body of the entry point `name`; a panic in it becomes a `RuntimeError`
/// that names `name` and the panic.
pub(crate) fn guard<T>(name: &str, f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch(f).unwrap_or_else(|what| {
        Err(PyRuntimeError::new_err(format!(
            "internal error in sketchpose._native.{name}: {what}"
        )))
    })
}

/// `f()`, or what the hook recorded of its panic.
fn catch<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    panic::catch_unwind(AssertUnwindSafe(f)).map_err(|_| {
        LAST_PANIC
            .with(|last| last.borrow_mut().take())
            .unwrap_or_else(|| "a panic".into())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_is_caught_with_its_message_and_place() {
        install_hook();
        let what = catch(|| -> usize { [1, 2][std::hint::black_box(5)] }).unwrap_err();
        assert!(what.starts_with("index out of bounds"), "{what}");
        assert!(what.contains("panics.rs:"), "{what}");
        assert_eq!(catch(|| 7), Ok(7));
    }
}
