//! Panics inside an FMI call: caught at the C boundary and reported through the host's logger
//! callback only. Rust's default panic hook would print the message (and, with RUST_BACKTRACE, a
//! backtrace) on the host's stderr, and an FMU writes only through its logger. A panic hook is
//! process-wide (for the copy of std linked into this library), so ours is installed once and
//! chained: while an FMI call of this library runs on the thread, it records the message and
//! location for the adapter to log; any other panic goes to the hook that was installed before.

use std::any::Any;
use std::cell::{Cell, RefCell};
use std::panic::{AssertUnwindSafe, PanicHookInfo, catch_unwind};
use std::sync::Once;

thread_local! {
    /// FMI calls of this library in progress on this thread (they may nest).
    static IN_CALL: Cell<u32> = const { Cell::new(0) };
    /// The message and location of the last panic inside an FMI call on this thread.
    static LAST: RefCell<Option<String>> = const { RefCell::new(None) };
}

static INSTALL: Once = Once::new();

fn payload_text(p: &(dyn Any + Send)) -> String {
    p.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| p.downcast_ref::<String>().cloned()).unwrap_or_else(|| "unknown panic".into())
}

fn install() {
    INSTALL.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info: &PanicHookInfo<'_>| {
            if IN_CALL.with(|c| c.get()) > 0 {
                let at = info.location().map(|l| format!(" at {}:{}", l.file(), l.line())).unwrap_or_default();
                let text = format!("{}{at}", payload_text(info.payload()));
                LAST.with(|l| *l.borrow_mut() = Some(text));
            } else {
                previous(info);
            }
        }));
    });
}

/// Run `f`; a panic inside it becomes Err(message and location), with nothing printed.
pub fn catch<R>(f: impl FnOnce() -> R) -> Result<R, String> {
    install();
    IN_CALL.with(|c| c.set(c.get() + 1));
    let r = catch_unwind(AssertUnwindSafe(f));
    IN_CALL.with(|c| c.set(c.get() - 1));
    r.map_err(|p| LAST.with(|l| l.borrow_mut().take()).unwrap_or_else(|| payload_text(p.as_ref())))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_inside_is_caught_with_its_location_and_outside_ones_still_reach_the_old_hook() {
        let e = catch(|| -> u32 { panic!("boom {}", 7) }).unwrap_err();
        assert!(e.starts_with("boom 7 at ") && e.contains("panics.rs"), "{e}");
        assert_eq!(catch(|| 5), Ok(5));
        // nested calls: the inner panic is reported by the inner catch, the outer one goes on
        let outer = catch(|| catch(|| -> u8 { panic!("inner") }).unwrap_err());
        assert!(outer.unwrap().starts_with("inner at "));
        // outside an FMI call the hook hands over (the test harness's hook captures it)
        let r = std::panic::catch_unwind(|| panic!("outside"));
        assert!(r.is_err());
        assert_eq!(IN_CALL.with(|c| c.get()), 0);
    }
}
